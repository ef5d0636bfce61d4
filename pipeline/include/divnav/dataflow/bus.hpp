#pragma once
/// @file bus.hpp
/// The topics of one process. Stages declare what they publish and read while the process is set
/// up (single thread); then the bus is frozen and the stages run. Each topic has at most one
/// producer in a process (a local stage, or the DDS bridge that brings it in from the network).

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <typeindex>

#include "divnav/core/status.hpp"
#include "divnav/dataflow/topic.hpp"
#include "divnav/dataflow/topics.hpp"

namespace divnav::dataflow {

class Bus {
 public:
  Bus() = default;
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  /// Declares `who` as the topic's producer. kInvalidArgument if the topic already has one, the
  /// type differs from an earlier declaration, or the bus is frozen.
  template <typename T>
  Expected<Publisher<T>> advertise(std::string_view name, TopicKind kind, std::string_view who,
                                   std::size_t max_slots = 64) {
    auto topic = find<T>(name, kind, max_slots);
    if (!topic) return topic.status();
    if ((*topic)->hasProducer()) {
      return Status(ErrorCode::kInvalidArgument,
                    "topic '" + std::string(name) + "' already has a producer in this process (" +
                        (*topic)->producer() + "); '" + std::string(who) + "' cannot publish it");
    }
    (*topic)->setProducer(std::string(who));
    (*topic)->raiseMaxSlots(max_slots);  // a subscriber may have created it with the default
    return Publisher<T>(*topic);
  }

  template <typename T>
  Expected<Subscription<T>> subscribe(std::string_view name, TopicKind kind, Delivery delivery) {
    auto topic = find<T>(name, kind, 64);
    if (!topic) return topic.status();
    return Subscription<T>((*topic)->addMailbox(delivery, subscriber_wake_, subscriber_health_));
  }

  /// Set-up only: subscriptions made from now on notify `wake` on every delivery and count
  /// replaced latest-value messages in `health` (either may be null). Hosts set a stage's own
  /// signal and health around its connect() (connectStage), so a stage released by input wakes
  /// on any of its inputs.
  void setSubscriber(runtime::WakeSignal* wake, runtime::StageHealth* health) noexcept {
    subscriber_wake_ = wake;
    subscriber_health_ = health;
  }

  /// Shorthands for a stage's connect(): fill `out` from a named topic of topics.hpp.
  template <typename T>
  Status advertise(Publisher<T>& out, const topics::TopicName& topic, std::string_view who,
                   std::size_t max_slots = 64) {
    auto p = advertise<T>(topic.name, topic.kind, who, max_slots);
    if (!p) return p.status();
    out = *p;
    return Status::ok();
  }
  template <typename T>
  Status subscribe(Subscription<T>& out, const topics::TopicName& topic, Delivery delivery) {
    auto s = subscribe<T>(topic.name, topic.kind, delivery);
    if (!s) return s.status();
    out = *s;
    return Status::ok();
  }
  /// With a consumer of its own (a helper thread of a stage): this wake signal and health
  /// instead of the ones setSubscriber() gave.
  template <typename T>
  Status subscribe(Subscription<T>& out, const topics::TopicName& topic, Delivery delivery,
                   runtime::WakeSignal* wake, runtime::StageHealth* health) {
    runtime::WakeSignal* const w = subscriber_wake_;
    runtime::StageHealth* const h = subscriber_health_;
    setSubscriber(wake, health);
    Status s = subscribe(out, topic, delivery);
    setSubscriber(w, h);
    return s;
  }

  /// A reader that keeps up to `slots` messages of a topic at once (by reference, across ticks)
  /// raises the topic's pool to at least that many, whoever produces it (a local stage or a
  /// bridge). Set-up only, like subscribe().
  template <typename T>
  Status reserve(const topics::TopicName& topic, std::size_t slots) {
    auto t = find<T>(topic.name, topic.kind, slots);
    if (!t) return t.status();
    (*t)->raiseMaxSlots(slots);
    return Status::ok();
  }

  /// Typed access for bridges (nullptr if absent or of another type).
  template <typename T>
  LocalTopic<T>* topic(std::string_view name) const {
    auto it = topics_.find(std::string(name));
    if (it == topics_.end() || it->second->type() != std::type_index(typeid(T))) return nullptr;
    return static_cast<LocalTopic<T>*>(it->second.get());
  }

  /// After freeze(), no topic, publisher, subscription or sink can be added.
  void freeze() noexcept { frozen_ = true; }
  bool frozen() const noexcept { return frozen_; }
  const std::map<std::string, std::unique_ptr<TopicBase>>& topics() const noexcept {
    return topics_;
  }

 private:
  template <typename T>
  Expected<LocalTopic<T>*> find(std::string_view name, TopicKind kind, std::size_t max_slots) {
    if (frozen_) {
      return Status(ErrorCode::kInvalidArgument,
                    "bus is frozen: topic '" + std::string(name) + "' declared after start");
    }
    auto it = topics_.find(std::string(name));
    if (it == topics_.end()) {
      auto t = std::make_unique<LocalTopic<T>>(std::string(name), kind, max_slots);
      auto* raw = t.get();
      topics_.emplace(std::string(name), std::move(t));
      return raw;
    }
    if (it->second->type() != std::type_index(typeid(T)) || it->second->kind() != kind) {
      return Status(ErrorCode::kInvalidArgument,
                    "topic '" + std::string(name) + "' declared with two different types or kinds");
    }
    return static_cast<LocalTopic<T>*>(it->second.get());
  }

  std::map<std::string, std::unique_ptr<TopicBase>> topics_;
  bool frozen_ = false;
  runtime::WakeSignal* subscriber_wake_ = nullptr;
  runtime::StageHealth* subscriber_health_ = nullptr;
};

}  // namespace divnav::dataflow
