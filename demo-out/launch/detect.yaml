name: detect
dds:
  domain: 184
  config: /work/main/deploy/cyclone/loopback.xml
stages:
  - type: detect
    period_ms: 250
    release: input
    max_wait_ms: 5000
    scene_path: /work/main/demo-out/scene.json
    seed: 4593209923591376563
