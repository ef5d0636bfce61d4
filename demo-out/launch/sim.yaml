name: sim
dds:
  domain: 184
  config: /work/main/deploy/cyclone/loopback.xml
stages:
  - type: sim
    period_ms: 250
    release: input
    max_wait_ms: 5000
    scene_path: /work/main/demo-out/scene.json
    episodes_path: /work/main/demo-out/episode.json
    generate_episode: false
    episode_index: 0
    width_px: 256
    height_px: 256
    noise_seed: 10126494199004050392
    publish_ground_truth: true
    latest_action_only: true
    step_on_action: true
    first_query_epoch: 1
    min_period_ms: 250
