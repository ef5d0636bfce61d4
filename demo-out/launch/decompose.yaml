name: decompose
dds:
  domain: 184
  config: /work/main/deploy/cyclone/loopback.xml
stages:
  - type: decompose
    period_ms: 250
    release: input
    max_wait_ms: 5000
    scene_path: /work/main/demo-out/scene.json
    dim: 768
    noise_seed: 4090537263113072775
