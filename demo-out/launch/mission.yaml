name: mission
dds:
  domain: 184
  config: /work/main/deploy/cyclone/loopback.xml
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
