#include "vla/ros2/dds.h"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "vla/core/error.h"

namespace vla::ros2 {
namespace {

using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

// Room for a 640×480 RGB frame and more in one shared-memory segment (the default, 512 KiB,
// would push such frames to UDP).
constexpr std::uint32_t kShmSegmentBytes = 8u << 20;
// Participants per domain that unicast discovery reaches on 127.0.0.1 (RTPS participant ids).
constexpr std::uint32_t kLocalParticipants = 32;

fdds::DomainParticipantQos participant_qos(const ParticipantOptions& options) {
  fdds::DomainParticipantQos qos;
  qos.name(options.name);
  if (!options.loopback_only) return qos;
  qos.transport().use_builtin_transports = false;
  auto shm = std::make_shared<SharedMemTransportDescriptor>();
  shm->segment_size(kShmSegmentBytes);
  qos.transport().user_transports.push_back(shm);
  auto udp = std::make_shared<UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = {"127.0.0.1"};
  udp->maxInitialPeersRange = kLocalParticipants;
  qos.transport().user_transports.push_back(udp);
  Locator_t peer;
  peer.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(peer, 127, 0, 0, 1);
  qos.wire_protocol().builtin.initialPeersList.push_back(peer);
  return qos;
}

template <class Q>
void apply_profile(Q& qos, const QosProfile& profile) {
  qos.reliability().kind =
      profile.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = profile.depth;
  qos.durability().kind = profile.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                  : fdds::VOLATILE_DURABILITY_QOS;
  // Keep-last bounds the number of samples; the resource limits must agree with it.
  qos.resource_limits().max_samples_per_instance = profile.depth;
  qos.resource_limits().max_samples = profile.depth;
  qos.resource_limits().max_instances = 1;
  qos.resource_limits().allocated_samples = profile.depth;
}

}  // namespace

Participant::Participant(ParticipantOptions options) : options_(std::move(options)) {
  if (options_.domain_id < 0 || options_.domain_id > 232) {
    throw_invalid_argument("ROS 2 domain id must be in [0, 232], got " +
                           std::to_string(options_.domain_id));
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(options_.domain_id),
                                             participant_qos(options_));
  if (participant_ == nullptr) {
    throw_io("Fast-DDS could not create a participant on domain " +
             std::to_string(options_.domain_id));
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw_io("Fast-DDS could not create a publisher/subscriber");
  }
}

Participant::~Participant() {
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic* Participant::topic(const std::string& dds_topic, fdds::TypeSupport type,
                                const std::string& type_name) {
  std::lock_guard lock(mutex_);
  auto it = topics_.find(dds_topic);
  if (it != topics_.end()) {
    if (it->second->get_type_name() != type_name) {
      throw_invalid_argument("DDS topic '" + dds_topic + "' already has type '" +
                             it->second->get_type_name() + "', not '" + type_name + "'");
    }
    return it->second;
  }
  if (participant_->find_type(type_name).empty() &&
      type.register_type(participant_, type_name) != ReturnCode_t::RETCODE_OK) {
    throw_io("Fast-DDS could not register type '" + type_name + "'");
  }
  fdds::Topic* topic = participant_->create_topic(dds_topic, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw_io("Fast-DDS could not create topic '" + dds_topic + "'");
  topics_[dds_topic] = topic;
  return topic;
}

fdds::DataWriter* Participant::create_writer(fdds::Topic* topic, const QosProfile& profile,
                                             fdds::DataWriterListener* listener) {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  apply_profile(qos, profile);
  // Large samples (camera frames) are fragmented; synchronous writes keep latency lowest.
  qos.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  fdds::DataWriter* writer = publisher_->create_datawriter(topic, qos, listener);
  if (writer == nullptr) {
    throw_io("Fast-DDS could not create a writer on '" + topic->get_name() + "'");
  }
  return writer;
}

fdds::DataReader* Participant::create_reader(fdds::Topic* topic, const QosProfile& profile,
                                             fdds::DataReaderListener* listener) {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  apply_profile(qos, profile);
  fdds::DataReader* reader = subscriber_->create_datareader(topic, qos, listener);
  if (reader == nullptr) {
    throw_io("Fast-DDS could not create a reader on '" + topic->get_name() + "'");
  }
  return reader;
}

void Participant::delete_writer(fdds::DataWriter* writer) {
  if (writer != nullptr) publisher_->delete_datawriter(writer);
}

void Participant::delete_reader(fdds::DataReader* reader) {
  if (reader != nullptr) subscriber_->delete_datareader(reader);
}

}  // namespace vla::ros2
