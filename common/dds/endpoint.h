// Typed writers and readers: each owns its topic entity and its
// publisher/subscriber (which carries the partition).
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "dds/entity.h"
#include "dds/error.h"
#include "dds/participant.h"
#include "dds/qos.h"
#include "dds/sample.h"
#include "dds/types.h"

namespace rockex::dds {

inline int64_t ToDdsDuration(std::chrono::nanoseconds d) {
  return d.count() < 0 ? 0 : static_cast<int64_t>(d.count());
}

namespace detail {
// Creates a topic entity for T with `name` under participant p.
dds_entity_t CreateTopic(const Participant& p, const dds_topic_descriptor_t* desc, const std::string& name);
dds_entity_t CreatePublisher(const Participant& p, const std::string& partition);
dds_entity_t CreateSubscriber(const Participant& p, const std::string& partition);
// Waits until `entity` has at least `n` matches (publication-matched status for
// writers, subscription-matched for readers) or the timeout passes.
bool WaitForMatches(dds_entity_t entity, bool is_writer, uint32_t n, std::chrono::nanoseconds timeout);
uint32_t CurrentMatches(dds_entity_t entity, bool is_writer);
}  // namespace detail

template <class T>
class Writer {
 public:
  // partition: "" for the default partition.
  Writer(const Participant& p, const std::string& partition, const Qos& qos,
         const std::string& topic = TopicTraits<T>::kTopic) {
    topic_ = Entity(detail::CreateTopic(p, TopicTraits<T>::Descriptor(), topic));
    publisher_ = Entity(detail::CreatePublisher(p, partition));
    writer_ = Entity(Check(dds_create_writer(publisher_.get(), topic_.get(), qos.get(), nullptr),
                           "creating writer for " + topic + " in partition '" + partition + "'"));
  }
  void Write(const T& sample) { Check(dds_write(writer_.get(), &sample), "write"); }
  dds_entity_t get() const { return writer_.get(); }
  uint32_t MatchedReaders() const { return detail::CurrentMatches(writer_.get(), true); }
  bool WaitForReaders(uint32_t n, std::chrono::nanoseconds timeout) const {
    return detail::WaitForMatches(writer_.get(), true, n, timeout);
  }

 private:
  Entity topic_, publisher_, writer_;
};

template <class T>
struct Received {
  Owned<T> sample;
  dds_sample_info_t info;
  bool valid() const { return info.valid_data; }
  const T& operator*() const { return *sample; }
  const T* operator->() const { return &*sample; }
};

template <class T>
class Reader {
 public:
  using Filter = std::function<bool(const T&)>;
  // `filter`, when given, runs on arrival (data still crosses the wire):
  // samples it rejects never enter this reader's history.
  Reader(const Participant& p, const std::string& partition, const Qos& qos,
         const std::string& topic = TopicTraits<T>::kTopic, Filter filter = {}) {
    topic_ = Entity(detail::CreateTopic(p, TopicTraits<T>::Descriptor(), topic));
    if (filter) {
      filter_ = std::make_unique<Filter>(std::move(filter));
      dds_topic_filter f{};
      f.mode = DDS_TOPIC_FILTER_SAMPLE_ARG;
      f.f.sample_arg = &Reader::Trampoline;
      f.arg = filter_.get();
      Check(dds_set_topic_filter_extended(topic_.get(), &f), "setting topic filter on " + topic);
    }
    subscriber_ = Entity(detail::CreateSubscriber(p, partition));
    reader_ = Entity(Check(dds_create_reader(subscriber_.get(), topic_.get(), qos.get(), nullptr),
                           "creating reader for " + topic + " in partition '" + partition + "'"));
    condition_ = Entity(Check(dds_create_readcondition(reader_.get(), DDS_ANY_STATE), "readcondition"));
  }

  // Takes up to `max` samples (valid data and instance-state changes alike).
  // Thread-safe; the scratch buffers are reused across calls.
  std::vector<Received<T>> Take(std::size_t max = 64) {
    std::lock_guard lock(take_mutex_);
    if (raw_.size() < max) {
      raw_.resize(max);
      ptrs_.resize(max);
      infos_.resize(max);
    }
    std::memset(static_cast<void*>(raw_.data()), 0, sizeof(T) * max);
    for (std::size_t i = 0; i < max; ++i) ptrs_[i] = &raw_[i];
    const dds_return_t n = Check(dds_take(reader_.get(), ptrs_.data(), infos_.data(), max,
                                          static_cast<uint32_t>(max)),
                                 "take");
    std::vector<Received<T>> out;
    out.reserve(static_cast<std::size_t>(n));
    for (dds_return_t i = 0; i < n; ++i) out.push_back(Received<T>{Owned<T>(raw_[i]), infos_[i]});
    return out;
  }
  // Takes valid samples only.
  std::vector<Owned<T>> TakeValid(std::size_t max = 64) {
    std::vector<Owned<T>> out;
    for (auto& r : Take(max)) {
      if (r.valid()) out.push_back(std::move(r.sample));
    }
    return out;
  }
  // Waits until data is available or the timeout passes; true if data.
  bool WaitForData(std::chrono::nanoseconds timeout) const;
  dds_entity_t get() const { return reader_.get(); }
  dds_entity_t condition() const { return condition_.get(); }
  uint32_t MatchedWriters() const { return detail::CurrentMatches(reader_.get(), false); }
  bool WaitForWriters(uint32_t n, std::chrono::nanoseconds timeout) const {
    return detail::WaitForMatches(reader_.get(), false, n, timeout);
  }

 private:
  static bool Trampoline(const void* sample, void* arg) {
    return (*static_cast<Filter*>(arg))(*static_cast<const T*>(sample));
  }
  std::unique_ptr<Filter> filter_;
  Entity topic_, subscriber_, reader_, condition_;
  std::mutex take_mutex_;
  std::vector<T> raw_;
  std::vector<void*> ptrs_;
  std::vector<dds_sample_info_t> infos_;
};

namespace detail {
bool WaitOnCondition(dds_entity_t participant_owner, dds_entity_t condition, std::chrono::nanoseconds timeout);
}

template <class T>
bool Reader<T>::WaitForData(std::chrono::nanoseconds timeout) const {
  return detail::WaitOnCondition(reader_.get(), condition_.get(), timeout);
}

}  // namespace rockex::dds
