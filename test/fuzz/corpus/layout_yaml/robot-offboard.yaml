# Robot + offboard split (real-robot map preset): the robot keeps integrate + update (the map and
# its checkpoint live where the sensors are); the offboard computer runs query (which blends S_comb) + select.
# On two machines, run each entry with `divnav process --config` on its host with
# deploy/cyclone/robot_lan.xml (the launcher starts local processes only); on one host for a test:
#   DIVNAV_DDS_TAG=run-$$ divnav launch deploy/layouts/robot-offboard.yaml
name: robot-offboard
restart_limit: 3
dds: {domain: 0, config: deploy/cyclone/loopback.xml}
processes:
  - name: robot
    host: localhost
    stages:
      - {type: integrate, period_ms: 625, phase_ms: 0, map: {preset: robot}}
      - {type: update, period_ms: 625, phase_ms: 100, map: {preset: robot},
         checkpoint_path: /tmp/divnav-robot-map.ckpt.d, checkpoint_every: 4}
  - name: offboard
    host: localhost
    stages:
      - {type: query, period_ms: 625, phase_ms: 200, map: {preset: robot}, full_refresh_ticks: 8,
         alpha: 0.9}
      - {type: select, period_ms: 625, phase_ms: 400, map: {preset: robot}}
