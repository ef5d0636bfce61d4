#include "divnav/eval/metrics.hpp"

#include <spdlog/fmt/fmt.h>
#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

namespace divnav::eval {

const char* protocolName(Protocol p) noexcept {
  return p == Protocol::kMultiOn ? "multion" : "realworld";
}

const char* targetOutcomeName(TargetOutcome o) noexcept {
  switch (o) {
    case TargetOutcome::kSuccess:
      return "success";
    case TargetOutcome::kFalsePositive:
      return "false_positive";
    case TargetOutcome::kNotFound:
      return "not_found";
    case TargetOutcome::kNotAttempted:
      return "not_attempted";
  }
  return "unknown";
}

namespace {
double ratio(int a, int b) { return b > 0 ? static_cast<double>(a) / b : 0.0; }

TargetOutcome outcomeFromName(const std::string& s) {
  if (s == "success") return TargetOutcome::kSuccess;
  if (s == "false_positive") return TargetOutcome::kFalsePositive;
  if (s == "not_found") return TargetOutcome::kNotFound;
  return TargetOutcome::kNotAttempted;
}
}  // namespace

Summary summarize(const std::vector<EpisodeResult>& episodes) {
  Summary s;
  s.episodes = static_cast<int>(episodes.size());
  double progress_sum = 0.0;
  int all_found = 0;
  double spl_sum = 0.0;
  for (const EpisodeResult& e : episodes) {
    int found = 0;
    for (const TargetResult& t : e.targets) {
      ++s.targets;
      KindRow& k = s.by_kind[t.kind.empty() ? "unknown" : t.kind];
      KindRow& r = s.by_relations[t.relations];
      ++k.targets;
      ++r.targets;
      if (t.outcome == TargetOutcome::kNotAttempted) continue;
      ++s.attempted;
      s.validations += t.validations;
      for (KindRow* row : {&k, &r}) {
        ++row->attempted;
        row->validations += t.validations;
        row->primary_wrong += t.primary_ok ? 0 : 1;
      }
      const bool ok = t.outcome == TargetOutcome::kSuccess;
      if (ok) {
        ++found;
        ++s.successes;
        ++k.success;
        ++r.success;
      } else if (t.outcome == TargetOutcome::kFalsePositive) {
        ++s.false_positives;
        ++k.false_positive;
        ++r.false_positive;
      } else {
        ++s.not_found;
        ++k.not_found;
        ++r.not_found;
        ++s.tnf_causes[t.termination.empty() ? "unknown" : t.termination];
      }
      if (t.shortest_m >= 0.0) {
        ++s.spl_targets;
        if (ok) {
          const double denom = std::max(t.path_length_m, t.shortest_m);
          spl_sum += denom > 0.0 ? t.shortest_m / denom : 1.0;
        }
      }
    }
    if (!e.targets.empty()) {
      progress_sum += static_cast<double>(found) / static_cast<double>(e.targets.size());
      if (found == static_cast<int>(e.targets.size())) ++all_found;
    }
  }
  s.srat = ratio(s.successes, s.attempted);
  s.progress = s.episodes > 0 ? progress_sum / s.episodes : 0.0;
  s.success = ratio(all_found, s.episodes);
  s.fp_rate = ratio(s.false_positives, s.attempted);
  s.tnf_rate = ratio(s.not_found, s.attempted);
  s.per_object_sr = ratio(s.successes, s.targets);
  s.spl = s.spl_targets > 0 ? spl_sum / s.spl_targets : 0.0;
  return s;
}

std::string episodeToJson(const EpisodeResult& e) {
  nlohmann::json j;
  j["episode_id"] = e.episode_id;
  j["scene_seed"] = e.scene_seed;
  j["method"] = e.method;
  j["total_steps"] = e.total_steps;
  j["wall_s"] = e.wall_s;
  j["targets"] = nlohmann::json::array();
  for (const TargetResult& t : e.targets) {
    j["targets"].push_back({{"instruction", t.instruction},
                            {"kind", t.kind},
                            {"relations", t.relations},
                            {"outcome", targetOutcomeName(t.outcome)},
                            {"steps", t.steps},
                            {"path_length_m", t.path_length_m},
                            {"shortest_m", t.shortest_m},
                            {"found_distance_m", t.found_distance_m},
                            {"termination", t.termination},
                            {"validations", t.validations},
                            {"rejections", t.rejections},
                            {"approach_timeouts", t.approach_timeouts},
                            {"checked_resets", t.checked_resets},
                            {"query_set", t.query_set},
                            {"primary_ok", t.primary_ok}});
    // Only when they say something (issue 17), so older results read the same.
    if (!t.satisfiable) j["targets"].back()["satisfiable"] = false;
    if (!t.termination_detail.empty()) {
      j["targets"].back()["termination_detail"] = t.termination_detail;
    }
  }
  return j.dump();
}

bool episodeFromJson(const std::string& text, EpisodeResult& out) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("targets") || !j["targets"].is_array()) {
    return false;
  }
  try {
    out = {};
    out.episode_id = j.value("episode_id", 0);
    out.scene_seed = j.value("scene_seed", std::uint64_t{0});
    out.method = j.value("method", std::string());
    out.total_steps = j.value("total_steps", 0);
    out.wall_s = j.value("wall_s", 0.0);
    for (const auto& t : j["targets"]) {
      TargetResult r;
      r.instruction = t.value("instruction", std::string());
      r.kind = t.value("kind", std::string());
      r.outcome = outcomeFromName(t.value("outcome", std::string()));
      r.steps = t.value("steps", 0);
      r.path_length_m = t.value("path_length_m", 0.0);
      r.shortest_m = t.value("shortest_m", -1.0);
      r.found_distance_m = t.value("found_distance_m", -1.0);
      r.relations = t.value("relations", 0);
      r.termination = t.value("termination", std::string());
      r.validations = t.value("validations", 0);
      r.rejections = t.value("rejections", 0);
      r.approach_timeouts = t.value("approach_timeouts", 0);
      r.checked_resets = t.value("checked_resets", 0);
      r.query_set = t.value("query_set", std::vector<std::string>());
      r.primary_ok = t.value("primary_ok", true);
      r.satisfiable = t.value("satisfiable", true);
      r.termination_detail = t.value("termination_detail", std::string());
      out.targets.push_back(std::move(r));
    }
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  return true;
}

std::string summaryToJson(const Summary& s) {
  nlohmann::json j;
  j["episodes"] = s.episodes;
  j["targets"] = s.targets;
  j["attempted"] = s.attempted;
  j["successes"] = s.successes;
  j["false_positives"] = s.false_positives;
  j["not_found"] = s.not_found;
  j["SRAT"] = s.srat;
  j["Progress"] = s.progress;
  j["Success"] = s.success;
  j["FP"] = s.fp_rate;
  j["TNF"] = s.tnf_rate;
  j["per_object_SR"] = s.per_object_sr;
  j["SPL"] = s.spl;
  j["spl_targets"] = s.spl_targets;
  j["validations"] = s.validations;
  const auto rowJson = [](const KindRow& row) {
    return nlohmann::json{{"targets", row.targets},
                          {"attempted", row.attempted},
                          {"success", row.success},
                          {"false_positive", row.false_positive},
                          {"not_found", row.not_found},
                          {"validations", row.validations},
                          {"primary_wrong", row.primary_wrong},
                          {"SR", ratio(row.success, row.attempted)},
                          {"FP", ratio(row.false_positive, row.attempted)},
                          {"TNF", ratio(row.not_found, row.attempted)}};
  };
  nlohmann::json k = nlohmann::json::object();
  for (const auto& [name, row] : s.by_kind) k[name] = rowJson(row);
  j["by_kind"] = k;
  nlohmann::json r = nlohmann::json::object();
  for (const auto& [n, row] : s.by_relations) r[std::to_string(n)] = rowJson(row);
  j["by_relations"] = r;
  j["tnf_causes"] = s.tnf_causes;
  return j.dump(1);
}

std::string summaryMarkdown(const std::string& label, const Summary& s) {
  return fmt::format(
      "| {} | {} | {}/{} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} |\n", label,
      s.episodes, s.attempted, s.targets, s.srat, s.progress, s.success, s.fp_rate, s.tnf_rate,
      s.per_object_sr, s.spl);
}

std::string kindTableMarkdown(const std::string& label, const Summary& s) {
  std::ostringstream o;
  for (const auto& [name, row] : s.by_kind) {
    o << fmt::format("| {} | {} | {}/{} | {:.2f} | {:.2f} | {:.2f} |\n", label, name, row.attempted,
                     row.targets, ratio(row.success, row.attempted),
                     ratio(row.false_positive, row.attempted), ratio(row.not_found, row.attempted));
  }
  return o.str();
}

}  // namespace divnav::eval
