#include "divnav/ros2/instruction_stage.hpp"

#include <spdlog/spdlog.h>

#include <cstring>

#include "DivNav.h"
#include "divnav/dataflow/topics.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/sample.hpp"
#include "divnav/ros2/output_stage.hpp"
#include "divnav/runtime/clock.hpp"

namespace divnav::ros2 {

using namespace dataflow;

namespace {

Status bad(const std::string& where, const std::string& what) {
  return Status(ErrorCode::kInvalidArgument, where + ": " + what);
}

bool blank(const char* text, std::size_t length) {
  for (std::size_t i = 0; i < length; ++i) {
    if (std::strchr(" \t\r\n\v\f", text[i]) == nullptr) return false;
  }
  return true;
}

}  // namespace

std::size_t maxInstructionBytes() noexcept { return divnav_msg_kMaxInstructionLength; }

Expected<InstructionConfig> parseInstructionConfig(graph::ConfigFields& f) {
  InstructionConfig c;
  std::string scope = queryScopeName(c.scope);
  for (Status s : {f.get("topic", c.topic), f.get("scope", scope),
                   f.get("first_query_id", c.first_query_id)}) {
    if (!s) return s;
  }
  if (c.topic.empty()) return bad(f.where(), "topic must not be empty");
  const std::optional<QueryScope> q = queryScopeFromName(scope);
  if (!q) return bad(f.where(), "scope must be all, stated or primary, not '" + scope + "'");
  c.scope = *q;
  if (c.first_query_id == 0) {
    return bad(f.where(), "first_query_id must be >= 1 (0 is 'no query')");
  }
  return c;
}

struct InstructionStage::Reader {
  dds::Topic<std_msgs_msg_dds__String_> topic;
  dds::Reader<std_msgs_msg_dds__String_> reader;
  dds::Sample<std_msgs_msg_dds__String_> sample;
};

InstructionStage::InstructionStage(std::string name, InstructionConfig config)
    : Stage(std::move(name)), config_(std::move(config)), next_query_id_(config_.first_query_id) {}

InstructionStage::~InstructionStage() = default;

Status InstructionStage::connect(Bus& bus) {
  return bus.advertise(out_, topics::kInstruction, name(), 8);
}

Status InstructionStage::useParticipant(const dds::Participant& participant) {
  participant_ = &participant;
  return Status::ok();
}

Status InstructionStage::start() {
  if (participant_ == nullptr) {
    return Status(
        ErrorCode::kInvalidArgument,
        "ros2_instructions reads a ROS 2 topic over DDS: the process needs DDS (dds: enabled)");
  }
  auto r = std::make_unique<Reader>();
  auto t = dds::Topic<std_msgs_msg_dds__String_>::create(*participant_, ddsTopicOf(config_.topic));
  if (!t) return t.status();
  r->topic = std::move(*t);
  const dds::QosBuilder qos = dds::QosBuilder().reliable().keepLast(16).volatileDurability();
  auto rd = dds::Reader<std_msgs_msg_dds__String_>::create(*participant_, r->topic, qos.get());
  if (!rd) return rd.status();
  r->reader = std::move(*rd);
  reader_ = std::move(r);
  spdlog::info("[{}] ROS 2 instructions from {} (scope {}, first query {})", name(),
               ddsTopicOf(config_.topic), queryScopeName(config_.scope), next_query_id_);
  return Status::ok();
}

void InstructionStage::tick(const TickContext&) {
  if (!reader_) return;
  dds_sample_info_t info{};
  for (;;) {
    auto got = reader_->reader.takeNext(reader_->sample, info);
    if (!got) {
      reject("instruction", got.status());
      break;
    }
    if (!*got) break;
    const char* text = reader_->sample->data != nullptr ? reader_->sample->data : "";
    const std::size_t max = maxInstructionBytes();
    const std::size_t length = strnlen(text, max + 1);
    if (blank(text, length)) {
      reject("instruction", Status(ErrorCode::kInvalidArgument, "empty instruction"));
      continue;
    }
    if (length > max) {
      reject("instruction", Status(ErrorCode::kInvalidArgument,
                                   "instruction longer than " + std::to_string(max) + " bytes"));
      continue;
    }
    Loan<InstructionMsg> m = out_.loan();
    if (!m) {
      lost("instruction buffers (pool exhausted)", 1);
      continue;
    }
    m->header = MsgHeader{};
    m->header.source_stamp_ns = runtime::monotonicNowNs();
    m->query_id = next_query_id_;
    m->text.assign(text, length);
    m->scope = config_.scope;
    out_.publish(std::move(m));
    spdlog::info("[{}] instruction {} ({} bytes)", name(), next_query_id_, length);
    ++next_query_id_;
    ++published_;
  }
}

Status registerRos2InstructionStage(graph::StageRegistry& registry) {
  return registry.add("ros2_instructions",
                      [](const YAML::Node& n) -> Expected<std::unique_ptr<dataflow::Stage>> {
                        graph::ConfigFields f(n, "stage 'ros2_instructions'");
                        std::string name = "ros2_instructions";
                        if (Status s = f.get("name", name); !s) return s;
                        auto c = parseInstructionConfig(f);
                        if (!c) return c.status();
                        if (Status s = f.finish(); !s) return s;
                        return std::unique_ptr<dataflow::Stage>(
                            std::make_unique<InstructionStage>(name, std::move(*c)));
                      });
}

}  // namespace divnav::ros2
