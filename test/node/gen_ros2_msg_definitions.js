// Writes idl/ros2/ros2msg_definitions.json: for each ROS 2 type of idl/ros2, its `ros2msg`
// schema text as MCAP stores it (the type's .msg definition, then each type it uses after a line
// of 80 '=' and "MSG: pkg/Type"), made from the Jazzy definitions in @foxglove/rosmsg-msgs-common.
// Run once when idl/ros2 changes: node gen_ros2_msg_definitions.js > ../../idl/ros2/ros2msg_definitions.json
"use strict";
const defs = require("@foxglove/rosmsg-msgs-common").ros2jazzy;

const TYPES = [
  "builtin_interfaces/Time", "builtin_interfaces/Duration", "std_msgs/Header", "std_msgs/String",
  "std_msgs/ColorRGBA", "geometry_msgs/Point", "geometry_msgs/Quaternion", "geometry_msgs/Pose",
  "geometry_msgs/PoseWithCovariance", "geometry_msgs/Vector3", "geometry_msgs/Twist",
  "geometry_msgs/TwistWithCovariance", "geometry_msgs/Transform", "geometry_msgs/TransformStamped",
  "geometry_msgs/PoseStamped", "sensor_msgs/Image", "sensor_msgs/CompressedImage",
  "sensor_msgs/CameraInfo", "sensor_msgs/RegionOfInterest", "nav_msgs/MapMetaData",
  "nav_msgs/OccupancyGrid", "nav_msgs/Odometry", "nav_msgs/Path", "tf2_msgs/TFMessage",
  "visualization_msgs/UVCoordinate", "visualization_msgs/MeshFile", "visualization_msgs/Marker",
  "visualization_msgs/MarkerArray",
];
const PRIMITIVE_NAMES = { time: "builtin_interfaces/Time", duration: "builtin_interfaces/Duration" };

function typeName(f) {
  return PRIMITIVE_NAMES[f.type] || f.type;
}
function isComplex(f) {
  return f.isComplex || PRIMITIVE_NAMES[f.type] !== undefined;
}
function msgText(name) {
  const d = defs[name];
  if (!d) throw new Error("no definition for " + name);
  const lines = [];
  for (const f of d.definitions) {
    if (f.isConstant) {
      lines.push(`${f.type} ${f.name}=${f.valueText !== undefined ? f.valueText : f.value}`);
      continue;
    }
    const arr = f.isArray ? (f.arrayLength !== undefined ? `[${f.arrayLength}]` : "[]") : "";
    lines.push(`${typeName(f)}${arr} ${f.name}`);
  }
  return lines.join("\n") + "\n";
}
function deps(name, seen, order) {
  for (const f of defs[name].definitions) {
    if (f.isConstant || !isComplex(f)) continue;
    const t = typeName(f);
    if (seen.has(t)) continue;
    seen.add(t);
    order.push(t);
    deps(t, seen, order);
  }
}
const out = {};
for (const t of TYPES) {
  const seen = new Set([t]);
  const order = [];
  deps(t, seen, order);
  let text = msgText(t);
  for (const dep of order) text += "=".repeat(80) + "\nMSG: " + dep + "\n" + msgText(dep);
  const [pkg, type] = t.split("/");
  out[`${pkg}/msg/${type}`] = text;
}
process.stdout.write(JSON.stringify(out, null, 1) + "\n");
