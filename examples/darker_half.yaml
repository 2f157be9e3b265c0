# rock_ahead driven by examples/darker_half.py instead of the built-in navigator
base: ../scenarios/rock_ahead.yaml
name: darker_half
drive: {mode: python, python: "darker_half:policy"}
