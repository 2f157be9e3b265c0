# Feature budget: max corners x number of k-means clusters, nominal field, 20 seeds each.
name: corners_x_clusters
scenarios: [../nominal_field.yaml]
grid:
  nav.corners.max_corners: [75, 150, 300]
  nav.clusters.clusters: [4, 8, 12]
seeds: 0..19
set: [limits.max_time_s=120]
timeout_s: 600
