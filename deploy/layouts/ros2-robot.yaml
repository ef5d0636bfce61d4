# A ROS 2 robot, no bridge (docs/ros2.md): its camera and odometry topics in over DDS as
# rmw_cyclonedds puts them on the wire, the map, S_comb, path, cmd_vel, markers and status out as
# ROS 2 topics. Processes split as on the robot: robot I/O, perception, the map.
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
      - {type: ros2_out, period_ms: 100, frame_id: odom,
         navigable: /divnav/navigable, s_comb: /divnav/s_comb, path: /divnav/path,
         cmd_vel: /cmd_vel, candidates: /divnav/candidates, status: /divnav/status,
         base: differential, max_linear_mps: 0.3, max_angular_radps: 0.8,
         camera_x_m: 0, camera_y_m: 0, camera_z_m: 0.88,
         camera_qx: -0.5, camera_qy: 0.5, camera_qz: -0.5, camera_qw: 0.5}
  - name: perception
    stages:
      # STAND-IN until a model card is configured: colour statistics, not a vision-language
      # model (text queries mean nothing to it).
      - {type: encode, period_ms: 625, phase_ms: 0, backend: colour, dim: 768,
         grid_rows: 24, grid_cols: 24}
  - name: map
    stages:
      - {type: integrate, period_ms: 625, phase_ms: 100, map: {preset: robot}}
      - {type: update, period_ms: 625, phase_ms: 200, map: {preset: robot},
         checkpoint_path: /var/lib/divnav/map.ckpt.d, checkpoint_every: 16}
