# divnav demo (SIMULATION): one process per stage over DDS; run by `divnav demo`.
name: demo
restart_limit: 1
stop_timeout_ms: 5000
dds:
  domain: 184
  config: /work/main/deploy/cyclone/loopback.xml
processes:
  - name: sim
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
  - name: encode
    stages:
      - type: encode
        period_ms: 250
        release: input
        max_wait_ms: 5000
        scene_path: /work/main/demo-out/scene.json
        dim: 768
        noise_seed: 4090537263113072775
  - name: detect
    stages:
      - type: detect
        period_ms: 250
        release: input
        max_wait_ms: 5000
        scene_path: /work/main/demo-out/scene.json
        seed: 4593209923591376563
  - name: decompose
    stages:
      - type: decompose
        period_ms: 250
        release: input
        max_wait_ms: 5000
        scene_path: /work/main/demo-out/scene.json
        dim: 768
        noise_seed: 4090537263113072775
  - name: validate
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
  - name: integrate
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
  - name: update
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
  - name: query
    stages:
      - type: query
        period_ms: 250
        release: input
        max_wait_ms: 5000
        map:
          preset: sim
          size_x: 600
          size_y: 600
          cell_size_m: 0.10000000000000001
          feature_dim: 768
        alpha: 0.899999976
  - name: select
    stages:
      - type: select
        period_ms: 250
        release: input
        max_wait_ms: 5000
        map:
          preset: sim
          size_x: 600
          size_y: 600
          cell_size_m: 0.10000000000000001
          feature_dim: 768
  - name: mission
    stages:
      - type: mission
        period_ms: 250
        release: input
        max_wait_ms: 5000
        map:
          preset: sim
          size_x: 600
          size_y: 600
          cell_size_m: 0.10000000000000001
          feature_dim: 768
        instructions: look for the shelf|Find the vase which is on the tv cabinet!|navigate to the cookbook
        method: divnav
        query_scope: all
        validation: true
        end_unsatisfiable: true
        unsatisfiable_margin: 0.200000003
        unsatisfiable_window_steps: 100
        unsatisfiable_max_growth: 0.02
        unsatisfiable_min_steps: 100
        step_budget: 500
        continue_after_not_found: true
