// The Fast-DDS layer of vla::ros2: a DomainParticipant confined to this machine, and typed
// writers/readers of generated ROS 2 message types on ROS 2 topic names with ROS 2 QoS.
//
// Internal to the module (its .cpp files and tests): it includes Fast-DDS headers, whose
// templates are heavy, so public headers (ros2_robot.h, sim_bridge.h) never include it.
//
// Loopback only (default): the participant uses shared memory and UDPv4 on 127.0.0.1 alone
// (no multicast on other interfaces, no builtin transports), with unicast discovery to
// 127.0.0.1, so nothing leaves the machine. Readers take samples on Fast-DDS's listener thread
// and hand each one to a callback, which must be quick (copy the newest value and return);
// every queue on the path is bounded by the topic's KEEP_LAST depth.
#pragma once

#include <atomic>
#include <chrono>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "vla/ros2/names.h"

namespace vla::ros2 {

struct ParticipantOptions {
  int domain_id = 0;          // 0..232 (RTPS port mapping)
  bool loopback_only = true;  // shared memory + UDPv4 on 127.0.0.1 only
  std::string name = "vla";   // the participant's name, seen by discovery tools
};

namespace fdds = eprosima::fastdds::dds;

class Participant {
 public:
  explicit Participant(ParticipantOptions options);  // throws vla::Error when DDS refuses
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // The topic `dds_topic` of `type` (registered under `type_name`, by default the type's own
  // name: the ROS 2 one for generated types). Created once per name; a second request with a
  // different type name throws.
  fdds::Topic* topic(const std::string& dds_topic, fdds::TypeSupport type,
                     const std::string& type_name);
  fdds::DataWriter* create_writer(fdds::Topic* topic, const QosProfile& qos,
                                  fdds::DataWriterListener* listener = nullptr);
  fdds::DataReader* create_reader(fdds::Topic* topic, const QosProfile& qos,
                                  fdds::DataReaderListener* listener);
  void delete_writer(fdds::DataWriter* writer);
  void delete_reader(fdds::DataReader* reader);
  int domain_id() const { return options_.domain_id; }

 private:
  ParticipantOptions options_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, fdds::Topic*> topics_;
};

// What a Writer and a Reader share: the topic of `PubSub::type` on a ROS 2 topic name (the type
// registered under its own name — the ROS 2 one — unless overridden), and the number of matched
// peers, which the entity's listener keeps up to date.
template <class PubSub>
class Endpoint {
 public:
  using Message = typename PubSub::type;
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;

  int matched() const { return matched_.load(); }
  // Waits until at least `count` peers matched; false on timeout.
  bool wait_matched(int count, std::chrono::milliseconds timeout) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (matched() < count) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }

 protected:
  Endpoint(std::shared_ptr<Participant> participant, const std::string& ros_topic,
           const std::string& type_name_override)
      : participant_(std::move(participant)) {
    fdds::TypeSupport type(new PubSub());
    const std::string type_name =
        type_name_override.empty() ? type.get_type_name() : type_name_override;
    topic_ = participant_->topic(dds_topic_name(ros_topic), type, type_name);
  }
  ~Endpoint() = default;

  std::shared_ptr<Participant> participant_;
  fdds::Topic* topic_ = nullptr;
  std::atomic<int> matched_{0};
};

// A writer of `PubSub::type` on a ROS 2 topic. publish() never blocks for long (best effort
// drops; reliable keep-last replaces the oldest sample when readers lag).
template <class PubSub>
class Writer : public Endpoint<PubSub> {
 public:
  using Message = typename PubSub::type;
  Writer(std::shared_ptr<Participant> participant, const std::string& ros_topic,
         const QosProfile& qos, const std::string& type_name_override = "")
      : Endpoint<PubSub>(std::move(participant), ros_topic, type_name_override),
        listener_(&this->matched_) {
    writer_ = this->participant_->create_writer(this->topic_, qos, &listener_);
  }
  ~Writer() { this->participant_->delete_writer(writer_); }

  bool publish(const Message& message) {
    return writer_->write(const_cast<Message*>(&message));  // Fast-DDS 2.x takes void*
  }

 private:
  struct Listener : fdds::DataWriterListener {
    explicit Listener(std::atomic<int>* m) : matched(m) {}
    void on_publication_matched(fdds::DataWriter*,
                                const fdds::PublicationMatchedStatus& status) override {
      matched->store(status.current_count);
    }
    std::atomic<int>* matched;
  };
  Listener listener_;
  fdds::DataWriter* writer_ = nullptr;
};

// A reader of `PubSub::type` on a ROS 2 topic; `on_message` runs on Fast-DDS's listener thread
// for every valid sample, in order.
template <class PubSub>
class Reader : public Endpoint<PubSub> {
 public:
  using Message = typename PubSub::type;
  using Callback = std::function<void(const Message&)>;
  Reader(std::shared_ptr<Participant> participant, const std::string& ros_topic,
         const QosProfile& qos, Callback on_message, const std::string& type_name_override = "")
      : Endpoint<PubSub>(std::move(participant), ros_topic, type_name_override),
        listener_(std::move(on_message), &this->matched_) {
    reader_ = this->participant_->create_reader(this->topic_, qos, &listener_);
  }
  ~Reader() { this->participant_->delete_reader(reader_); }

  std::int64_t received() const { return listener_.received.load(); }

 private:
  struct Listener : fdds::DataReaderListener {
    Listener(Callback cb, std::atomic<int>* m) : callback(std::move(cb)), matched(m) {}
    void on_data_available(fdds::DataReader* reader) override {
      fdds::SampleInfo info;
      while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        received.fetch_add(1);
        callback(sample);
      }
    }
    void on_subscription_matched(fdds::DataReader*,
                                 const fdds::SubscriptionMatchedStatus& status) override {
      matched->store(status.current_count);
    }
    Callback callback;
    std::atomic<int>* matched;
    Message sample;  // reused: its buffers keep their capacity between samples
    std::atomic<std::int64_t> received{0};
  };
  Listener listener_;
  fdds::DataReader* reader_ = nullptr;
};

}  // namespace vla::ros2
