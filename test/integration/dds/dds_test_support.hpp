#pragma once
/// @file dds_test_support.hpp
/// Helpers for the DDS integration tests: an isolated domain per test process (unique domain id and
/// Discovery/Tag over deploy/cyclone/loopback.xml), waiting, sample builders, and re-running this
/// test binary as a peer process.

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/sample.hpp"
#include "divnav/dds/sequence.hpp"
#include "divnav/dds/waitset.hpp"

namespace divnav::dds::testing {

/// Text of deploy/cyclone/loopback.xml.
std::string loopbackConfigXml();

/// The domain and participant of one test process. The tag and domain id are exported in the
/// environment (DIVNAV_DDS_TAG, DIVNAV_DDS_DOMAIN) so peer processes spawned by the test join them.
struct TestDomain {
  Domain domain;
  Participant participant;
  dds_domainid_t id = 0;
  std::string tag;
};

/// Parent: a fresh tag and a domain id derived from the pid. Child: the ones in the environment.
Expected<TestDomain> joinTestDomain();

/// A topic name unique to the running gtest test (and prefix `base`).
std::string testTopicName(const std::string& base);

/// Polls pred every millisecond until it is true or timeout_ms passes. Returns pred's last value.
bool waitFor(const std::function<bool()>& pred, std::int64_t timeout_ms);

/// Waits until `reader` holds a not-yet-read sample (read condition on a waitset), up to
/// timeout_ms.
template <typename T>
bool waitForData(const Participant& participant, const Reader<T>& reader, std::int64_t timeout_ms) {
  auto ws = WaitSet::create(participant);
  auto rc = ReadCondition::create(reader);
  if (!ws || !rc || !ws->attach(*rc, 1)) return false;
  dds_attach_t token[1];
  auto n = ws->wait(token, timeout_ms * 1'000'000);
  return n && *n > 0;
}

/// Fills a width x height Observation with a pattern derived from `seed` into owned buffers.
struct ObservationBuffers {
  std::vector<std::uint8_t> rgb;
  std::vector<float> depth_m;
};
void fillObservation(Sample<divnav_msg_Observation>& msg, ObservationBuffers& buffers,
                     std::uint32_t width_px, std::uint32_t height_px, std::uint32_t seed);
/// Whether a received Observation carries exactly the pattern of `seed` (sizes, bytes, pose).
::testing::AssertionResult observationMatches(const divnav_msg_Observation& msg,
                                              std::uint32_t width_px, std::uint32_t height_px,
                                              std::uint32_t seed);

/// Runs this test binary again as a child with --gtest_filter=`test_filter` and extra environment
/// variables; waits up to timeout_ms (then kills it). Returns the child's exit code (-1: could not
/// start, -2: killed on timeout, 128+n: died of signal n).
int runChildTest(const std::string& test_filter, const std::map<std::string, std::string>& env,
                 std::int64_t timeout_ms);

/// Spawns the child without waiting; join with waitChild.
int spawnChildTest(const std::string& test_filter, const std::map<std::string, std::string>& env);
int waitChild(int pid, std::int64_t timeout_ms);

/// The child role requested through DIVNAV_DDS_CHILD_ROLE ("" in a normal test run).
std::string childRole();

}  // namespace divnav::dds::testing
