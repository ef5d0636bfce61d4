#pragma once
/// @file topic.hpp
/// An in-process topic: one producer, any number of subscriber mailboxes (a stage, or the DDS
/// bridge's send thread). Messages are filled in place in a pooled slot (loan), published by
/// pointer to every mailbox, and recycled when the last reader lets go. Publishing never blocks.

#include <cstdint>
#include <memory>
#include <string>
#include <typeindex>
#include <utility>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/dataflow/mailbox.hpp"
#include "divnav/dataflow/message_pool.hpp"
#include "divnav/dataflow/msg_header.hpp"
#include "divnav/dataflow/topic_kind.hpp"

namespace divnav::dataflow {

/// Type-erased part, for the bus and the DDS bridges.
class TopicBase {
 public:
  TopicBase(std::string name, TopicKind kind, std::type_index type)
      : name_(std::move(name)), kind_(kind), type_(type) {}
  virtual ~TopicBase() = default;
  TopicBase(const TopicBase&) = delete;
  TopicBase& operator=(const TopicBase&) = delete;

  const std::string& name() const noexcept { return name_; }
  TopicKind kind() const noexcept { return kind_; }
  std::type_index type() const noexcept { return type_; }
  bool hasProducer() const noexcept { return has_producer_; }
  /// Who produces it in this process ("stage:update", "dds", ...), for logs.
  const std::string& producer() const noexcept { return producer_; }
  virtual std::size_t subscriberCount() const noexcept = 0;
  /// Messages lost to full mailboxes or an exhausted pool, over all subscribers.
  virtual std::uint64_t dropped() const noexcept = 0;
  std::uint64_t published() const noexcept { return published_; }

 protected:
  std::string name_;
  TopicKind kind_;
  std::type_index type_;
  bool has_producer_ = false;
  std::string producer_;
  std::uint64_t published_ = 0;  // producer thread only
};

template <typename T>
class LocalTopic;

/// A message being written by the producer (exclusive, mutable). Publish or drop it.
template <typename T>
class Loan {
 public:
  Loan() = default;
  ~Loan() {
    if (slot_ != nullptr) releaseSlot(slot_);
  }
  Loan(const Loan&) = delete;
  Loan& operator=(const Loan&) = delete;
  Loan(Loan&& o) noexcept : slot_(std::exchange(o.slot_, nullptr)) {}
  Loan& operator=(Loan&& o) noexcept {
    if (this != &o) {
      if (slot_ != nullptr) releaseSlot(slot_);
      slot_ = std::exchange(o.slot_, nullptr);
    }
    return *this;
  }
  explicit operator bool() const noexcept { return slot_ != nullptr; }
  T& operator*() noexcept { return slot_->value; }
  T* operator->() noexcept { return &slot_->value; }

 private:
  friend class LocalTopic<T>;
  explicit Loan(PoolSlot<T>* s) noexcept : slot_(s) {}
  PoolSlot<T>* slot_ = nullptr;
};

template <typename T>
class LocalTopic final : public TopicBase {
 public:
  LocalTopic(std::string name, TopicKind kind, std::size_t max_slots)
      : TopicBase(std::move(name), kind, std::type_index(typeid(T))), pool_(max_slots) {}

  /// Producer thread: a free message to fill (empty Loan if the pool is exhausted: every slot is
  /// still held by a reader; counted as dropped).
  Loan<T> loan() {
    PoolSlot<T>* s = pool_.acquire();
    if (s == nullptr) ++pool_exhausted_;
    return Loan<T>(s);
  }

  /// Producer thread: stamps header.seq / publish_ns and hands the message to every mailbox.
  /// Returns the number of subscribers that lost a message because of it.
  int publish(Loan<T>&& loan) {
    PoolSlot<T>* const s = std::exchange(loan.slot_, nullptr);
    if (s == nullptr) return 0;
    s->value.header.seq = ++seq_;
    s->value.header.publish_ns = monotonicNowNs();
    ++published_;
    int lost = 0;
    for (auto& m : mailboxes_) lost += m->deliver(s) ? 0 : 1;
    releaseSlot(s);  // the producer's reference
    return lost;
  }

  std::size_t subscriberCount() const noexcept override { return mailboxes_.size(); }
  std::uint64_t dropped() const noexcept override {
    std::uint64_t n = pool_exhausted_;
    for (const auto& m : mailboxes_) n += m->dropped();
    return n;
  }
  std::size_t poolSlots() const noexcept { return pool_.slotCount(); }

  // --- set-up only (single thread, before the stages start) ---------------------------------
  Mailbox<T>* addMailbox(Delivery delivery, runtime::WakeSignal* wake = nullptr,
                         runtime::StageHealth* health = nullptr) {
    mailboxes_.push_back(std::make_unique<Mailbox<T>>(delivery));
    mailboxes_.back()->setConsumer(wake, health);
    return mailboxes_.back().get();
  }
  /// The producer's pool size wins over the default a subscriber created the topic with.
  void raiseMaxSlots(std::size_t max_slots) { pool_.raiseMaxSlots(max_slots); }
  std::size_t maxSlots() const noexcept { return pool_.maxSlots(); }
  void setProducer(std::string who) {
    has_producer_ = true;
    producer_ = std::move(who);
  }

 private:
  MessagePool<T> pool_;
  std::vector<std::unique_ptr<Mailbox<T>>> mailboxes_;
  std::uint64_t seq_ = 0;
  std::uint64_t pool_exhausted_ = 0;
};

/// The producer's handle.
template <typename T>
class Publisher {
 public:
  Publisher() = default;
  explicit Publisher(LocalTopic<T>* topic) : topic_(topic) {}
  explicit operator bool() const noexcept { return topic_ != nullptr; }
  /// An unconnected publisher gives empty loans and publishes nothing.
  Loan<T> loan() { return topic_ != nullptr ? topic_->loan() : Loan<T>(); }
  int publish(Loan<T>&& l) { return topic_ != nullptr ? topic_->publish(std::move(l)) : 0; }

 private:
  LocalTopic<T>* topic_ = nullptr;
};

/// A consumer's handle (owned by the topic; one consumer thread).
template <typename T>
class Subscription {
 public:
  Subscription() = default;
  explicit Subscription(Mailbox<T>* mailbox) : mailbox_(mailbox) {}
  explicit operator bool() const noexcept { return mailbox_ != nullptr; }
  /// kLatest: the newest message since the last take (empty if none). kQueue: the oldest.
  MessageRef<T> take() noexcept { return mailbox_ != nullptr ? mailbox_->take() : MessageRef<T>(); }
  std::uint64_t dropped() const noexcept { return mailbox_ != nullptr ? mailbox_->dropped() : 0; }
  std::uint64_t delivered() const noexcept {
    return mailbox_ != nullptr ? mailbox_->delivered() : 0;
  }

 private:
  Mailbox<T>* mailbox_ = nullptr;
};

}  // namespace divnav::dataflow
