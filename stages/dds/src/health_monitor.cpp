#include "divnav/dds/health_monitor.hpp"

#include <algorithm>

#include "divnav/dds/qos.hpp"
#include "divnav/runtime/host_clock.hpp"

namespace divnav::dds {

Expected<HealthMonitor> HealthMonitor::create(const Participant& participant) {
  HealthMonitor m;
  auto t = Topic<divnav_msg_StageHealth>::create(participant, topic_names::kStageHealth);
  if (!t) return t.status();
  m.topic_ = std::move(*t);
  const QosBuilder q = healthQos();
  auto r = Reader<divnav_msg_StageHealth>::create(participant, m.topic_, q.get());
  if (!r) return r.status();
  m.reader_ = std::move(*r);
  return m;
}

void HealthMonitor::poll() {
  dds_sample_info_t info{};
  for (;;) {
    auto got = reader_.takeNext(sample_, info);
    if (!got || !*got) break;
    if (!info.valid_data) continue;
    latest_[std::string(sample_->stage)] = sample_.get();
    if (sample_->wall_stamp_ns > 0) {
      const std::int64_t now = runtime::wallNowNs();
      PeerClock& c = clocks_[std::string(sample_->process) + "@" + sample_->host];
      c.window_min = std::min(c.window_min, now - sample_->wall_stamp_ns);
      if (++c.in_window >= kClockWindow) {
        c.estimate = c.window_min;
        c.window_min = INT64_MAX;
        c.in_window = 0;
      }
    }
  }
}

std::optional<std::int64_t> HealthMonitor::clockLagNs(const std::string& process,
                                                      const std::string& host) const {
  auto it = clocks_.find(process + "@" + host);
  return it == clocks_.end() ? std::nullopt : it->second.estimate;
}

divnav_msg_StageHealth HealthMonitor::latest(const std::string& stage) const {
  auto it = latest_.find(stage);
  return it == latest_.end() ? divnav_msg_StageHealth{} : it->second;
}

std::vector<divnav_msg_StageHealth> HealthMonitor::samples() const {
  std::vector<divnav_msg_StageHealth> out;
  for (const auto& [stage, m] : latest_) out.push_back(m);
  return out;
}

std::vector<runtime::HealthRow> HealthMonitor::rows() const {
  std::vector<runtime::HealthRow> out;
  for (const auto& [stage, m] : latest_) {
    out.push_back(runtime::HealthRow{m.process, stage, fromHealthMessage(m)});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const runtime::HealthRow& a, const runtime::HealthRow& b) {
                     return a.process < b.process || (a.process == b.process && a.stage < b.stage);
                   });
  return out;
}

runtime::StageHealthSnapshot fromHealthMessage(const divnav_msg_StageHealth& m) noexcept {
  runtime::StageHealthSnapshot s;
  s.period_ns = m.period_ns;
  s.ticks = m.ticks;
  s.last_processing_ns = m.last_processing_ns;
  s.max_processing_ns = m.max_processing_ns;
  s.overruns = m.overruns;
  s.skipped = m.skipped;
  s.dropped = m.dropped;
  s.lost = m.lost;
  s.rejected = m.rejected;
  s.stale = m.stale;
  s.deadline_missed = m.deadline_missed;
  s.last_source_seq = m.last_source_seq;
  s.tick_p50_ns = m.tick_p50_ns;
  s.tick_p99_ns = m.tick_p99_ns;
  s.age_count = m.age_count;
  s.age_p50_ns = m.age_p50_ns;
  s.age_p99_ns = m.age_p99_ns;
  return s;
}

}  // namespace divnav::dds
