# One process per core stage on one host, all topics over DDS (loopback); the five stages of the
# design, with min/max blending as its own process (query: combine false).
#   DIVNAV_DDS_TAG=run-$$ divnav launch deploy/layouts/per-process.yaml
name: per-process
restart_limit: 3
dds: {domain: 0, config: deploy/cyclone/loopback.xml}
processes:
  - name: integrate
    stages: [{type: integrate, period_ms: 625, phase_ms: 0, map: {preset: sim}}]
  - name: update
    stages: [{type: update, period_ms: 625, phase_ms: 100, map: {preset: sim},
              checkpoint_path: /tmp/divnav-map.ckpt.d, checkpoint_every: 4}]
  - name: query
    stages: [{type: query, period_ms: 625, phase_ms: 200, map: {preset: sim}, full_refresh_ticks: 8,
              combine: false}]
  - name: blend
    stages: [{type: blend, period_ms: 625, phase_ms: 300, alpha: 0.9}]
  - name: select
    stages: [{type: select, period_ms: 625, phase_ms: 400, map: {preset: sim}}]
