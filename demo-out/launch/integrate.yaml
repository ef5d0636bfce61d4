name: integrate
dds:
  domain: 184
  config: /work/main/deploy/cyclone/loopback.xml
stages:
  - type: integrate
    period_ms: 250
    release: input
    max_wait_ms: 5000
    map:
      preset: sim
      size_x: 600
      size_y: 600
      cell_size_m: 0.10000000000000001
      feature_dim: 768
    blur_radius_m: 0.20000000000000001
    blur_depth_factor: 0.01
