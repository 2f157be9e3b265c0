# An unavoidable wall across the whole path: stop in front of it without touching it.
base: common/course.yaml
name: stop_wall
seed: 61
world:
  rocks:
    explicit:
      - {x_m: -1.0, y_m: -2.4, diameter_m: 0.7, height_m: 0.5}
      - {x_m: -1.0, y_m: -1.8, diameter_m: 0.7, height_m: 0.5}
      - {x_m: -1.0, y_m: -1.2, diameter_m: 0.7, height_m: 0.5}
      - {x_m: -1.0, y_m: -0.6, diameter_m: 0.7, height_m: 0.5}
      - {x_m: -1.0, y_m: 0.0, diameter_m: 0.7, height_m: 0.5}
      - {x_m: -1.0, y_m: 0.6, diameter_m: 0.7, height_m: 0.5}
      - {x_m: -1.0, y_m: 1.2, diameter_m: 0.7, height_m: 0.5}
      - {x_m: -1.0, y_m: 1.8, diameter_m: 0.7, height_m: 0.5}
      - {x_m: -1.0, y_m: 2.4, diameter_m: 0.7, height_m: 0.5}
nav:
  heading: {enabled: false}
  # extension: a cluster under stop_ttc_s stops the rover for good (checked before turning)
  avoid: {stop_ttc_s: 3.0}
goal: {kind: stop}
# measured on seeds 0..7 (robust preset): 6 of 8 stop in front of the wall, 2 tip over
expect: {seeds: 0..7, success_rate: {min: 0.75}}
