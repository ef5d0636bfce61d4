# A ROS 2 robot, no bridge (docs/ros2.md): its camera and odometry topics in over DDS as
# rmw_cyclonedds puts them on the wire; the map, S_comb, path, cmd_vel, markers and status out as
# ROS 2 topics; the operator's instructions in as std_msgs/String on /divnav/instruction.
# Processes: robot_io, perception (image encoder, detector), map (integrate, update), search
# (query, select, mission), language (decompose, validate).
# Before the first run, set: the camera mount (camera_* keys of ros2_ingest and ros2_out), the
# model cards of encode, detect and decompose (docs/perception.md: a CLIP-aligned patch encoder,
# its text encoder, a YOLO detector; the cards' `dim` must equal the maps' feature_dim), and the
# LVLM of validate (docs/language.md).
#   DIVNAV_DDS_TAG=run-$$ divnav launch deploy/layouts/ros2-robot.yaml
# Check the wiring first: divnav ros2-topics --expect ... (docs/ros2.md).
# The camera_* keys are the base_link -> camera optical frame transform (x right, y down,
# z forward) of YOUR robot: the values below are a camera 0.88 m above the base, level, facing
# forward (the simulated robot's mount, `divnav sim-ros2` prints it).
name: ros2-robot
restart_limit: 3
dds: {domain: 0, config: deploy/cyclone/loopback.xml}
processes:
  - name: robot_io
    stages:
      - {type: ros2_ingest, period_ms: 20, publish_period_ms: 625,
         color_topic: /camera/color/image_raw,
         depth_topic: /camera/aligned_depth_to_color/image_raw,
         camera_info_topic: /camera/color/camera_info,
         pose_source: odometry, odometry_topic: /odom,
         camera_x_m: 0, camera_y_m: 0, camera_z_m: 0.88,
         camera_qx: -0.5, camera_qy: 0.5, camera_qz: -0.5, camera_qw: 0.5,
         max_pair_dt_ms: 20, max_pose_dt_ms: 100}
      - {type: ros2_instructions, period_ms: 100, topic: /divnav/instruction}
      - {type: ros2_out, period_ms: 100, frame_id: odom,
         navigable: /divnav/navigable, s_comb: /divnav/s_comb, path: /divnav/path,
         cmd_vel: /cmd_vel, candidates: /divnav/candidates, status: /divnav/status,
         drive: actions, forward_step_m: 0.25, turn_step_deg: 15,
         base: differential, max_linear_mps: 0.3, max_angular_radps: 0.8,
         camera_x_m: 0, camera_y_m: 0, camera_z_m: 0.88,
         camera_qx: -0.5, camera_qy: 0.5, camera_qz: -0.5, camera_qw: 0.5}
  - name: perception
    stages:
      - {type: encode, period_ms: 625, phase_ms: 0, backend: torchscript,
         model_card: /etc/divnav/models/image_encoder.yaml}
      - {type: detect, period_ms: 625, phase_ms: 0, backend: opencv,
         model_card: /etc/divnav/models/detector.yaml}
  - name: map
    stages:
      - {type: integrate, period_ms: 625, phase_ms: 100, map: {preset: robot}}
      - {type: update, period_ms: 625, phase_ms: 200, map: {preset: robot},
         checkpoint_path: /var/lib/divnav/map.ckpt.d, checkpoint_every: 16}
  - name: search
    stages:
      - {type: query, period_ms: 625, phase_ms: 300, map: {preset: robot}, alpha: 0.9}
      - {type: select, period_ms: 625, phase_ms: 400, map: {preset: robot}}
      - {type: mission, period_ms: 625, phase_ms: 500, map: {preset: robot},
         instructions_from: topic, continue_after_not_found: true}
  - name: language
    stages:
      - {type: decompose, period_ms: 100, backend: rules, text_encoder: model,
         text_encoder_card: /etc/divnav/models/text_encoder.yaml,
         language_dir: /usr/share/divnav/language}
      - {type: validate, period_ms: 100, backend: lvlm, lvlm_url: "http://offboard:8080/v1",
         lvlm_model: your-vision-model, language_dir: /usr/share/divnav/language}
