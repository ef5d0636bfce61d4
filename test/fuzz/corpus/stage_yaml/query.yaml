# `divnav stage query --config deploy/config/query.yaml`
dds: {domain: 0, config: deploy/cyclone/loopback.xml}
period_ms: 625
phase_ms: 200
map: {preset: sim}
full_refresh_ticks: 8
