#pragma once
/// @file faults.hpp
/// `divnav faults run|list`: fault-injection scenarios against a running deployment. Each
/// scenario starts a layout of the core stages (integrate, update, query, select; one
/// `divnav process` per stage under `divnav launch`, the product's supervisor) isolated in its own
/// network namespace on loopback, drives it with a deterministic stream of synthetic posed RGB-D
/// frames (SIMULATION: the bench latency workload) at a fixed rate, injects one fault, measures,
/// and removes every process, namespace, mount and cgroup it made. The final map (the durable
/// map_tiles) and S_comb are compared, bitwise, with those of a fault-free run of the same
/// stream. Families: kill (SIGKILL, supervised restart), stop (SIGSTOP / SIGCONT), loss
/// (nftables in the namespace), partition (two namespaces joined by a veth pair), sensor (bad
/// data on the wire), wire (duplicates, reordering, clock jumps), overload (10x rate, a CPU
/// quota), memory (a memory limit), disk (read-only / full checkpoint folder), lvlm (a faulty
/// LVLM server behind the decomposer).

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"

namespace divnav::cli {

struct FaultRunOptions {
  double period_ms = 625.0;    ///< The stages' period and the frame period (1.6 Hz).
  int frames = 24;             ///< Frames of the workload.
  int fault_frame = 8;         ///< The fault is injected right after this frame is sent.
  double stall_s = 3.0;        ///< SIGSTOP length; the 10x burst length.
  std::string layout_file;     ///< A `divnav launch` layout (empty: one process per core stage).
  std::string cyclone_config;  ///< loopback.xml of the source tree by default.
  std::string work_dir;        ///< Where runs keep their files (default: a temp folder).
  bool progress = true;        ///< Progress lines on stderr.
  bool keep_files = false;     ///< Keep the run folders (logs, layouts) for a look afterwards.
  /// The time bounds of the verdicts (detection <= 1 s, recovery <= 3 periods, stall noticed in
  /// <= 2 periods) times this: 1 for the acceptance figures, more for a loaded test machine.
  double bound_scale = 1.0;
};

/// What one scenario measured. Times are wall-clock milliseconds on CLOCK_MONOTONIC; -1: not
/// applicable or not seen.
struct FaultScenarioResult {
  std::string scenario;
  std::string family;
  std::string description;
  bool ran = false;
  std::string skipped;  ///< Why it did not run (no privilege, a tool missing); empty if it ran.
  double period_ms = 0.0;
  double detection_ms = -1.0;  ///< Fault injected -> the system noticed it.
  std::string detected_by;     ///< supervisor | health silence | deadline | rejected | ...
  double recovery_ms = -1.0;   ///< Fault ended -> first valid output of a frame sent after it.
  int frames_sent = 0;
  int frames_back = 0;              ///< Frames whose candidates came back (the end of the graph).
  int periods_lost = 0;             ///< frames_sent - frames_back.
  std::uint64_t samples_lost = 0;   ///< Inputs lost inside the stages (health `lost` + `dropped`).
  std::uint64_t rejected = 0;       ///< Inputs rejected by validation (health `rejected`).
  std::uint64_t stale = 0;          ///< Inputs that came too old or did not come (health `stale`).
  std::optional<bool> map_equal;    ///< Final map tiles bitwise equal to the fault-free run.
  std::optional<bool> scomb_equal;  ///< Final S_comb bitwise equal to the fault-free run.
  double peak_rss_mib = 0.0;        ///< Largest peak RSS of a stage process.
  double rss_growth_mib = 0.0;      ///< RSS at the end minus after warm-up, summed (overload).
  int restarts = 0;                 ///< Restarts of the faulted stage's process by the launcher.
  int reported = 0;                 ///< Log lines reporting the fault (disk: checkpoint errors).
  std::vector<std::string> failed;  ///< The checks that failed (empty: pass).
  std::vector<std::string> notes;   ///< Extra figures and facts, one per line.
  bool pass() const noexcept { return ran && failed.empty(); }
};

struct FaultScenarioInfo {
  std::string name;
  std::string family;
  std::string description;
};

/// Every scenario, in run order.
std::vector<FaultScenarioInfo> faultScenarios();

/// Runs the scenarios named (or "all", or a family name such as "kill") one after the other,
/// each with a fault-free baseline of the same workload run first when it compares maps.
/// kInvalidArgument for an unknown name.
Expected<std::vector<FaultScenarioResult>> runFaultScenarios(const std::vector<std::string>& names,
                                                             const FaultRunOptions& options);

/// The console table (scenario, detection, recovery, periods lost, samples lost, map / S_comb
/// equal, verdict) and the JSON of a run.
std::string formatFaultTable(const std::vector<FaultScenarioResult>& results);
nlohmann::json faultResultsToJson(const std::vector<FaultScenarioResult>& results,
                                  const FaultRunOptions& options);

/// The LVLM family (faults_lvlm.cpp): a fake LVLM HTTP server on 127.0.0.1 that misbehaves in
/// `mode` (timeout, http-500, garbage, injection, dead), the decompose stage on it.
std::vector<FaultScenarioInfo> lvlmFaultScenarios();
FaultScenarioResult runLvlmFaultScenario(const std::string& name, const FaultRunOptions& options);

}  // namespace divnav::cli
