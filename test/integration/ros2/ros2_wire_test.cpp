// The ROS 2 wire types (idl/ros2, docs/ros2.md) against Foxglove's independent ROS 2 CDR
// implementation and the ROS 2 Jazzy message definitions (test/node/ros2_cdr_check.js):
//  (a) divnav's bytes (serializeSample) decode with Foxglove's MessageReader to the values divnav
//      put in, field by field;
//  (b) Foxglove's MessageWriter bytes of the same values decode with deserializeSample (and with
//      Cyclone's own reader path) to those values.
// Also: the DDS type names are ROS 2's, the bytes are XCDR1 and equal what a Cyclone writer sends,
// and truncated or corrupted buffers are refused without a crash (the test runs under ASan in CI).
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "builtin_interfaces.h"
#include "dds_test_support.hpp"
#include "divnav/dds/entity.hpp"
#include "divnav/dds/serialized.hpp"
#include "geometry_msgs.h"
#include "nav_msgs.h"
#include "sensor_msgs.h"
#include "std_msgs.h"
#include "tf2_msgs.h"
#include "visualization_msgs.h"

namespace divnav::dds {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- the C types ------------------------------------------------------------------------------

using Time = builtin_interfaces_msg_dds__Time_;
using Duration = builtin_interfaces_msg_dds__Duration_;
using Header = std_msgs_msg_dds__Header_;
using String = std_msgs_msg_dds__String_;
using ColorRGBA = std_msgs_msg_dds__ColorRGBA_;
using Point = geometry_msgs_msg_dds__Point_;
using Quaternion = geometry_msgs_msg_dds__Quaternion_;
using Pose = geometry_msgs_msg_dds__Pose_;
using PoseWithCovariance = geometry_msgs_msg_dds__PoseWithCovariance_;
using Vector3 = geometry_msgs_msg_dds__Vector3_;
using Twist = geometry_msgs_msg_dds__Twist_;
using TwistWithCovariance = geometry_msgs_msg_dds__TwistWithCovariance_;
using Transform = geometry_msgs_msg_dds__Transform_;
using TransformStamped = geometry_msgs_msg_dds__TransformStamped_;
using PoseStamped = geometry_msgs_msg_dds__PoseStamped_;
using Image = sensor_msgs_msg_dds__Image_;
using CompressedImage = sensor_msgs_msg_dds__CompressedImage_;
using CameraInfo = sensor_msgs_msg_dds__CameraInfo_;
using RegionOfInterest = sensor_msgs_msg_dds__RegionOfInterest_;
using MapMetaData = nav_msgs_msg_dds__MapMetaData_;
using OccupancyGrid = nav_msgs_msg_dds__OccupancyGrid_;
using Odometry = nav_msgs_msg_dds__Odometry_;
using Path = nav_msgs_msg_dds__Path_;
using TFMessage = tf2_msgs_msg_dds__TFMessage_;
using UVCoordinate = visualization_msgs_msg_dds__UVCoordinate_;
using MeshFile = visualization_msgs_msg_dds__MeshFile_;
using Marker = visualization_msgs_msg_dds__Marker_;
using MarkerArray = visualization_msgs_msg_dds__MarkerArray_;

// ---- filling samples (memory from dds_alloc, freed by dds_sample_free) --------------------------

char* dup(const std::string& s) { return dds_string_dup(s.c_str()); }

/// Gives `seq` n zeroed elements it owns (released by dds_sample_free).
template <typename Seq>
auto* allocSeq(Seq& seq, std::uint32_t n) {
  using E = std::remove_pointer_t<decltype(seq._buffer)>;
  seq._buffer = n == 0 ? nullptr : static_cast<E*>(dds_alloc(sizeof(E) * n));
  if (n > 0) std::memset(static_cast<void*>(seq._buffer), 0, sizeof(E) * n);
  seq._length = seq._maximum = n;
  seq._release = true;
  return seq._buffer;
}

template <typename Seq, typename E>
void setSeq(Seq& seq, const std::vector<E>& values) {
  auto* buffer = allocSeq(seq, static_cast<std::uint32_t>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) buffer[i] = values[i];
}

// Values differ per field and per `k` (the element index inside sequences), with negative numbers,
// fractions that are not round in binary and sizes that make CDR insert alignment padding.
void fill(Time& v, int k) {
  v.sec = 1'700'000'000 + k;
  v.nanosec = 123'456'789u + static_cast<std::uint32_t>(k);
}
void fill(Duration& v, int k) {
  v.sec = -7 - k;
  v.nanosec = 999'999'999u - static_cast<std::uint32_t>(k);
}
void fill(Header& v, int k) {
  fill(v.stamp, k);
  v.frame_id = dup("odom_" + std::to_string(k));
}
void fill(String& v, int k) {
  v.data = dup("go to the red chair near the window " + std::to_string(k));
}
void fill(ColorRGBA& v, int k) {
  v.r = 0.1f * static_cast<float>(k + 1);
  v.g = 1.0f / 3.0f;
  v.b = -0.25f - static_cast<float>(k);
  v.a = 0.75f;
}
void fill(Point& v, int k) {
  v.x = 1.0 / 3.0 + k;
  v.y = -2.5e-3 * (k + 1);
  v.z = 1.0e10 + k;
}
void fill(Quaternion& v, int k) {
  v.x = 0.1 * k;
  v.y = -0.2;
  v.z = 0.3 + 1e-9 * k;
  v.w = std::sqrt(0.86);
}
void fill(Pose& v, int k) {
  fill(v.position, k);
  fill(v.orientation, k + 1);
}
void fill(Vector3& v, int k) {
  v.x = -1.5 - k;
  v.y = 2.25;
  v.z = k / 7.0;
}
void fill(Twist& v, int k) {
  fill(v.linear, k);
  fill(v.angular, k + 10);
}
void fill(PoseWithCovariance& v, int k) {
  fill(v.pose, k);
  for (int i = 0; i < 36; ++i) v.covariance[i] = (i - 18) * 0.125 + k * 1e-3;
}
void fill(TwistWithCovariance& v, int k) {
  fill(v.twist, k);
  for (int i = 0; i < 36; ++i) v.covariance[i] = std::ldexp(i % 2 ? -1.0 : 1.0, -i) + k;
}
void fill(Transform& v, int k) {
  fill(v.translation, k);
  fill(v.rotation, k + 2);
}
void fill(TransformStamped& v, int k) {
  fill(v.header, k);
  v.child_frame_id = dup("base_link_" + std::to_string(k));
  fill(v.transform, k);
}
void fill(PoseStamped& v, int k) {
  fill(v.header, k);
  fill(v.pose, k);
}
void fill(Image& v, int k) {
  fill(v.header, k);
  v.height = 1;
  v.width = 3;
  v.encoding = dup("rgb8");
  v.is_bigendian = 1;
  v.step = 9;
  setSeq(v.data, std::vector<std::uint8_t>{0, 1, 2, 127, 128, 200, 254, 255, 7});
}
void fill(CompressedImage& v, int k) {
  fill(v.header, k);
  v.format = dup("png");
  setSeq(v.data, std::vector<std::uint8_t>{0x89, 'P', 'N', 'G', static_cast<std::uint8_t>(k)});
}
void fill(RegionOfInterest& v, int k) {
  v.x_offset = 10u + static_cast<std::uint32_t>(k);
  v.y_offset = 20;
  v.height = 30;
  v.width = 40;
  v.do_rectify = true;
}
void fill(CameraInfo& v, int k) {
  fill(v.header, k);
  v.height = 480;
  v.width = 640;
  v.distortion_model = dup("plumb_bob");
  setSeq(v.d, std::vector<double>{-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, -1e-300});
  for (int i = 0; i < 9; ++i) v.k[i] = 100.5 * (i + 1) - 450;
  for (int i = 0; i < 9; ++i) v.r[i] = i % 4 == 0 ? 1.0 : -1.0 / (i + 3);
  for (int i = 0; i < 12; ++i) v.p[i] = 0.5 * i - 3.0;
  v.binning_x = 2;
  v.binning_y = 3;
  fill(v.roi, k);
}
void fill(MapMetaData& v, int k) {
  fill(v.map_load_time, k + 5);
  v.resolution = 0.05f;
  v.width = 7;
  v.height = 3;
  fill(v.origin, k);
}
void fill(OccupancyGrid& v, int k) {
  fill(v.header, k);
  fill(v.info, k);
  std::vector<std::int8_t> cells;
  for (int i = 0; i < 21; ++i) cells.push_back(static_cast<std::int8_t>(i % 3 == 0 ? -1 : i * 5));
  setSeq(v.data, cells);
}
void fill(Odometry& v, int k) {
  fill(v.header, k);
  v.child_frame_id = dup("base_footprint");
  fill(v.pose, k);
  fill(v.twist, k + 1);
}
void fill(Path& v, int k) {
  fill(v.header, k);
  auto* poses = allocSeq(v.poses, 3);
  for (int i = 0; i < 3; ++i) fill(poses[i], k + i);
}
void fill(TFMessage& v, int k) {
  auto* transforms = allocSeq(v.transforms, 2);
  for (int i = 0; i < 2; ++i) fill(transforms[i], k + i);
}
void fill(UVCoordinate& v, int k) {
  v.u = 0.25f + 0.125f * static_cast<float>(k);
  v.v = -0.5f / static_cast<float>(k + 3);
}
void fill(MeshFile& v, int k) {
  v.filename = dup("package://robot/meshes/base_" + std::to_string(k) + ".dae");
  setSeq(v.data, std::vector<std::uint8_t>{'d', 'a', static_cast<std::uint8_t>(k)});
}
void fill(Marker& v, int k) {
  fill(v.header, k);
  v.ns = dup("divnav_candidates");
  v.id = -42 - k;
  v.type = visualization_msgs_msg_dds__Marker_Constants_TRIANGLE_LIST;
  v.action = visualization_msgs_msg_dds__Marker_Constants_DELETE;
  fill(v.pose, k);
  fill(v.scale, k + 1);
  fill(v.color, k);
  fill(v.lifetime, k);
  v.frame_locked = true;
  auto* points = allocSeq(v.points, 4);
  for (int i = 0; i < 4; ++i) fill(points[i], k + i);
  auto* colors = allocSeq(v.colors, 3);
  for (int i = 0; i < 3; ++i) fill(colors[i], k + i);
  v.texture_resource = dup("embedded://texture.png");
  fill(v.texture, k);
  auto* uv = allocSeq(v.uv_coordinates, 4);
  for (int i = 0; i < 4; ++i) fill(uv[i], k + i);
  v.text = dup("kitchen door");
  v.mesh_resource = dup("package://robot/meshes/door.dae");
  fill(v.mesh_file, k);
  v.mesh_use_embedded_materials = true;
}
void fill(MarkerArray& v, int k) {
  auto* markers = allocSeq(v.markers, 2);
  fill(markers[0], k);
  // The second marker: empty strings and sequences, the rest zero (as ROS 2 defaults them).
  Marker& m = markers[1];
  m.header.frame_id = dup("");
  m.ns = dup("");
  m.id = 7;
  m.type = visualization_msgs_msg_dds__Marker_Constants_ARROW;
  m.action = visualization_msgs_msg_dds__Marker_Constants_DELETEALL;
  m.pose.orientation.w = 1.0;
  m.texture_resource = dup("");
  m.texture.header.frame_id = dup("");
  m.texture.format = dup("");
  m.text = dup("");
  m.mesh_resource = dup("");
  m.mesh_file.filename = dup("");
}

// ---- the C types as JSON, with ROS 2's field names --------------------------------------------

json str(const char* s) { return std::string(s == nullptr ? "" : s); }
json elem(double v) { return v; }
json elem(float v) { return static_cast<double>(v); }
json elem(std::uint8_t v) { return v; }
json elem(std::int8_t v) { return v; }

template <std::size_t N>
json arr(const double (&a)[N]) {
  json out = json::array();
  for (double v : a) out.push_back(v);
  return out;
}

// Declared up front: seq() finds the element's toJson at instantiation.
json toJson(const Time& v);
json toJson(const Duration& v);
json toJson(const Header& v);
json toJson(const String& v);
json toJson(const ColorRGBA& v);
json toJson(const Point& v);
json toJson(const Quaternion& v);
json toJson(const Pose& v);
json toJson(const PoseWithCovariance& v);
json toJson(const Vector3& v);
json toJson(const Twist& v);
json toJson(const TwistWithCovariance& v);
json toJson(const Transform& v);
json toJson(const TransformStamped& v);
json toJson(const PoseStamped& v);
json toJson(const Image& v);
json toJson(const CompressedImage& v);
json toJson(const CameraInfo& v);
json toJson(const RegionOfInterest& v);
json toJson(const MapMetaData& v);
json toJson(const OccupancyGrid& v);
json toJson(const Odometry& v);
json toJson(const Path& v);
json toJson(const TFMessage& v);
json toJson(const UVCoordinate& v);
json toJson(const MeshFile& v);
json toJson(const Marker& v);
json toJson(const MarkerArray& v);

json toJson(const Time& v) { return {{"sec", v.sec}, {"nanosec", v.nanosec}}; }
json toJson(const Duration& v) { return {{"sec", v.sec}, {"nanosec", v.nanosec}}; }
json toJson(const Header& v) { return {{"stamp", toJson(v.stamp)}, {"frame_id", str(v.frame_id)}}; }
json toJson(const String& v) { return {{"data", str(v.data)}}; }
json toJson(const ColorRGBA& v) {
  return {{"r", elem(v.r)}, {"g", elem(v.g)}, {"b", elem(v.b)}, {"a", elem(v.a)}};
}
json toJson(const Point& v) { return {{"x", v.x}, {"y", v.y}, {"z", v.z}}; }
json toJson(const Quaternion& v) { return {{"x", v.x}, {"y", v.y}, {"z", v.z}, {"w", v.w}}; }
json toJson(const Pose& v) {
  return {{"position", toJson(v.position)}, {"orientation", toJson(v.orientation)}};
}
json toJson(const Vector3& v) { return {{"x", v.x}, {"y", v.y}, {"z", v.z}}; }
json toJson(const Twist& v) {
  return {{"linear", toJson(v.linear)}, {"angular", toJson(v.angular)}};
}
json toJson(const PoseWithCovariance& v) {
  return {{"pose", toJson(v.pose)}, {"covariance", arr(v.covariance)}};
}
json toJson(const TwistWithCovariance& v) {
  return {{"twist", toJson(v.twist)}, {"covariance", arr(v.covariance)}};
}
json toJson(const Transform& v) {
  return {{"translation", toJson(v.translation)}, {"rotation", toJson(v.rotation)}};
}
json toJson(const UVCoordinate& v) { return {{"u", elem(v.u)}, {"v", elem(v.v)}}; }

template <typename Seq>
json seq(const Seq& s) {
  json out = json::array();
  for (std::uint32_t i = 0; i < s._length; ++i) {
    if constexpr (std::is_arithmetic_v<std::remove_pointer_t<decltype(s._buffer)>>) {
      out.push_back(elem(s._buffer[i]));
    } else {
      out.push_back(toJson(s._buffer[i]));
    }
  }
  return out;
}

json toJson(const TransformStamped& v) {
  return {{"header", toJson(v.header)},
          {"child_frame_id", str(v.child_frame_id)},
          {"transform", toJson(v.transform)}};
}
json toJson(const PoseStamped& v) {
  return {{"header", toJson(v.header)}, {"pose", toJson(v.pose)}};
}
json toJson(const Image& v) {
  return {{"header", toJson(v.header)},
          {"height", v.height},
          {"width", v.width},
          {"encoding", str(v.encoding)},
          {"is_bigendian", v.is_bigendian},
          {"step", v.step},
          {"data", seq(v.data)}};
}
json toJson(const CompressedImage& v) {
  return {{"header", toJson(v.header)}, {"format", str(v.format)}, {"data", seq(v.data)}};
}
json toJson(const RegionOfInterest& v) {
  return {{"x_offset", v.x_offset},
          {"y_offset", v.y_offset},
          {"height", v.height},
          {"width", v.width},
          {"do_rectify", v.do_rectify}};
}
json toJson(const CameraInfo& v) {
  return {{"header", toJson(v.header)},
          {"height", v.height},
          {"width", v.width},
          {"distortion_model", str(v.distortion_model)},
          {"d", seq(v.d)},
          {"k", arr(v.k)},
          {"r", arr(v.r)},
          {"p", arr(v.p)},
          {"binning_x", v.binning_x},
          {"binning_y", v.binning_y},
          {"roi", toJson(v.roi)}};
}
json toJson(const MapMetaData& v) {
  return {{"map_load_time", toJson(v.map_load_time)},
          {"resolution", elem(v.resolution)},
          {"width", v.width},
          {"height", v.height},
          {"origin", toJson(v.origin)}};
}
json toJson(const OccupancyGrid& v) {
  return {{"header", toJson(v.header)}, {"info", toJson(v.info)}, {"data", seq(v.data)}};
}
json toJson(const Odometry& v) {
  return {{"header", toJson(v.header)},
          {"child_frame_id", str(v.child_frame_id)},
          {"pose", toJson(v.pose)},
          {"twist", toJson(v.twist)}};
}
json toJson(const Path& v) { return {{"header", toJson(v.header)}, {"poses", seq(v.poses)}}; }
json toJson(const TFMessage& v) { return {{"transforms", seq(v.transforms)}}; }
json toJson(const MeshFile& v) { return {{"filename", str(v.filename)}, {"data", seq(v.data)}}; }
json toJson(const Marker& v) {
  return {{"header", toJson(v.header)},
          {"ns", str(v.ns)},
          {"id", v.id},
          {"type", v.type},
          {"action", v.action},
          {"pose", toJson(v.pose)},
          {"scale", toJson(v.scale)},
          {"color", toJson(v.color)},
          {"lifetime", toJson(v.lifetime)},
          {"frame_locked", v.frame_locked},
          {"points", seq(v.points)},
          {"colors", seq(v.colors)},
          {"texture_resource", str(v.texture_resource)},
          {"texture", toJson(v.texture)},
          {"uv_coordinates", seq(v.uv_coordinates)},
          {"text", str(v.text)},
          {"mesh_resource", str(v.mesh_resource)},
          {"mesh_file", toJson(v.mesh_file)},
          {"mesh_use_embedded_materials", v.mesh_use_embedded_materials}};
}
json toJson(const MarkerArray& v) { return {{"markers", seq(v.markers)}}; }

/// The first path where two JSON values differ ("" if equal).
std::string firstDiff(const json& a, const json& b, const std::string& path) {
  if (a.type() != b.type() && !(a.is_number() && b.is_number())) {
    return path + ": " + a.dump() + " vs " + b.dump();
  }
  if (a.is_object()) {
    for (const auto& [key, value] : a.items()) {
      if (!b.contains(key)) return path + "." + key + ": missing";
      if (auto d = firstDiff(value, b[key], path + "." + key); !d.empty()) return d;
    }
    return a.size() == b.size() ? "" : path + ": different field counts";
  }
  if (a.is_array()) {
    if (a.size() != b.size()) {
      return path + ": " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) +
             " elements";
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (auto d = firstDiff(a[i], b[i], path + "[" + std::to_string(i) + "]"); !d.empty())
        return d;
    }
    return "";
  }
  return a == b ? "" : path + ": " + a.dump() + " vs " + b.dump();
}

// ---- the types under test ---------------------------------------------------------------------

/// One ROS 2 type: its names, its descriptor and type-erased fill / toJson.
struct TypeCase {
  std::string name;      // "CameraInfo"
  std::string ros_type;  // "sensor_msgs/CameraInfo"
  std::string dds_name;  // "sensor_msgs::msg::dds_::CameraInfo_"
  const dds_topic_descriptor_t* desc = nullptr;
  std::function<void(void*)> fill;
  std::function<json(const void*)> to_json;
};

template <typename T>
TypeCase makeCase(const std::string& pkg, const std::string& name,
                  const dds_topic_descriptor_t& desc) {
  TypeCase c;
  c.name = name;
  c.ros_type = pkg + "/" + name;
  c.dds_name = pkg + "::msg::dds_::" + name + "_";
  c.desc = &desc;
  c.fill = [](void* p) { fill(*static_cast<T*>(p), 0); };
  c.to_json = [](const void* p) { return toJson(*static_cast<const T*>(p)); };
  return c;
}

const std::vector<TypeCase>& allTypes() {
  static const std::vector<TypeCase> cases = {
      makeCase<Time>("builtin_interfaces", "Time", builtin_interfaces_msg_dds__Time__desc),
      makeCase<Duration>("builtin_interfaces", "Duration",
                         builtin_interfaces_msg_dds__Duration__desc),
      makeCase<Header>("std_msgs", "Header", std_msgs_msg_dds__Header__desc),
      makeCase<String>("std_msgs", "String", std_msgs_msg_dds__String__desc),
      makeCase<ColorRGBA>("std_msgs", "ColorRGBA", std_msgs_msg_dds__ColorRGBA__desc),
      makeCase<Point>("geometry_msgs", "Point", geometry_msgs_msg_dds__Point__desc),
      makeCase<Quaternion>("geometry_msgs", "Quaternion", geometry_msgs_msg_dds__Quaternion__desc),
      makeCase<Pose>("geometry_msgs", "Pose", geometry_msgs_msg_dds__Pose__desc),
      makeCase<PoseWithCovariance>("geometry_msgs", "PoseWithCovariance",
                                   geometry_msgs_msg_dds__PoseWithCovariance__desc),
      makeCase<Vector3>("geometry_msgs", "Vector3", geometry_msgs_msg_dds__Vector3__desc),
      makeCase<Twist>("geometry_msgs", "Twist", geometry_msgs_msg_dds__Twist__desc),
      makeCase<TwistWithCovariance>("geometry_msgs", "TwistWithCovariance",
                                    geometry_msgs_msg_dds__TwistWithCovariance__desc),
      makeCase<Transform>("geometry_msgs", "Transform", geometry_msgs_msg_dds__Transform__desc),
      makeCase<TransformStamped>("geometry_msgs", "TransformStamped",
                                 geometry_msgs_msg_dds__TransformStamped__desc),
      makeCase<PoseStamped>("geometry_msgs", "PoseStamped",
                            geometry_msgs_msg_dds__PoseStamped__desc),
      makeCase<Image>("sensor_msgs", "Image", sensor_msgs_msg_dds__Image__desc),
      makeCase<CompressedImage>("sensor_msgs", "CompressedImage",
                                sensor_msgs_msg_dds__CompressedImage__desc),
      makeCase<CameraInfo>("sensor_msgs", "CameraInfo", sensor_msgs_msg_dds__CameraInfo__desc),
      makeCase<RegionOfInterest>("sensor_msgs", "RegionOfInterest",
                                 sensor_msgs_msg_dds__RegionOfInterest__desc),
      makeCase<MapMetaData>("nav_msgs", "MapMetaData", nav_msgs_msg_dds__MapMetaData__desc),
      makeCase<OccupancyGrid>("nav_msgs", "OccupancyGrid", nav_msgs_msg_dds__OccupancyGrid__desc),
      makeCase<Odometry>("nav_msgs", "Odometry", nav_msgs_msg_dds__Odometry__desc),
      makeCase<Path>("nav_msgs", "Path", nav_msgs_msg_dds__Path__desc),
      makeCase<TFMessage>("tf2_msgs", "TFMessage", tf2_msgs_msg_dds__TFMessage__desc),
      makeCase<UVCoordinate>("visualization_msgs", "UVCoordinate",
                             visualization_msgs_msg_dds__UVCoordinate__desc),
      makeCase<MeshFile>("visualization_msgs", "MeshFile",
                         visualization_msgs_msg_dds__MeshFile__desc),
      makeCase<Marker>("visualization_msgs", "Marker", visualization_msgs_msg_dds__Marker__desc),
      makeCase<MarkerArray>("visualization_msgs", "MarkerArray",
                            visualization_msgs_msg_dds__MarkerArray__desc),
  };
  return cases;
}

/// A zeroed sample of a descriptor's type, freed (contents and all) with dds_sample_free.
class ErasedSample {
 public:
  explicit ErasedSample(const dds_topic_descriptor_t& desc)
      : desc_(&desc), p_(dds_alloc(desc.m_size)) {
    std::memset(p_, 0, desc.m_size);
  }
  ~ErasedSample() { dds_sample_free(p_, desc_, DDS_FREE_ALL); }
  ErasedSample(const ErasedSample&) = delete;
  ErasedSample& operator=(const ErasedSample&) = delete;
  void* get() const noexcept { return p_; }

 private:
  const dds_topic_descriptor_t* desc_;
  void* p_;
};

// ---- domain, topics, files --------------------------------------------------------------------

/// One domain per test process (Domain::create refuses a second one of the same id).
testing::TestDomain& domain() {
  static std::optional<testing::TestDomain> d = [] {
    auto joined = testing::joinTestDomain();
    EXPECT_TRUE(joined) << joined.status().toString();
    return joined ? std::optional<testing::TestDomain>(std::move(*joined)) : std::nullopt;
  }();
  if (!d) throw std::runtime_error("no DDS test domain");
  return *d;
}

/// The topic `rt/test_<Name>` of a type (ROS 2 topic naming: "rt/" + the ROS topic name).
Entity makeTopic(const TypeCase& c) {
  const std::string name = "rt/test_" + c.name;
  const dds_entity_t t =
      dds_create_topic(domain().participant.handle(), c.desc, name.c_str(), nullptr, nullptr);
  EXPECT_GT(t, 0) << "dds_create_topic(" << name << "): " << dds_strretcode(t);
  return Entity(t);
}

std::vector<std::uint8_t> readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void writeFile(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

/// A fresh folder for this test's files, removed on destruction.
struct TempDir {
  fs::path path = fs::temp_directory_path() / ("divnav_ros2_wire_" + std::to_string(getpid()) +
                                               "_" + std::to_string(std::random_device{}()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

/// Why the Foxglove check cannot run here ("" if it can).
std::string nodeSkipReason() {
  if (access(DIVNAV_NODE_EXECUTABLE, X_OK) != 0) {
    return std::string("Node.js is not installed (") + DIVNAV_NODE_EXECUTABLE +
           "): run deploy/setup.sh";
  }
  if (!fs::exists(fs::path(DIVNAV_NODE_MODULES) / "@foxglove" / "rosmsg2-serialization") ||
      !fs::exists(fs::path(DIVNAV_NODE_MODULES) / "@foxglove" / "rosmsg-msgs-common")) {
    return std::string("the npm packages are not in ") + DIVNAV_NODE_MODULES +
           ": run deploy/setup.sh (npm ci in test/node)";
  }
  return "";
}

/// Runs the check script on `manifest`; its exit code, stdout and stderr in `out`.
int runNodeCheck(const fs::path& manifest, std::string& out) {
  const std::string cmd = std::string("'") + DIVNAV_NODE_EXECUTABLE + "' '" +
                          DIVNAV_ROS2_CDR_CHECK_JS + "' '" + manifest.string() + "' '" +
                          DIVNAV_NODE_MODULES + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int rc = pclose(p);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/// Bytes without the trailing padding the encapsulation options announce.
std::size_t unpaddedSize(const std::vector<std::uint8_t>& bytes) {
  return bytes.size() < 4 ? bytes.size() : bytes.size() - (bytes[3] & 3u);
}

/// What Cyclone's own writer and reader do with a sample of the topic: a local writer/reader pair
/// (the same process, loopback-only test domain) gives the serdata Cyclone made, and so the topic's
/// real sertype for decoding bytes the way a Cyclone reader does.
class CycloneWire {
 public:
  explicit CycloneWire(dds_entity_t topic) {
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    writer_ = Entity(dds_create_writer(domain().participant.handle(), topic, qos, nullptr));
    reader_ = Entity(dds_create_reader(domain().participant.handle(), topic, qos, nullptr));
    dds_delete_qos(qos);
  }
  ~CycloneWire() {
    if (serdata_ != nullptr) ddsi_serdata_unref(serdata_);
  }
  CycloneWire(const CycloneWire&) = delete;
  CycloneWire& operator=(const CycloneWire&) = delete;

  /// Writes `sample` and takes it back as Cyclone's serdata; its wire bytes.
  std::optional<std::vector<std::uint8_t>> bytesOf(const void* sample) {
    if (!writer_.valid() || !reader_.valid()) return std::nullopt;
    if (dds_write(writer_.handle(), sample) < 0) return std::nullopt;
    const bool got = testing::waitFor(
        [&] {
          dds_sample_info_t info;
          ddsi_serdata* d = nullptr;
          if (dds_takecdr(reader_.handle(), &d, 1, &info, DDS_ANY_STATE) != 1) return false;
          if (serdata_ != nullptr) ddsi_serdata_unref(serdata_);
          serdata_ = d;
          return true;
        },
        10'000);
    if (!got) return std::nullopt;
    std::vector<std::uint8_t> bytes(ddsi_serdata_size(serdata_));
    ddsi_serdata_to_ser(serdata_, 0, bytes.size(), bytes.data());
    return bytes;
  }

  /// Decodes wire bytes with the topic's sertype (from_ser_iov + to_sample, as a reader does).
  bool decode(const std::vector<std::uint8_t>& bytes, void* sample) const {
    if (serdata_ == nullptr) return false;
    ddsrt_iovec_t iov;
    iov.iov_base = const_cast<std::uint8_t*>(bytes.data());
    iov.iov_len = static_cast<ddsrt_iov_len_t>(bytes.size());
    ddsi_serdata* d = ddsi_serdata_from_ser_iov(serdata_->type, SDK_DATA, 1, &iov, bytes.size());
    if (d == nullptr) return false;
    const bool ok = ddsi_serdata_to_sample(d, sample, nullptr, nullptr);
    ddsi_serdata_unref(d);
    return ok;
  }

 private:
  Entity writer_;
  Entity reader_;
  ddsi_serdata* serdata_ = nullptr;
};

// ---- tests ------------------------------------------------------------------------------------

TEST(Ros2WireTypes, TopicsHaveRos2DdsTypeNames) {
  ASSERT_EQ(allTypes().size(), 28u);
  for (const TypeCase& c : allTypes()) {
    Entity topic = makeTopic(c);
    ASSERT_TRUE(topic.valid()) << c.name;
    char name[256] = {};
    ASSERT_GE(dds_get_type_name(topic.handle(), name, sizeof name), 0) << c.name;
    EXPECT_EQ(std::string(name), c.dds_name);
    char topic_name[256] = {};
    ASSERT_GE(dds_get_name(topic.handle(), topic_name, sizeof topic_name), 0);
    EXPECT_EQ(std::string(topic_name), "rt/test_" + c.name);
    EXPECT_EQ(c.desc->m_nkeys, 0u) << c.name << ": ROS 2 types have no keys";
  }
}

TEST(Ros2WireTypes, BytesAreXcdr1AndWhatACycloneWriterSends) {
  for (const TypeCase& c : allTypes()) {
    SCOPED_TRACE(c.name);
    Entity topic = makeTopic(c);
    ASSERT_TRUE(topic.valid());
    ErasedSample sample(*c.desc);
    c.fill(sample.get());
    auto bytes = serializeSample(topic.handle(), *c.desc, sample.get());
    ASSERT_TRUE(bytes) << bytes.status().toString();
    ASSERT_GE(bytes->size(), 8u);
    // CDR_LE: plain CDR (XCDR1), little endian; padded to a multiple of 4, the count in options.
    EXPECT_EQ((*bytes)[0], 0x00);
    EXPECT_EQ((*bytes)[1], 0x01);
    EXPECT_EQ((*bytes)[2], 0x00);
    EXPECT_LT((*bytes)[3], 4);
    EXPECT_EQ(bytes->size() % 4, 0u);

    CycloneWire cyclone(topic.handle());
    auto wire = cyclone.bytesOf(sample.get());
    ASSERT_TRUE(wire) << "no sample through a local Cyclone writer and reader";
    EXPECT_EQ(*bytes, *wire) << "serializeSample differs from Cyclone's serdata";

    // Our bytes back, through deserializeSample and through Cyclone's own reader path.
    ErasedSample back(*c.desc);
    ASSERT_TRUE(
        deserializeSample(topic.handle(), *c.desc, bytes->data(), bytes->size(), back.get()));
    EXPECT_EQ(firstDiff(c.to_json(sample.get()), c.to_json(back.get()), c.name), "");
    // Into the same sample again: its strings and sequences are reused or reallocated, not leaked.
    ASSERT_TRUE(
        deserializeSample(topic.handle(), *c.desc, bytes->data(), bytes->size(), back.get()));
    EXPECT_EQ(firstDiff(c.to_json(sample.get()), c.to_json(back.get()), c.name), "");
    ErasedSample by_cyclone(*c.desc);
    ASSERT_TRUE(cyclone.decode(*bytes, by_cyclone.get()));
    EXPECT_EQ(firstDiff(c.to_json(sample.get()), c.to_json(by_cyclone.get()), c.name), "");
  }
}

TEST(Ros2WireTypes, FoxglovesRos2CdrReadsOurBytesAndWeReadItsBytes) {
  if (const std::string why = nodeSkipReason(); !why.empty()) GTEST_SKIP() << why;
  TempDir dir;
  struct Written {
    const TypeCase* c;
    Entity topic;
    std::vector<std::uint8_t> bytes;
    json expected;
  };
  std::vector<Written> written;
  json manifest = {{"cases", json::array()}};
  for (const TypeCase& c : allTypes()) {
    Written w{&c, makeTopic(c), {}, {}};
    ASSERT_TRUE(w.topic.valid()) << c.name;
    ErasedSample sample(*c.desc);
    c.fill(sample.get());
    auto bytes = serializeSample(w.topic.handle(), *c.desc, sample.get());
    ASSERT_TRUE(bytes) << c.name << ": " << bytes.status().toString();
    w.bytes = std::move(*bytes);
    w.expected = c.to_json(sample.get());
    writeFile(dir.path / (c.name + ".cdr"), w.bytes);
    manifest["cases"].push_back({{"name", c.name},
                                 {"type", c.ros_type},
                                 {"cdr", c.name + ".cdr"},
                                 {"expected", w.expected},
                                 {"out", c.name + ".foxglove.cdr"}});
    written.push_back(std::move(w));
  }
  const fs::path manifest_path = dir.path / "manifest.json";
  std::ofstream(manifest_path) << manifest.dump(1);

  // (a) C++ -> Foxglove: the script decodes our bytes and compares with the JSON.
  std::string output;
  const int rc = runNodeCheck(manifest_path, output);
  ASSERT_EQ(rc, 0) << "Foxglove's MessageReader disagrees with divnav's bytes:\n" << output;
  std::printf("%s", output.c_str());  // one "ok <type>" line per type

  // (b) Foxglove -> C++: its MessageWriter's bytes of the same values.
  for (Written& w : written) {
    const TypeCase& c = *w.c;
    SCOPED_TRACE(c.name);
    const auto theirs = readFile(dir.path / (c.name + ".foxglove.cdr"));
    ASSERT_GE(theirs.size(), 4u);
    ErasedSample sample(*c.desc);
    const Status s =
        deserializeSample(w.topic.handle(), *c.desc, theirs.data(), theirs.size(), sample.get());
    ASSERT_TRUE(s) << s.toString();
    EXPECT_EQ(firstDiff(w.expected, c.to_json(sample.get()), c.name), "");
    // Cyclone's own reader path accepts them too.
    CycloneWire cyclone(w.topic.handle());
    ErasedSample filled(*c.desc);
    c.fill(filled.get());
    ASSERT_TRUE(cyclone.bytesOf(filled.get()));
    ErasedSample by_cyclone(*c.desc);
    ASSERT_TRUE(cyclone.decode(theirs, by_cyclone.get()));
    EXPECT_EQ(firstDiff(w.expected, c.to_json(by_cyclone.get()), c.name), "");
    // Byte for byte the same encoding, but for the trailing padding Cyclone adds.
    const std::vector<std::uint8_t> ours(
        w.bytes.begin(), w.bytes.begin() + static_cast<std::ptrdiff_t>(unpaddedSize(w.bytes)));
    std::vector<std::uint8_t> their_payload(theirs.begin() + 4, theirs.end());
    std::vector<std::uint8_t> our_payload(ours.begin() + 4, ours.end());
    EXPECT_EQ(our_payload, their_payload);
  }
}

TEST(Ros2WireTypes, TruncatedBuffersAreRefused) {
  for (const TypeCase& c : allTypes()) {
    SCOPED_TRACE(c.name);
    Entity topic = makeTopic(c);
    ErasedSample sample(*c.desc);
    c.fill(sample.get());
    auto bytes = serializeSample(topic.handle(), *c.desc, sample.get());
    ASSERT_TRUE(bytes);
    ErasedSample out(*c.desc);
    const json empty = c.to_json(out.get());
    // Every length short of the last field (the padding after it is not needed).
    for (std::size_t n = 0; n < unpaddedSize(*bytes); ++n) {
      const Status s = deserializeSample(topic.handle(), *c.desc, bytes->data(), n, out.get());
      ASSERT_FALSE(s) << n << " of " << bytes->size() << " bytes accepted";
      EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << s.toString();
    }
    EXPECT_EQ(firstDiff(empty, c.to_json(out.get()), c.name), "") << "sample changed on error";
  }
}

/// Little-endian uint32 at `off` of the payload (after the 4-byte header).
void putU32(std::vector<std::uint8_t>& b, std::size_t off, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[4 + off + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

TEST(Ros2WireTypes, CorruptedBuffersAreRefused) {
  const TypeCase& string_case = allTypes()[3];
  ASSERT_EQ(string_case.name, "String");
  Entity topic = makeTopic(string_case);
  String hello{};
  hello.data = const_cast<char*>("hello");
  auto good = serializeSample(topic.handle(), *string_case.desc, &hello);
  ASSERT_TRUE(good);
  // 00 01 00 02 | 06 00 00 00 | h e l l o \0 | 00 00
  ASSERT_EQ(good->size(), 16u);
  ASSERT_EQ((*good)[3], 2);
  const auto refused = [&](std::vector<std::uint8_t> b, const char* what) {
    ErasedSample out(*string_case.desc);
    const Status s =
        deserializeSample(topic.handle(), *string_case.desc, b.data(), b.size(), out.get());
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << what << ": " << s.toString();
    EXPECT_EQ(static_cast<String*>(out.get())->data, nullptr) << what;
  };
  {
    ErasedSample out(*string_case.desc);
    ASSERT_TRUE(deserializeSample(topic.handle(), *string_case.desc, good->data(), good->size(),
                                  out.get()));
    EXPECT_STREQ(static_cast<String*>(out.get())->data, "hello");
  }
  auto b = *good;
  putU32(b, 0, 0xffffffffu);
  refused(b, "string length past the end");
  b = *good;
  putU32(b, 0, 0);
  refused(b, "string length 0 (CDR strings carry their NUL)");
  b = *good;
  b[4 + 4 + 5] = 'x';
  refused(b, "string without its NUL");
  b = *good;
  b[1] = 0x0b;
  refused(b, "PL_CDR2 (mutable) encapsulation for a @final type");
  b = *good;
  b[1] = 0x03;
  refused(b, "PL_CDR (version 1) encapsulation");
  b = *good;
  b[0] = 0xff;
  b[1] = 0xff;
  refused(b, "unknown encapsulation identifier");
  refused({}, "empty buffer");
  refused({0x00, 0x01, 0x00}, "3 bytes");

  // A bool must be 0 or 1 (RegionOfInterest.do_rectify, after 4 uint32).
  const TypeCase& roi_case = allTypes()[18];
  ASSERT_EQ(roi_case.name, "RegionOfInterest");
  Entity roi_topic = makeTopic(roi_case);
  RegionOfInterest roi{};
  fill(roi, 0);
  auto roi_bytes = serializeSample(roi_topic.handle(), *roi_case.desc, &roi);
  ASSERT_TRUE(roi_bytes);
  (*roi_bytes)[4 + 16] = 7;
  ErasedSample roi_out(*roi_case.desc);
  EXPECT_EQ(deserializeSample(roi_topic.handle(), *roi_case.desc, roi_bytes->data(),
                              roi_bytes->size(), roi_out.get())
                .code(),
            ErrorCode::kInvalidArgument);

  // A sequence length far beyond the buffer (OccupancyGrid.data is the last field).
  const TypeCase& grid_case = allTypes()[20];
  ASSERT_EQ(grid_case.name, "OccupancyGrid");
  Entity grid_topic = makeTopic(grid_case);
  ErasedSample grid(*grid_case.desc);
  grid_case.fill(grid.get());
  auto grid_bytes = serializeSample(grid_topic.handle(), *grid_case.desc, grid.get());
  ASSERT_TRUE(grid_bytes);
  const std::size_t data_len_off = unpaddedSize(*grid_bytes) - 4 - 21 - 4;
  ASSERT_EQ((*grid_bytes)[4 + data_len_off], 21);
  putU32(*grid_bytes, data_len_off, 0x7fffffffu);
  ErasedSample grid_out(*grid_case.desc);
  EXPECT_EQ(deserializeSample(grid_topic.handle(), *grid_case.desc, grid_bytes->data(),
                              grid_bytes->size(), grid_out.get())
                .code(),
            ErrorCode::kInvalidArgument);
}

TEST(Ros2WireTypes, RandomBytesNeverCrashAndAreFreedWhenAccepted) {
  std::mt19937 rng(12345);
  for (const TypeCase& c : allTypes()) {
    SCOPED_TRACE(c.name);
    Entity topic = makeTopic(c);
    ErasedSample sample(*c.desc);
    c.fill(sample.get());
    auto good = serializeSample(topic.handle(), *c.desc, sample.get());
    ASSERT_TRUE(good);
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<std::uint8_t> b;
      if (trial % 2 == 0) {
        // Random bytes behind a valid header.
        b.resize(4 + rng() % 300);
        for (auto& x : b) x = static_cast<std::uint8_t>(rng());
        b[0] = 0x00;
        b[1] = 0x01;
      } else {
        // A valid sample with a few bytes flipped (lengths, NULs, bools get hit).
        b = *good;
        for (int i = 0; i < 3; ++i)
          b[4 + rng() % (b.size() - 4)] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      }
      ErasedSample out(*c.desc);
      const Status s = deserializeSample(topic.handle(), *c.desc, b.data(), b.size(), out.get());
      if (!s) {
        EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << s.toString();
      }
    }
  }
}

TEST(Ros2WireTypes, BigEndianCdrIsAccepted) {
  // builtin_interfaces/Time {sec = -2, nanosec = 0x01020304} as CDR_BE, written by hand.
  const TypeCase& time_case = allTypes()[0];
  ASSERT_EQ(time_case.name, "Time");
  Entity topic = makeTopic(time_case);
  const std::vector<std::uint8_t> be = {0x00, 0x00, 0x00, 0x00, 0xff, 0xff,
                                        0xff, 0xfe, 0x01, 0x02, 0x03, 0x04};
  Time t{};
  ASSERT_TRUE(deserializeSample(topic.handle(), *time_case.desc, be.data(), be.size(), &t));
  EXPECT_EQ(t.sec, -2);
  EXPECT_EQ(t.nanosec, 0x01020304u);
}

TEST(Ros2WireTypes, ATopicOfAnotherTypeIsRefused) {
  const TypeCase& point_case = allTypes()[5];
  const TypeCase& pose_case = allTypes()[7];
  ASSERT_EQ(point_case.name, "Point");
  ASSERT_EQ(pose_case.name, "Pose");
  Entity point_topic = makeTopic(point_case);
  Pose pose{};
  fill(pose, 0);
  auto bytes = serializeSample(point_topic.handle(), *pose_case.desc, &pose);
  ASSERT_FALSE(bytes);
  EXPECT_EQ(bytes.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(bytes.status().message().find("geometry_msgs::msg::dds_::Point_"), std::string::npos)
      << bytes.status().message();
  // Not a topic at all.
  auto not_topic = serializeSample(domain().participant.handle(), *pose_case.desc, &pose);
  EXPECT_FALSE(not_topic);
  std::vector<std::uint8_t> some(16, 0);
  some[1] = 1;
  EXPECT_FALSE(deserializeSample(0, *pose_case.desc, some.data(), some.size(), &pose));
}

}  // namespace
}  // namespace divnav::dds
