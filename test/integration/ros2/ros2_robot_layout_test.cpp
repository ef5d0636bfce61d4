// End to end from ROS 2 in to ROS 2 out (issue 16): a ROS 2 camera + odometry stream of the
// simulated house (`divnav sim-ros2`, MCAP) is replayed over DDS (`divnav replay --restamp`) into
// the mapping part of deploy/layouts/ros2-robot.yaml run by `divnav launch` (ros2_ingest, encode,
// integrate, update, ros2_out, each process as in the layout); the nav_msgs/OccupancyGrid it
// publishes on /divnav/navigable must equal, cell for cell, the grid of the map built in this
// process from the same recorded messages (decoded here, the pose composed here, a Mapper).
// SIMULATION: the house is the simulator's, and the encoder is the colour stand-in (the grid
// does not depend on the features). Real binaries, the test's own DDS domain.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "dds_test_support.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/serialized.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/map/exploration_layers.hpp"
#include "divnav/mapping/mapper.hpp"
#include "divnav/mcap/mcap_reader.hpp"
#include "divnav/perception/colour_patch_encoder.hpp"
#include "divnav/ros2/ros2_types.hpp"
#include "divnav/sim/agent.hpp"
#include "divnav_process.hpp"

namespace divnav {
namespace {

namespace fs = std::filesystem;
using dds::testing::joinTestDomain;

pid_t spawnDivnav(const std::vector<std::string>& args, const fs::path& log) {
  return testing::spawnDivnav(DIVNAV_CLI, args, log);
}
int waitDivnav(pid_t pid, double timeout_s) { return testing::waitDivnav(pid, timeout_s, 10.0); }
std::string readFile(const fs::path& p) { return testing::readTextFile(p); }

/// The camera mount of the simulated robot (what `divnav sim-ros2` prints): base -> optical.
Eigen::Matrix4d simCameraMount() { return sim::cameraPose(sim::AgentPose{}, sim::AgentConfig{}); }

constexpr int kFeatureDim = 16;
constexpr int kPatchGrid = 8;

/// deploy/layouts/ros2-robot.yaml cut to its mapping part (the stages that need no models and
/// no queries), on the simulated house: the sim map preset, the colour stand-in encoder, the
/// simulated robot's camera mount, this test's DDS domain (from the environment).
YAML::Node mappingLayout() {
  YAML::Node layout =
      YAML::LoadFile(std::string(DIVNAV_SOURCE_DIR) + "/deploy/layouts/ros2-robot.yaml");
  const Eigen::Matrix4d T_B_C = simCameraMount();
  Eigen::Quaterniond q(Eigen::Matrix3d(T_B_C.block<3, 3>(0, 0)));
  const std::vector<std::string> keep = {"ros2_ingest", "encode", "integrate", "update",
                                         "ros2_out"};
  YAML::Node processes(YAML::NodeType::Sequence);
  for (YAML::Node p : layout["processes"]) {
    YAML::Node stages(YAML::NodeType::Sequence);
    for (YAML::Node s : p["stages"]) {
      const std::string type = s["type"].as<std::string>();
      if (std::find(keep.begin(), keep.end(), type) == keep.end()) continue;
      if (type == "ros2_ingest" || type == "ros2_out") {
        s["camera_x_m"] = T_B_C(0, 3);
        s["camera_y_m"] = T_B_C(1, 3);
        s["camera_z_m"] = T_B_C(2, 3);
        s["camera_qx"] = q.x();
        s["camera_qy"] = q.y();
        s["camera_qz"] = q.z();
        s["camera_qw"] = q.w();
      }
      if (type == "ros2_ingest") s["publish_period_ms"] = 0;  // every replayed frame
      if (type == "encode") {
        YAML::Node e;
        for (const char* k : {"type", "name", "period_ms", "phase_ms"}) {
          if (s[k]) e[k] = s[k];
        }
        e["backend"] = "colour";
        e["dim"] = kFeatureDim;
        e["grid_rows"] = kPatchGrid;
        e["grid_cols"] = kPatchGrid;
        s = e;
      }
      if (s["map"]) {
        s["map"] = YAML::Load("{preset: sim, feature_dim: " + std::to_string(kFeatureDim) + "}");
      }
      if (s["checkpoint_path"]) s.remove("checkpoint_path");
      stages.push_back(s);
    }
    if (stages.size() == 0) continue;
    YAML::Node q2 = p;
    q2["stages"] = stages;
    processes.push_back(q2);
  }
  layout["processes"] = processes;
  layout["restart_limit"] = 0;
  layout["dds"] =
      YAML::Load("{config: " + std::string(DIVNAV_SOURCE_DIR) + "/deploy/cyclone/loopback.xml}");
  return layout;
}

/// The grid the map of the recorded frames gives, built here: every frame decoded from the MCAP
/// with Cyclone's reader path, T_W_C = odometry (base in odom) x camera mount, colour stand-in
/// features, a Mapper with the layout's map and integration config.
struct Reference {
  std::vector<std::int8_t> data;
  int size_x = 0, size_y = 0;
  int frames = 0;
};

Expected<Reference> referenceGrid(const dds::Participant& p, const fs::path& mcap_file,
                                  const YAML::Node& update_stage) {
  auto map = graph::parseMapConfig(update_stage["map"], "update");
  if (!map) return map.status();
  MapperConfig mc;
  mc.map = *map;
  mc.integration = IntegrationConfig::simulation();
  auto mapper = Mapper::create(mc);
  if (!mapper) return mapper.status();
  ColourPatchEncoder encoder(kPatchGrid, kPatchGrid, kFeatureDim);
  auto image_topic = dds::Topic<sensor_msgs_msg_dds__Image_>::create(p, "rt/ref_image");
  auto info_topic = dds::Topic<sensor_msgs_msg_dds__CameraInfo_>::create(p, "rt/ref_info");
  auto odom_topic = dds::Topic<nav_msgs_msg_dds__Odometry_>::create(p, "rt/ref_odom");
  if (!image_topic || !info_topic || !odom_topic) {
    return Status(ErrorCode::kInternal, "reference topics");
  }
  auto reader = mcap::Reader::open(mcap_file.string());
  if (!reader) return reader.status();
  dds::Sample<sensor_msgs_msg_dds__Image_> image;
  dds::Sample<sensor_msgs_msg_dds__CameraInfo_> info;
  dds::Sample<nav_msgs_msg_dds__Odometry_> odom;
  std::vector<std::uint8_t> rgb;
  std::vector<float> depth;
  CameraIntrinsics K;
  Eigen::Matrix4d T_O_B = Eigen::Matrix4d::Identity();
  const Eigen::Matrix4d T_B_C = simCameraMount();
  Reference ref;
  mcap::MessageView m;
  for (;;) {
    auto got = (*reader)->next(m);
    if (!got) return got.status();
    if (!*got) break;
    const std::string& topic = (*reader)->channels().at(m.channel_id).topic;
    if (topic == "/odom") {
      if (Status s = dds::deserializeSample(*odom_topic, m.data, m.size, odom.get()); !s) return s;
      const auto& pp = odom.get().pose.pose;
      const Eigen::Quaterniond q(pp.orientation.w, pp.orientation.x, pp.orientation.y,
                                 pp.orientation.z);
      T_O_B.setIdentity();
      T_O_B.block<3, 3>(0, 0) = q.normalized().toRotationMatrix();
      T_O_B.block<3, 1>(0, 3) = Eigen::Vector3d(pp.position.x, pp.position.y, pp.position.z);
    } else if (topic == "/camera/color/camera_info") {
      if (Status s = dds::deserializeSample(*info_topic, m.data, m.size, info.get()); !s) return s;
      const auto& c = info.get();
      K = {c.k[0], c.k[4], c.k[2], c.k[5], static_cast<int>(c.width), static_cast<int>(c.height)};
    } else if (topic == "/camera/color/image_raw") {
      if (Status s = dds::deserializeSample(*image_topic, m.data, m.size, image.get()); !s) {
        return s;
      }
      rgb.assign(image.get().data._buffer, image.get().data._buffer + image.get().data._length);
    } else if (topic == "/camera/aligned_depth_to_color/image_raw") {
      if (Status s = dds::deserializeSample(*image_topic, m.data, m.size, image.get()); !s) {
        return s;
      }
      depth.resize(image.get().data._length / sizeof(float));
      std::memcpy(depth.data(), image.get().data._buffer, depth.size() * sizeof(float));
      // The colour image came just before: one frame.
      PatchGrid grid;
      if (Status s = encoder.encode({{rgb.data(), K.width_px, K.height_px}, {}}, grid); !s) {
        return s;
      }
      FrameInput f;
      f.depth = {depth.data(), K.width_px, K.height_px};
      f.intrinsics = K;
      f.T_W_C = T_O_B * T_B_C;
      f.patches = grid.view();
      if (Status s = mapper->integrateFrame(f); !s) return s;
      ++ref.frames;
    }
  }
  ExplorationLayers layers;
  computeExplorationLayers(mapper->map(), layers);
  ref.size_x = layers.size_x;
  ref.size_y = layers.size_y;
  ref.data.resize(layers.navigable.size());
  for (std::size_t i = 0; i < ref.data.size(); ++i) {
    ref.data[i] = layers.navigable[i] == 0 ? 100 : (layers.observed[i] == 0 ? -1 : 0);
  }
  return ref;
}

TEST(Ros2RobotLayout, AReplayedRos2StreamOfTheHouseGivesTheOccupancyGridOfTheInProcessMap) {
  auto dom = joinTestDomain();  // exports this test's domain and tag to the children
  ASSERT_TRUE(dom) << dom.status().toString();
  const fs::path dir =
      fs::temp_directory_path() / ("divnav-ros2-layout-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string loopback = std::string(DIVNAV_SOURCE_DIR) + "/deploy/cyclone/loopback.xml";
  constexpr int kFrames = 12;

  // 1. The stream.
  const fs::path bag = dir / "house.mcap";
  pid_t pid = spawnDivnav({"sim-ros2", "--out", bag.string(), "--seed", "2", "--frames",
                           std::to_string(kFrames), "--image-px", "96", "--dds-config", loopback},
                          dir / "sim-ros2.log");
  ASSERT_GT(pid, 0);
  ASSERT_EQ(waitDivnav(pid, 60), 0) << readFile(dir / "sim-ros2.log");

  // 2. The layout's mapping part, launched.
  const YAML::Node layout = mappingLayout();
  YAML::Node update_stage;
  for (const YAML::Node& p : layout["processes"]) {
    for (const YAML::Node& s : p["stages"]) {
      if (s["type"].as<std::string>() == "update") update_stage = s;
    }
  }
  ASSERT_TRUE(update_stage) << "the ros2-robot layout has no update stage";
  {
    std::ofstream out(dir / "layout.yaml");
    out << layout;
  }
  // The grid, as rviz would read it: reliable, transient local (the newest one).
  auto grid_topic =
      dds::Topic<nav_msgs_msg_dds__OccupancyGrid_>::create(dom->participant, "rt/divnav/navigable");
  ASSERT_TRUE(grid_topic);
  auto grid_reader = dds::Reader<nav_msgs_msg_dds__OccupancyGrid_>::create(
      dom->participant, *grid_topic,
      dds::QosBuilder().reliable().transientLocal().keepLast(1).get());
  ASSERT_TRUE(grid_reader) << grid_reader.status().toString();
  const pid_t launch = spawnDivnav({"launch", (dir / "layout.yaml").string()}, dir / "launch.log");
  ASSERT_GT(launch, 0);

  // 3. The replay, at half speed so that every frame goes through every stage; it waits for the
  // ingest's readers (the processes starting).
  pid = spawnDivnav({"replay", bag.string(), "--restamp", "--rate", "0.5", "--discovery-wait-s",
                     "60", "--dds-config", loopback},
                    dir / "replay.log");
  ASSERT_GT(pid, 0);
  const int replay_code = waitDivnav(pid, 180);
  EXPECT_EQ(replay_code, 0) << readFile(dir / "replay.log");

  // 4. The newest grid once no new one came for 4 s (the last frame is then in it).
  dds::Sample<nav_msgs_msg_dds__OccupancyGrid_> grid;
  int grids = 0;
  auto last = std::chrono::steady_clock::now();
  const auto give_up = last + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() - last < std::chrono::seconds(4) &&
         std::chrono::steady_clock::now() < give_up) {
    dds_sample_info_t info{};
    auto got = grid_reader->takeNext(grid, info);
    if (got && *got && info.valid_data) {
      ++grids;
      last = std::chrono::steady_clock::now();
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  kill(launch, SIGINT);
  (void)waitDivnav(launch, 30);
  const std::string launch_log = readFile(dir / "launch.log");
  ASSERT_GT(grids, 0) << "no OccupancyGrid on /divnav/navigable\n" << launch_log;

  // 5. The same frames mapped here.
  auto ref = referenceGrid(dom->participant, bag, update_stage);
  ASSERT_TRUE(ref) << ref.status().toString();
  EXPECT_EQ(ref->frames, kFrames);
  const auto& g = grid.get();
  ASSERT_EQ(static_cast<int>(g.info.width), ref->size_x);
  ASSERT_EQ(static_cast<int>(g.info.height), ref->size_y);
  ASSERT_EQ(g.data._length, ref->data.size());
  std::size_t occupied = 0, free_cells = 0, differ = 0;
  for (std::size_t i = 0; i < ref->data.size(); ++i) {
    const auto got = static_cast<std::int8_t>(g.data._buffer[i]);
    occupied += ref->data[i] == 100 ? 1 : 0;
    free_cells += ref->data[i] == 0 ? 1 : 0;
    differ += got != ref->data[i] ? 1 : 0;
  }
  // A map of the house, not an empty one.
  EXPECT_GT(occupied, 100u);
  EXPECT_GT(free_cells, 100u);
  EXPECT_EQ(differ, 0u) << "of " << ref->data.size() << " cells (" << occupied << " occupied, "
                        << free_cells << " free in the reference); " << grids << " grids received\n"
                        << launch_log;
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace divnav
