# Robot + offboard split (real-robot map preset): the robot keeps integrate + update (the map and
# its checkpoint live where the sensors are); the offboard computer runs query (which blends S_comb) + select.
# On one host (as shipped, both processes on localhost):
#   DIVNAV_DDS_TAG=run-$$ divnav launch deploy/layouts/robot-offboard.yaml
# On two machines: set `host: robot` / `host: offboard`, replace `dds.config` by a `network:` map
# (addresses and interfaces; docs/deploy.md), and run `divnav launch THIS --host robot` on the
# robot and `--host offboard` on the offboard PC (or `divnav deploy systemd ... --host` for boot).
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
