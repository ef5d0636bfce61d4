#include "dds_test_support.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

extern char** environ;

namespace divnav::dds::testing {

std::string loopbackConfigXml() {
  std::ifstream in(std::string(DIVNAV_SOURCE_DIR) + "/deploy/cyclone/loopback.xml");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string childRole() {
  const char* role = std::getenv("DIVNAV_DDS_CHILD_ROLE");
  return role == nullptr ? std::string() : std::string(role);
}

Expected<TestDomain> joinTestDomain() {
  TestDomain out;
  const char* tag = std::getenv("DIVNAV_DDS_TAG");
  const char* id = std::getenv("DIVNAV_DDS_DOMAIN");
  if (!childRole().empty() && tag != nullptr && id != nullptr) {
    out.tag = tag;
    out.id = static_cast<dds_domainid_t>(std::atoi(id));
  } else {
    std::random_device rd;
    out.tag = "divnav-test-" + std::to_string(getpid()) + "-" + std::to_string(rd());
    // Ports are 7400 + 250 * id: keep id <= 230. The tag, not the id, is what isolates runs.
    out.id = static_cast<dds_domainid_t>(1 + getpid() % 200);
    setenv("DIVNAV_DDS_TAG", out.tag.c_str(), 1);
    setenv("DIVNAV_DDS_DOMAIN", std::to_string(out.id).c_str(), 1);
  }
  auto domain = Domain::create(out.id, loopbackConfigXml());
  if (!domain) return domain.status();
  out.domain = std::move(*domain);
  auto participant = Participant::create(out.id);
  if (!participant) return participant.status();
  out.participant = std::move(*participant);
  return out;
}

std::string testTopicName(const std::string& base) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = base;
  if (const char* prefix = std::getenv("DIVNAV_DDS_TOPIC_SUFFIX"); prefix != nullptr) {
    name += "/";
    name += prefix;
  } else if (info != nullptr) {
    name += "/";
    name += info->test_suite_name();
    name += "_";
    name += info->name();
  }
  // Cyclone accepts letters, digits, '_' and '/' in topic names.
  for (char& c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '/';
    if (!ok) c = '_';
  }
  return name;
}

bool waitFor(const std::function<bool()>& pred, std::int64_t timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= deadline) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

namespace {
std::uint8_t rgbAt(std::size_t i, std::uint32_t seed) {
  return static_cast<std::uint8_t>((i * 7 + seed * 13) & 0xffu);
}
float depthAt(std::size_t i, std::uint32_t seed) {
  return 0.5f + static_cast<float>((i + seed) % 1000) * 0.005f;
}
}  // namespace

void fillObservation(Sample<divnav_msg_Observation>& msg, ObservationBuffers& buffers,
                     std::uint32_t width_px, std::uint32_t height_px, std::uint32_t seed) {
  const std::size_t pixels = static_cast<std::size_t>(width_px) * height_px;
  buffers.rgb.resize(pixels * 3);
  buffers.depth_m.resize(pixels);
  for (std::size_t i = 0; i < buffers.rgb.size(); ++i) buffers.rgb[i] = rgbAt(i, seed);
  for (std::size_t i = 0; i < pixels; ++i) buffers.depth_m[i] = depthAt(i, seed);
  divnav_msg_Observation& m = msg.get();
  m.header.source_stamp_ns = 1'000'000'000LL * seed;
  m.header.source_seq = seed;
  m.header.seq = seed;
  m.header.publish_ns = 0;
  std::snprintf(m.frame_id, sizeof(m.frame_id), "camera");
  m.width_px = width_px;
  m.height_px = height_px;
  lend(m.rgb, buffers.rgb.data(), buffers.rgb.size());
  lend(m.depth_m, buffers.depth_m.data(), buffers.depth_m.size());
  m.fx_px = m.fy_px = 320.0;
  m.cx_px = (width_px - 1) / 2.0;
  m.cy_px = (height_px - 1) / 2.0;
  // Camera looking along world +x (a rotation), 0.88 m above the floor, at x = seed.
  const double T[16] = {0, 0, 1, static_cast<double>(seed), -1, 0, 0, 2.0, 0, -1, 0, 0.88, 0,
                        0, 0, 1};
  for (int i = 0; i < 16; ++i) m.T_W_C[i] = T[i];
}

::testing::AssertionResult observationMatches(const divnav_msg_Observation& msg,
                                              std::uint32_t width_px, std::uint32_t height_px,
                                              std::uint32_t seed) {
  const std::size_t pixels = static_cast<std::size_t>(width_px) * height_px;
  if (msg.width_px != width_px || msg.height_px != height_px) {
    return ::testing::AssertionFailure() << "size " << msg.width_px << "x" << msg.height_px;
  }
  if (msg.header.source_seq != seed) {
    return ::testing::AssertionFailure()
           << "source_seq " << msg.header.source_seq << " != " << seed;
  }
  if (msg.rgb._length != pixels * 3 || msg.depth_m._length != pixels) {
    return ::testing::AssertionFailure()
           << "lengths " << msg.rgb._length << ", " << msg.depth_m._length;
  }
  for (std::size_t i = 0; i < pixels * 3; ++i) {
    if (msg.rgb._buffer[i] != rgbAt(i, seed)) {
      return ::testing::AssertionFailure() << "rgb byte " << i << " differs";
    }
  }
  for (std::size_t i = 0; i < pixels; ++i) {
    if (msg.depth_m._buffer[i] != depthAt(i, seed)) {
      return ::testing::AssertionFailure() << "depth " << i << " differs";
    }
  }
  if (msg.T_W_C[3] != static_cast<double>(seed) || msg.T_W_C[11] != 0.88 ||
      std::string(msg.frame_id) != "camera") {
    return ::testing::AssertionFailure() << "pose or frame id differs";
  }
  return ::testing::AssertionSuccess();
}

int spawnChildTest(const std::string& test_filter, const std::map<std::string, std::string>& env) {
  std::vector<std::string> env_strings;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    const std::string key = entry.substr(0, entry.find('='));
    if (env.count(key) == 0) env_strings.push_back(entry);
  }
  for (const auto& [k, v] : env) env_strings.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::string self = "/proc/self/exe";
  std::string filter = "--gtest_filter=" + test_filter;
  char* argv[] = {self.data(), filter.data(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, argv, envp.data()) != 0) return -1;
  return pid;
}

int waitChild(int pid, std::int64_t timeout_ms) {
  if (pid <= 0) return -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      if (WIFEXITED(status)) return WEXITSTATUS(status);
      if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
      return -1;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -2;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

int runChildTest(const std::string& test_filter, const std::map<std::string, std::string>& env,
                 std::int64_t timeout_ms) {
  return waitChild(spawnChildTest(test_filter, env), timeout_ms);
}

}  // namespace divnav::dds::testing
