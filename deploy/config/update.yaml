# One stage for `divnav stage update --config deploy/config/update.yaml` (stage keys + dds/bridge).
dds: {domain: 0, config: deploy/cyclone/loopback.xml}
period_ms: 625
phase_ms: 100
map: {preset: sim}
checkpoint_path: /tmp/divnav-map.ckpt.d
checkpoint_every: 4
