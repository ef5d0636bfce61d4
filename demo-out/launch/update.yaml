name: update
dds:
  domain: 184
  config: /work/main/deploy/cyclone/loopback.xml
stages:
  - type: update
    period_ms: 250
    release: input
    max_wait_ms: 5000
    map:
      preset: sim
      size_x: 600
      size_y: 600
      cell_size_m: 0.10000000000000001
      feature_dim: 768
