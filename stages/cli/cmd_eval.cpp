// `divnav eval`: SIMULATION ONLY. MultiON-style evaluation: N seeded episodes (episode k: the
// house of seed S + k / P and its 3-target episode k % P, P episodes per house, targets drawn
// across every instruction kind) through the whole co-located graph in lockstep on simulated
// time (or, --transport dds, every stage its own process over DDS on the wall clock), in parallel
// worker processes (fork), scored from the simulator's ground truth. Writes per-episode results
// and the summary (SRAT, Progress, Success, FP, TNF with its causes, per-object SR, SPL,
// validations, by instruction kind and by number of relations) as JSON.
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "command_registry.hpp"
#include "demo_over_dds.hpp"
#include "divnav/eval/episode_runner.hpp"
#include "divnav/eval/metrics.hpp"
#include "divnav/sim/episode.hpp"
#include "progress.hpp"
#include "run_options.hpp"

namespace {

using namespace divnav;

struct EvalOptions {
  int episodes = 100;
  std::uint64_t seed = 1;
  std::string protocol = "multion";
  std::string json_path = "eval.json";
  int jobs = 1;
  cli::RunOptions run;
  std::string transport = "lockstep";
  cli::DemoDdsOptions dds;  ///< out_dir and quiet are set per episode.
  int episodes_per_house = 5;
  std::string kinds;  ///< Comma-separated instruction kinds; empty: all.
  bool verbose = false;
};

std::string runOne(const EvalOptions& o, const eval::EpisodeRunConfig& rc,
                   const sim::EpisodeConfig& ec, int k) {
  const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(k / o.episodes_per_house);
  auto gen = eval::generateEpisode(seed, k % o.episodes_per_house, ec);
  if (!gen) {
    nlohmann::json j = {
        {"episode_id", k}, {"scene_seed", seed}, {"error", gen.status().toString()}};
    return j.dump();
  }
  gen->episode.id = k;
  Expected<eval::EpisodeResult> r = Status(ErrorCode::kInternal, "not run");
  if (o.transport == "dds") {
    // Every stage its own process over DDS on the wall clock, as `divnav demo` runs them.
    cli::DemoDdsOptions d = o.dds;  // checked once in runEval
    d.out_dir = o.json_path + ".dds/episode-" + std::to_string(k);
    d.quiet = true;
    std::error_code dir_error;
    std::filesystem::create_directories(d.out_dir, dir_error);
    r = cli::runEpisodeOverDds(*gen, rc, d, nullptr, {}, nullptr);
  } else {
    r = eval::runEpisode(gen->scene, gen->episode, rc);
  }
  if (!r) {
    nlohmann::json j = {{"episode_id", k}, {"scene_seed", seed}, {"error", r.status().toString()}};
    return j.dump();
  }
  return eval::episodeToJson(*r);
}

int runEval(const EvalOptions& o) {
  if (o.protocol != "multion" && o.protocol != "realworld") {
    spdlog::error("eval: --protocol must be multion or realworld, not \"{}\"", o.protocol);
    return 2;
  }
  if (o.episodes < 1 || o.jobs < 1 || o.episodes_per_house < 1) {
    spdlog::error("eval: --episodes, --jobs and --episodes-per-house must be >= 1");
    return 2;
  }
  if (o.transport != "lockstep" && o.transport != "dds") {
    spdlog::error("eval: --transport must be lockstep or dds, not \"{}\"", o.transport);
    return 2;
  }
  const auto run_config = cli::toRunConfig(
      o.run, o.protocol == "multion" ? eval::Protocol::kMultiOn : eval::Protocol::kRealWorld);
  const Status dds_check = cli::checkDdsOptions(o.dds);
  if (!run_config || !dds_check) {
    spdlog::error("eval: {}", (!run_config ? run_config.status() : dds_check).message());
    return 2;
  }
  const eval::EpisodeRunConfig& rc = *run_config;
  sim::EpisodeConfig ec;
  ec.count = o.episodes_per_house;
  std::stringstream kind_list(o.kinds);
  for (std::string name; std::getline(kind_list, name, ',');) {
    const auto kind = sim::instructionKindFromName(name);
    if (!kind) {
      spdlog::error(
          "eval: --kinds: unknown kind \"{}\" (simple, attribute, relation, demand, "
          "non_proximity, fine_grained, two_relations; opt-in: non_proximity_object, "
          "unsatisfiable)",
          name);
      return 2;
    }
    ec.kinds.push_back(*kind);
  }
  if (!o.verbose) spdlog::set_level(spdlog::level::warn);

  const int jobs = std::min(o.jobs, o.episodes);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> lines(static_cast<std::size_t>(o.episodes));
  std::vector<int> fds;
  std::vector<pid_t> pids;
  std::fflush(stdout);
  std::fflush(stderr);
  for (int j = 0; j < jobs; ++j) {
    int p[2];
    if (pipe(p) != 0) {
      spdlog::error("eval: pipe failed: {}", std::strerror(errno));
      return 1;
    }
    const pid_t pid = fork();
    if (pid < 0) {
      spdlog::error("eval: fork failed: {}", std::strerror(errno));
      return 1;
    }
    if (pid == 0) {
      close(p[0]);
      for (int k = j; k < o.episodes; k += jobs) {
        std::string line = std::to_string(k) + " " + runOne(o, rc, ec, k) + "\n";
        std::size_t off = 0;
        while (off < line.size()) {
          const ssize_t w = write(p[1], line.data() + off, line.size() - off);
          if (w <= 0) {
            if (errno == EINTR) continue;
            _exit(1);
          }
          off += static_cast<std::size_t>(w);
        }
      }
      close(p[1]);
      _exit(0);
    }
    close(p[1]);
    fds.push_back(p[0]);
    pids.push_back(pid);
  }
  std::vector<std::string> partial(fds.size());
  int done = 0, errors = 0, open = static_cast<int>(fds.size());
  cli::Progress progress("episodes");
  progress.update(0, o.episodes, 0);
  while (open > 0) {
    std::vector<pollfd> pf;
    for (int fd : fds) pf.push_back({fd, POLLIN, 0});
    if (poll(pf.data(), pf.size(), 1000) < 0 && errno != EINTR) break;
    for (std::size_t i = 0; i < pf.size(); ++i) {
      if (fds[i] < 0 || !(pf[i].revents & (POLLIN | POLLHUP))) continue;
      char buf[65536];
      const ssize_t n = read(fds[i], buf, sizeof buf);
      if (n <= 0) {
        close(fds[i]);
        fds[i] = -1;
        --open;
        continue;
      }
      partial[i].append(buf, static_cast<std::size_t>(n));
      std::size_t nl;
      while ((nl = partial[i].find('\n')) != std::string::npos) {
        const std::string line = partial[i].substr(0, nl);
        partial[i].erase(0, nl + 1);
        const auto sp = line.find(' ');
        const int k = std::atoi(line.substr(0, sp).c_str());
        if (k >= 0 && k < o.episodes) {
          lines[static_cast<std::size_t>(k)] = line.substr(sp + 1);
          ++done;
          if (line.find("\"error\"") != std::string::npos) ++errors;
        }
      }
    }
    progress.update(done, o.episodes, errors);
  }
  for (pid_t pid : pids) waitpid(pid, nullptr, 0);
  progress.finish(done, o.episodes, errors);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::vector<eval::EpisodeResult> results;
  nlohmann::json per = nlohmann::json::array();
  nlohmann::json errs = nlohmann::json::array();
  double episode_wall = 0.0;
  int total_steps = 0;
  for (int k = 0; k < o.episodes; ++k) {
    const std::string& l = lines[static_cast<std::size_t>(k)];
    eval::EpisodeResult r;
    if (l.empty() || l.find("\"error\"") != std::string::npos || !eval::episodeFromJson(l, r)) {
      errs.push_back(l.empty() ? nlohmann::json({{"episode_id", k}, {"error", "no result"}})
                               : nlohmann::json::parse(l, nullptr, false));
      continue;
    }
    episode_wall += r.wall_s;
    total_steps += r.total_steps;
    results.push_back(r);
    per.push_back(nlohmann::json::parse(l));
  }
  const eval::Summary s = eval::summarize(results);
  // The kind mix of the generated targets (all of them, attempted or not).
  std::map<std::string, int> kind_mix;
  std::map<std::string, int> relation_mix;
  for (const eval::EpisodeResult& r : results) {
    for (const eval::TargetResult& t : r.targets) {
      ++kind_mix[t.kind];
      ++relation_mix[std::to_string(t.relations)];
    }
  }
  nlohmann::json out;
  out["simulated"] = true;
  out["command"] = {{"episodes", o.episodes},
                    {"seed", o.seed},
                    {"episodes_per_house", o.episodes_per_house},
                    {"kinds", o.kinds.empty() ? std::string("all") : o.kinds},
                    {"method", o.run.method},
                    {"protocol", o.protocol},
                    {"jobs", jobs},
                    {"step_budget", o.run.step_budget},
                    {"image_px", o.run.image_px},
                    {"grid_cells", o.run.grid_cells},
                    {"cell_m", o.run.cell_m},
                    {"feature_dim", o.run.feature_dim},
                    {"query_scope", o.run.query_scope},
                    {"validation", !o.run.no_validation},
                    {"end_unsatisfiable", !o.run.no_end_unsatisfiable},
                    {"unsatisfiable_margin", o.run.unsatisfiable_margin},
                    {"alpha", o.run.alpha},
                    {"blur_scale", o.run.blur_scale},
                    {"blur_radius_m", rc.integration.blur_radius_m},
                    {"depth_factor", rc.integration.depth_factor},
                    {"transport", o.transport}};
  if (o.transport == "dds") {
    out["command"]["period_ms"] = o.dds.period_ms;
    out["command"]["release"] = o.dds.release;
  }
  out["kind_mix"] = kind_mix;
  out["relation_mix"] = relation_mix;
  out["summary"] = nlohmann::json::parse(eval::summaryToJson(s));
  out["wall_s"] = wall;
  out["mean_episode_wall_s"] = results.empty() ? 0.0 : episode_wall / results.size();
  out["total_agent_steps"] = total_steps;
  out["episodes"] = per;
  out["errors"] = errs;
  std::ofstream f(o.json_path);
  f << out.dump(1) << "\n";
  if (!f) {
    spdlog::error("eval: cannot write \"{}\"", o.json_path);
    return 1;
  }
  std::printf(
      "eval (SIMULATED) method %s protocol %s: %d episodes (%d errors), %d/%d targets attempted\n"
      "  SRAT %.3f  Progress %.3f  Success %.3f  FP %.3f  TNF %.3f  per-object SR %.3f  SPL %.3f\n"
      "  %d validation requests; %.1f s wall, %d agent steps; wrote %s\n",
      o.run.method.c_str(), o.protocol.c_str(), s.episodes, static_cast<int>(errs.size()),
      s.attempted, s.targets, s.srat, s.progress, s.success, s.fp_rate, s.tnf_rate, s.per_object_sr,
      s.spl, s.validations, wall, total_steps, o.json_path.c_str());
  const auto printRow = [](const std::string& label, const eval::KindRow& row) {
    const auto rate = [&](int n) {
      return row.attempted ? static_cast<double>(n) / row.attempted : 0.0;
    };
    std::printf("  %-16s attempted %3d/%3d  SR %.2f  FP %.2f  TNF %.2f  validations %d\n",
                label.c_str(), row.attempted, row.targets, rate(row.success),
                rate(row.false_positive), rate(row.not_found), row.validations);
  };
  for (const auto& [kind, row] : s.by_kind) printRow(kind, row);
  for (const auto& [n, row] : s.by_relations) printRow(std::to_string(n) + " relations", row);
  std::printf("  TNF causes:");
  for (const auto& [cause, n] : s.tnf_causes) std::printf(" %s %d", cause.c_str(), n);
  std::printf("\n");
  return errs.empty() ? 0 : 3;
}

void setupEval(CLI::App& app) {
  auto opt = std::make_shared<EvalOptions>();
  auto* cmd = app.add_subcommand(
      "eval",
      "SIMULATION ONLY: MultiON-style evaluation on seeded simulated houses (episodes in "
      "parallel processes, simulated time)");
  cmd->add_option("--episodes", opt->episodes,
                  "Number of episodes (episode k: house seed + k / P, its episode k % P)");
  cmd->add_option("--episodes-per-house", opt->episodes_per_house,
                  "Episodes per house P (MultiON minival: 100 episodes in 20 scenes)");
  cmd->add_option("--kinds", opt->kinds,
                  "Comma-separated instruction kinds to draw targets from (default: the paper's "
                  "seven; opt-in: non_proximity_object, unsatisfiable)");
  cmd->add_option("--seed", opt->seed, "First house seed");
  cmd->add_option("--protocol", opt->protocol,
                  "multion (a wrong FOUND or a give-up ends the episode) | realworld (all 3 "
                  "targets attempted)");
  cmd->add_option("--json", opt->json_path, "Output JSON file");
  cmd->add_option("--jobs,-j", opt->jobs, "Worker processes");
  cli::addRunOptions(*cmd, opt->run);
  cmd->add_option("--transport", opt->transport,
                  "lockstep (all stages in one process on simulated time) | dds (every stage its "
                  "own process over Cyclone DDS on the wall clock, as divnav demo)");
  cli::addDdsRunOptions(*cmd, opt->dds, "--transport dds: ");
  cmd->add_flag("--verbose,-v", opt->verbose, "Log every stage's messages");
  cmd->callback([opt] { divnav::cli::setExitCode(runEval(*opt)); });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupEval);
