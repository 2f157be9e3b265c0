# The Python driver of examples/darker_half.py beside the built-in navigator, on rock_ahead.
name: darker_half
scenarios: [darker_half.yaml]
grid:
  drive.mode: [python, navigator]
seeds: 0..3
timeout_s: 300
