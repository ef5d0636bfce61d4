# Every core stage in one process: topics pass by pointer in process; the inputs (observation,
# patch_embeddings, query_set) come over DDS and every output is also written to DDS.
#   CYCLONEDDS_URI= DIVNAV_DDS_TAG=run-$$ divnav launch deploy/layouts/all-in-one.yaml
name: all-in-one
restart_limit: 3
dds: {domain: 0, config: deploy/cyclone/loopback.xml}
processes:
  - name: all-in-one
    stages:
      - {type: integrate, period_ms: 625, phase_ms: 0, map: {preset: sim}}
      - {type: update, period_ms: 625, phase_ms: 100, map: {preset: sim},
         checkpoint_path: /tmp/divnav-map.ckpt.d, checkpoint_every: 4}
      - {type: query, period_ms: 625, phase_ms: 200, map: {preset: sim}, full_refresh_ticks: 8,
         alpha: 0.9}
      - {type: select, period_ms: 625, phase_ms: 400, map: {preset: sim}}
