# Does the navigator need a perfect gyro and heading? The robust navigator with noise-free
# attitude sensors against the default MEMS gyro and heading sensor (rover.sensors), on the open
# plain and the nominal field, evaluation seeds 1000..1039 (no test and no tuning run uses
# them): 160 episodes, about 10 minutes on 2 cores.
name: sensor_noise_eval
scenarios: [../open_plain.yaml, ../nominal_field.yaml]
grid:
  nav.perception: [vision]
zip:
  - rover.sensors.heading_noise_deg: [0, 1]
    rover.sensors.gyro_noise_density_radps_rthz: [0, 1.75e-4]
    rover.sensors.gyro_bias_radps: [0, 1e-3]
    rover.sensors.gyro_bias_walk_radps_rts: [0, 2e-5]
seeds: 1000..1039
set: [limits.max_time_s=120]
timeout_s: 900
score: true
