#include "api/dds/dds_settings.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <memory>

namespace gaitopt::api {

namespace dds = eprosima::fastdds::dds;

std::string trajectoryTopic(const DdsSettings& s) { return s.topic_prefix + "/trajectory"; }
std::string jobEventsTopic(const DdsSettings& s) { return s.topic_prefix + "/job_events"; }
std::string jointTrajectoryTopic(const DdsSettings& s) {
  return "rt/" + s.topic_prefix + "/joint_trajectory";
}

dds::DomainParticipant* createParticipant(const DdsSettings& s, const std::string& name) {
  // Fast DDS logs to stdout by default; programs here keep stdout for their own output (the
  // ready line, samples), so its log goes to stderr. Before the factory exists: it logs while
  // loading the profiles file.
  auto consumer = std::make_unique<dds::StdoutErrConsumer>();
  consumer->stderr_threshold(dds::Log::Kind::Info);
  dds::Log::ClearConsumers();
  dds::Log::RegisterConsumer(std::move(consumer));
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos;
  const char* profiles = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  if (profiles != nullptr && *profiles != '\0') {
    if (factory->load_XML_profiles_file(profiles) != ReturnCode_t::RETCODE_OK)
      throw DdsError(std::string("FASTRTPS_DEFAULT_PROFILES_FILE ") + profiles +
                     ": not a valid Fast DDS profiles file");
    qos = factory->get_default_participant_qos();
  } else {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back("127.0.0.1");
    udp->maxInitialPeersRange = 32;  // participants of one domain on this host
    qos.transport().user_transports.push_back(udp);
    qos.transport().use_builtin_transports = false;
    eprosima::fastrtps::rtps::Locator_t peer;
    peer.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
    qos.wire_protocol().builtin.initialPeersList.push_back(peer);
    // Announce often: a lost first discovery reply then costs ~0.3 s, not the default 3 s.
    qos.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod = {0, 300000000};
  }
  qos.name(name);
  dds::DomainParticipant* p = factory->create_participant(s.domain_id, qos);
  if (p == nullptr)
    throw DdsError("cannot create a DDS participant on domain " + std::to_string(s.domain_id));
  return p;
}

void deleteParticipant(dds::DomainParticipant* participant) {
  if (participant == nullptr) return;
  participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
}

dds::Topic* createTopic(dds::DomainParticipant* participant, dds::TypeSupport type,
                        const std::string& name) {
  if (type.register_type(participant) != ReturnCode_t::RETCODE_OK)
    throw DdsError("cannot register type " + type.get_type_name());
  dds::Topic* topic = participant->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw DdsError("cannot create topic " + name);
  return topic;
}

namespace {

// What writers and readers of gaitopt's topics share, so that they match.
template <typename Qos>
void setCommon(Qos& q, int depth) {
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  q.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}

}  // namespace

dds::DataWriterQos writerQos(int depth) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  setCommon(q, depth);
  // A late joiner gets the history within about a heartbeat.
  q.reliable_writer_qos().times.heartbeatPeriod = {0, 200000000};
  // Large samples are fragmented and sent by Fast DDS's own thread: write() never waits on
  // the network.
  q.publish_mode().kind = dds::ASYNCHRONOUS_PUBLISH_MODE;
  return q;
}

dds::DataReaderQos readerQos(int depth) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  setCommon(q, depth);
  return q;
}

}  // namespace gaitopt::api
