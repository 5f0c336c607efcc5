#pragma once
/// Typed writer and reader helpers. QoS comes only from the XML profiles, by profile name.

#include <fastrtps/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "lunar/dds/participant.hpp"
#include "lunar/dds/topics.hpp"
#include "lunar/dds/waker.hpp"

namespace lunar::dds {

/// Writer of one topic type T, with its match count.
template <class T>
class Writer : private eprosima::fastdds::dds::DataWriterListener {
 public:
  Writer(Participant& p, const std::string& profile, Waker* waker = nullptr,
         const std::string& topic_name = TopicTraits<T>::kName)
      : participant_(p), waker_(waker), topic_name_(topic_name) {
    auto* topic = p.topic(topic_name, eprosima::fastdds::dds::TypeSupport(new typename TopicTraits<T>::PubSubType()));
    writer_ = p.publisher()->create_datawriter_with_profile(topic, profile, this);
    if (writer_ == nullptr) {
      throw DdsError("cannot create writer on " + topic_name + " with profile " + profile);
    }
  }
  ~Writer() override {
    if (writer_ != nullptr) {
      writer_->set_listener(nullptr);
      participant_.publisher()->delete_datawriter(writer_);
    }
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Publishes one sample; false when DDS refused it (e.g. history full past the blocking time).
  bool write(T& sample) { return writer_->write(&sample); }

  /// Number of readers currently matched.
  int matched() const { return matched_.load(); }
  /// Readers ever matched: grows with each new one, whatever left meanwhile (a new reader is
  /// seen even when an old one's lease ran out between two looks).
  int matched_total() const { return matched_total_.load(); }
  const std::string& topic_name() const { return topic_name_; }

  /// Waits until every matched reliable reader acknowledged every sample; false on timeout.
  bool wait_for_acks(double timeout_s) {
    const auto sec = static_cast<std::int32_t>(timeout_s);
    const auto nsec = static_cast<std::uint32_t>((timeout_s - sec) * 1e9);
    return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(sec, nsec)) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

 private:
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
    matched_.store(s.current_count);
    matched_total_.store(s.total_count);
    if (waker_ != nullptr) {
      waker_->notify();
    }
  }

  Participant& participant_;
  Waker* waker_;
  std::string topic_name_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::atomic<int> matched_{0};
  std::atomic<int> matched_total_{0};
};

/// The end of a service: waits until every matched reader (the recorder among them) has
/// acknowledged every sample of each writer, up to timeout_s for all of them together. Returns the topics not
/// acknowledged in time, comma-separated ("" when all were): their last samples may be missing
/// from the recording, which fails the run.
template <class... W>
std::string unacknowledged(double timeout_s, W&... writers) {
  std::string missing;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  const auto left_s = [&] {
    return std::max(0.01, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count());
  };
  ((writers.wait_for_acks(left_s()) ? void() : void(missing += (missing.empty() ? "" : ", ") + writers.topic_name())),
   ...);
  return missing;
}

/// Reader of one topic type T: samples are taken in the listener into a queue the node drains.
template <class T>
class Reader : private eprosima::fastdds::dds::DataReaderListener {
 public:
  /// handler: as set_handler(), from the reader's creation on (nothing is ever queued).
  Reader(Participant& p, const std::string& profile, Waker* waker = nullptr,
         const std::string& topic_name = TopicTraits<T>::kName, std::function<void(T&)> handler = {})
      : participant_(p), waker_(waker), handler_(std::move(handler)) {
    auto* topic = p.topic(topic_name, eprosima::fastdds::dds::TypeSupport(new typename TopicTraits<T>::PubSubType()));
    reader_ = p.subscriber()->create_datareader_with_profile(topic, profile, this);
    if (reader_ == nullptr) {
      throw DdsError("cannot create reader on " + topic_name + " with profile " + profile);
    }
  }
  ~Reader() override {
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      participant_.subscriber()->delete_datareader(reader_);
    }
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Moves every queued sample into out (appending); returns how many. With stamp_receipts(),
  /// receipt_ns (when given) gets each one's wall time of receipt, and source_ns the writer's
  /// wall time of writing, in the same order.
  std::size_t take_all(std::vector<T>& out, std::vector<std::int64_t>* receipt_ns = nullptr,
                       std::vector<std::int64_t>* source_ns = nullptr) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::size_t n = queue_.size();
    for (auto& s : queue_) {
      out.push_back(std::move(s));
    }
    queue_.clear();
    if (receipt_ns != nullptr) {
      receipt_ns->insert(receipt_ns->end(), receipts_.begin(), receipts_.end());
    }
    if (source_ns != nullptr) {
      source_ns->insert(source_ns->end(), sources_.begin(), sources_.end());
    }
    receipts_.clear();
    sources_.clear();
    return n;
  }

  /// Keeps, from now on, each queued sample's wall time of receipt (ns since the UNIX epoch: the
  /// DDS reception timestamp, or the system clock when the transport gives none) and of its
  /// writing (the DDS source timestamp, 0 when there is none) for take_all.
  void stamp_receipts() {
    std::lock_guard<std::mutex> lock(mutex_);
    stamp_ = true;
  }

  /// Pops the oldest queued sample into out; false when the queue is empty.
  bool pop(T& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.empty()) {
      return false;
    }
    out = std::move(queue_.front());
    queue_.pop_front();
    if (!receipts_.empty()) {
      receipts_.pop_front();
      sources_.pop_front();
    }
    return true;
  }

  /// Copy of the oldest queued sample without removing it; false when empty.
  bool peek(T& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.empty()) {
      return false;
    }
    out = queue_.front();
    return true;
  }

  std::size_t queued() {
    std::lock_guard<std::mutex> lock(mutex_);
    return queue_.size();
  }

  /// Hands every sample from now on to handler in the DDS receive thread instead of queueing
  /// it: a service whose whole work is to answer each sample (the sensor emulator) then costs
  /// no wake-up of its own thread per sample. The handler runs under the reader's lock, one
  /// sample at a time; set it before the writers match (nothing is queued after).
  void set_handler(std::function<void(T&)> handler) {
    std::lock_guard<std::mutex> lock(mutex_);
    handler_ = std::move(handler);
  }

  /// Wakes the waker only for samples stamped at or after t_ns (header().sim_time_ns()): a
  /// node waiting for the sample of one instant is not woken by the earlier ones it does not
  /// need yet. Every sample is queued whatever the threshold. Set it before checking the queue:
  /// the listener compares against the threshold after it queued the sample (both sequentially
  /// consistent), so either the waiter's check sees the sample or the listener sees the new
  /// threshold and wakes it.
  void wake_from(std::int64_t t_ns) { wake_from_ns_.store(t_ns); }
  /// Wakes the waker for every sample (the default).
  void wake_always() { wake_from(std::numeric_limits<std::int64_t>::min()); }

  /// Number of writers currently matched.
  int matched() const { return matched_.load(); }
  /// Total samples received.
  std::uint64_t received() const { return received_.load(); }

 private:
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    T sample;
    eprosima::fastdds::dds::SampleInfo info;
    bool wake = false;
    while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) {
        continue;
      }
      const std::int64_t t_ns = sample.header().sim_time_ns();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        received_.fetch_add(1);
        if (handler_) {
          handler_(sample);
        } else {
          queue_.push_back(std::move(sample));
          if (stamp_) {
            const std::int64_t rx_ns = info.reception_timestamp.to_ns();
            receipts_.push_back(rx_ns > 0 ? rx_ns
                                          : std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                std::chrono::system_clock::now().time_since_epoch())
                                                .count());
            const std::int64_t src_ns = info.source_timestamp.to_ns();
            sources_.push_back(src_ns > 0 ? src_ns : 0);
          }
        }
      }
      wake = wake || t_ns >= wake_from_ns_.load();
    }
    if (wake && waker_ != nullptr) {
      waker_->notify();
    }
  }
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
    matched_.store(s.current_count);
    if (waker_ != nullptr) {
      waker_->notify();
    }
  }

  Participant& participant_;
  Waker* waker_;
  std::function<void(T&)> handler_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::deque<T> queue_;
  std::deque<std::int64_t> receipts_;  ///< with stamp_: each queued sample's receipt [ns]
  std::deque<std::int64_t> sources_;   ///< with stamp_: each queued sample's source timestamp [ns]
  bool stamp_ = false;
  std::atomic<int> matched_{0};
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::int64_t> wake_from_ns_{std::numeric_limits<std::int64_t>::min()};
};

/// A best-effort copy of a stream for progress displays (the bench's progress line) on a topic
/// of its own: at most one sample per period of wall time, plus every sample offered as a
/// change (a phase change, the last state). The full stream goes to its own topic every step:
/// a display has no business being sent a sample per bus step.
template <class T>
class ProgressWriter {
 public:
  ProgressWriter(Participant& p, const std::string& topic_name, Waker* waker,
                 std::chrono::nanoseconds period = std::chrono::milliseconds(100))
      : writer_(p, "lunar_realtime_writer", waker, topic_name), period_(period) {}

  /// Writes sample when it is a change or the period passed since the last one written.
  void offer(T& sample, bool change) {
    const auto now = std::chrono::steady_clock::now();
    if (change || now - last_ >= period_) {
      last_ = now;
      writer_.write(sample);
    }
  }

 private:
  Writer<T> writer_;
  std::chrono::nanoseconds period_;
  std::chrono::steady_clock::time_point last_{};
};

/// Plain-CDR bytes of a sample, exactly as its PubSubType puts them on the wire (with the
/// 4-byte encapsulation header).
template <class T>
std::vector<std::uint8_t> serialize(const T& sample) {
  typename TopicTraits<T>::PubSubType pst;
  T copy = sample;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(pst.getSerializedSizeProvider(&copy)());
  if (!pst.serialize(&copy, &payload)) {
    return {};
  }
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

}  // namespace lunar::dds
