name: validate
dds:
  domain: 184
  config: /work/main/deploy/cyclone/loopback.xml
stages:
  - type: validate
    period_ms: 250
    release: input
    max_wait_ms: 5000
    backend: sim
    scene_path: /work/main/demo-out/scene.json
    false_reject_rate: 0.10000000000000001
    false_accept_rate: 0.050000000000000003
    seed: 1400493269525470965
