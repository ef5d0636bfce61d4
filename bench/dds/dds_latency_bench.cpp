// bench_dds_latency: one-way latency of a DDS hop (write -> reader's take) at several payload
// sizes,
//   inproc : writer and reader in one process (Cyclone's local delivery, no network)
//   2proc  : a second process (this program re-run as "pong") on UDP loopback
// and, with --ddsperf, ddsperf ping/pong at the same sizes in the same run (ddsperf reports RTT/2).
// Payload: PatchEmbeddings with N floats (the largest topic family's layout). Stamps are
// CLOCK_MONOTONIC, shared by processes on one host, so the 2proc one-way time is measured directly
// (pong stamps its receive time into the echo); RTT/2 is printed next to it for ddsperf comparison.
// Config: deploy/cyclone/loopback.xml with a per-run Discovery/Tag.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/sequence.hpp"
#include "divnav/dds/waitset.hpp"
#include "divnav/dds/writer.hpp"
#include "divnav/runtime/clock.hpp"

extern char** environ;

namespace {

using namespace divnav::dds;
using Msg = divnav_msg_PatchEmbeddings;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Stats {
  double p50_us = 0, p90_us = 0, p99_us = 0, max_us = 0;
  std::size_t n = 0;
};

Stats stats(std::vector<std::int64_t> ns) {
  Stats s;
  s.n = ns.size();
  if (ns.empty()) return s;
  std::sort(ns.begin(), ns.end());
  auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(q * static_cast<double>(ns.size() - 1) + 0.5);
    return static_cast<double>(ns[std::min(i, ns.size() - 1)]) / 1000.0;
  };
  s.p50_us = at(0.5);
  s.p90_us = at(0.9);
  s.p99_us = at(0.99);
  s.max_us = static_cast<double>(ns.back()) / 1000.0;
  return s;
}

bool waitData(const WaitSet& ws, std::int64_t timeout_ms) {
  dds_attach_t token[1];
  auto n = ws.wait(token, timeout_ms * 1'000'000);
  return n && *n > 0;
}

struct Endpoints {
  Topic<Msg> ping_topic, pong_topic;
  Writer<Msg> writer;
  Reader<Msg> reader;
  ReadCondition rc;
  WaitSet ws;
};

/// writer on `out_name`, reader (+ waitset) on `in_name`.
bool makeEndpoints(const Participant& pp, const std::string& out_name, const std::string& in_name,
                   Endpoints& e) {
  QosBuilder qos;
  qos.reliable(10'000).keepLast(1);
  auto out_topic = Topic<Msg>::create(pp, out_name);
  auto in_topic =
      out_name == in_name ? Topic<Msg>::create(pp, out_name) : Topic<Msg>::create(pp, in_name);
  if (!out_topic || !in_topic) return false;
  e.ping_topic = std::move(*out_topic);
  e.pong_topic = std::move(*in_topic);
  auto w = Writer<Msg>::create(pp, e.ping_topic, qos.get());
  auto r = Reader<Msg>::create(pp, e.pong_topic, qos.get());
  if (!w || !r) return false;
  e.writer = std::move(*w);
  e.reader = std::move(*r);
  auto rc = ReadCondition::create(e.reader);
  auto ws = WaitSet::create(pp);
  if (!rc || !ws || !ws->attach(*rc, 1)) return false;
  e.rc = std::move(*rc);
  e.ws = std::move(*ws);
  return true;
}

int runPong(const Participant& pp) {
  Endpoints e;
  if (!makeEndpoints(pp, "bench/pong", "bench/ping", e)) return 2;
  Sample<Msg> msg;
  for (;;) {
    if (!waitData(e.ws, 30'000)) return 0;  // parent gone
    dds_sample_info_t info{};
    for (;;) {
      auto got = e.reader.takeNext(msg, info);
      if (!got || !*got) break;
      if (msg->grid_rows == 0) return 0;  // stop marker
      msg->header.source_stamp_ns =
          divnav::runtime::monotonicNowNs();  // receive time, for the one-way figure
      (void)e.writer.write(msg.get());
    }
  }
}

struct Result {
  std::size_t bytes;
  Stats one_way;
  Stats half_rtt;
};

/// Sends `samples` pings of `floats` floats at `rate_hz` (0: back to back) and collects latencies.
Result measure(Endpoints& e, bool two_process, std::size_t floats, int samples, double rate_hz) {
  std::vector<float> payload(floats, 0.25f);
  std::vector<std::int64_t> one_way, half_rtt;
  Sample<Msg> out;
  Sample<Msg> in;
  out->grid_rows = 1;
  out->grid_cols = 1;
  out->dim = static_cast<std::uint32_t>(floats);
  lend(out->data, payload.data(), payload.size());
  const auto period = rate_hz > 0
                          ? std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate_hz))
                          : std::chrono::nanoseconds(0);
  auto next = std::chrono::steady_clock::now();
  const int warmup = 5;
  for (int i = 0; i < samples + warmup; ++i) {
    if (rate_hz > 0) {
      std::this_thread::sleep_until(next);
      next += period;
    }
    out->header.seq = static_cast<std::uint64_t>(i);
    out->header.publish_ns = divnav::runtime::monotonicNowNs();
    if (!e.writer.write(out.get())) continue;
    bool got_it = false;
    while (!got_it) {
      if (!waitData(e.ws, 5'000)) break;
      dds_sample_info_t info{};
      auto got = e.reader.takeNext(in, info);
      got_it = got && *got && in->header.seq == static_cast<std::uint64_t>(i);
    }
    const std::int64_t now = divnav::runtime::monotonicNowNs();
    if (!got_it || i < warmup) continue;
    if (two_process) {
      one_way.push_back(in->header.source_stamp_ns - in->header.publish_ns);
      half_rtt.push_back((now - in->header.publish_ns) / 2);
    } else {
      one_way.push_back(now - in->header.publish_ns);
    }
  }
  return Result{floats * sizeof(float), stats(one_way), stats(half_rtt)};
}

int spawnSelf(const char* self, const std::string& role) {
  std::vector<std::string> env;
  for (char** p = environ; *p != nullptr; ++p) env.emplace_back(*p);
  env.push_back("DIVNAV_BENCH_ROLE=" + role);
  std::vector<char*> envp;
  for (auto& s : env) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::string arg0(self);
  char* argv[] = {arg0.data(), nullptr};
  pid_t pid = 0;
  return posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, argv, envp.data()) == 0 ? pid : -1;
}

std::string rateLabel(double rate_hz) {
  if (rate_hz <= 0) return "b2b";
  char text[32];
  std::snprintf(text, sizeof(text), "%gHz", rate_hz);
  return text;
}

void print(const char* mode, double rate_hz, const Result& r) {
  std::printf("%-7s %9zu B  %6s  one-way p50 %9.1f  p90 %9.1f  p99 %9.1f  max %9.1f us  (n=%zu)",
              mode, r.bytes, rateLabel(rate_hz).c_str(), r.one_way.p50_us, r.one_way.p90_us,
              r.one_way.p99_us, r.one_way.max_us, r.one_way.n);
  if (r.half_rtt.n > 0) std::printf("  | RTT/2 p50 %9.1f us", r.half_rtt.p50_us);
  std::printf("\n");
}

std::string sizeArg(std::size_t bytes) {
  return bytes % 1024 == 0 ? std::to_string(bytes / 1024) + "k" : std::to_string(bytes);
}

}  // namespace

int main(int argc, char** argv) {
  const char* role = std::getenv("DIVNAV_BENCH_ROLE");
  const std::string config =
      readFile(std::string(DIVNAV_SOURCE_DIR) + "/deploy/cyclone/loopback.xml");
  const dds_domainid_t domain_id = 7;
  if (role == nullptr) {
    std::random_device rd;
    const std::string tag = "divnav-bench-" + std::to_string(getpid()) + "-" + std::to_string(rd());
    setenv("DIVNAV_DDS_TAG", tag.c_str(), 1);
  }
  auto domain = Domain::create(domain_id, config);
  if (!domain) {
    std::fprintf(stderr, "%s\n", domain.status().toString().c_str());
    return 1;
  }
  auto pp = Participant::create(domain_id);
  if (!pp) {
    std::fprintf(stderr, "%s\n", pp.status().toString().c_str());
    return 1;
  }
  if (role != nullptr && std::string(role) == "pong") return runPong(*pp);

  CLI::App app{"bench_dds_latency: one-way DDS latency, in-process vs two processes"};
  std::vector<std::size_t> sizes = {1024, 65536, 524288, 2949120};
  int samples = 200;
  double rate_hz = 20.0;
  bool with_ddsperf = false;
  int ddsperf_seconds = 5;
  app.add_option("--sizes", sizes, "payload bytes (multiples of 4, <= 4 MiB)")->delimiter(',');
  app.add_option("--samples", samples, "samples per size and mode");
  app.add_option("--rate", rate_hz, "ping rate in Hz (0 = back to back)");
  app.add_flag("--ddsperf", with_ddsperf, "also run ddsperf ping/pong at each size");
  app.add_option("--ddsperf-seconds", ddsperf_seconds, "duration of each ddsperf run");
  CLI11_PARSE(app, argc, argv);

  std::printf("# config deploy/cyclone/loopback.xml, tag %s; GLIBC_TUNABLES=%s\n",
              std::getenv("DIVNAV_DDS_TAG"),
              std::getenv("GLIBC_TUNABLES") ? std::getenv("GLIBC_TUNABLES") : "(unset)");
  for (std::size_t bytes : sizes) {
    if (bytes % 4 != 0 || bytes == 0 || bytes / 4 > divnav_msg_kMaxPatchFloats) {
      std::fprintf(stderr, "size %zu: must be a positive multiple of 4 up to 4 MiB\n", bytes);
      return 1;
    }
  }
  {
    Endpoints e;
    if (!makeEndpoints(*pp, "bench/loop", "bench/loop", e)) return 1;
    for (std::size_t bytes : sizes)
      print("inproc", rate_hz, measure(e, false, bytes / 4, samples, rate_hz));
  }
  {
    Endpoints e;
    if (!makeEndpoints(*pp, "bench/ping", "bench/pong", e)) return 1;
    const int child = spawnSelf(argv[0], "pong");
    if (child <= 0) return 1;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    for (;;) {
      auto w = e.writer.publicationMatched();
      auto r = e.reader.subscriptionMatched();
      if (w && r && w->current_count > 0 && r->current_count > 0) break;
      if (std::chrono::steady_clock::now() > deadline) {
        std::fprintf(stderr, "pong process not discovered\n");
        return 1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    for (std::size_t bytes : sizes)
      print("2proc", rate_hz, measure(e, true, bytes / 4, samples, rate_hz));
    Sample<Msg> stop;  // grid_rows == 0
    (void)e.writer.write(stop.get());
    (void)e.writer.waitForAcks(2000);
    int status = 0;
    waitpid(child, &status, 0);
  }
  if (with_ddsperf) {
    const std::string uri =
        "file://" + std::string(DIVNAV_SOURCE_DIR) + "/deploy/cyclone/loopback.xml";
    setenv("CYCLONEDDS_URI", uri.c_str(), 1);
    for (std::size_t bytes : sizes) {
      const std::string rate = rate_hz > 0 ? rateLabel(rate_hz) + " " : "";
      const std::string cmd = "ddsperf -i 8 -D " + std::to_string(ddsperf_seconds + 2) +
                              " pong >/dev/null 2>&1 & sleep 0.5; ddsperf -i 8 -D " +
                              std::to_string(ddsperf_seconds) + " ping " + rate + "size " +
                              sizeArg(bytes) + " 2>&1 | grep -E 'mean' | tail -1; wait";
      std::printf("ddsperf %9zu B  %6s  (RTT/2, us): ", bytes, rate_hz > 0 ? rate.c_str() : "b2b");
      std::fflush(stdout);
      if (std::system(cmd.c_str()) != 0) std::printf("(ddsperf failed)\n");
    }
  }
  return 0;
}
