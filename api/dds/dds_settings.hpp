// What gaitoptd's publisher and the DDS clients agree on: domain, topic names, QoS, and how a
// participant's transports are chosen. Fast DDS 2.9.
//
// Transports: when FASTRTPS_DEFAULT_PROFILES_FILE names a Fast DDS XML profiles file, it is
// loaded and its default participant profile decides transports and discovery (network-wide
// discovery is switched on there, deliberately). Otherwise the participant uses UDPv4 on the
// loopback interface only, discovering peers by unicast to 127.0.0.1: nothing leaves the
// machine, like the HTTP server's default bind (../shared/ENVIRONMENT.md).
//
// QoS of both topics, writer and reader alike: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST(depth), so
// a controller that starts late still gets the latest samples.
#pragma once

#include <stdexcept>
#include <string>

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Topic;
class TypeSupport;
class DataWriterQos;
class DataReaderQos;
}  // namespace eprosima::fastdds::dds

namespace gaitopt::api {

struct DdsSettings {
  int domain_id = 0;
  std::string topic_prefix = "gaitopt";
  int depth = 10;         // trajectories kept for late joiners
  int event_depth = 100;  // job events kept for late joiners
};

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "gaitopt/trajectory", "gaitopt/job_events", and ROS 2's "rt/gaitopt/joint_trajectory" (the
// "rt/" prefix is how ROS 2 names its topics in DDS).
std::string trajectoryTopic(const DdsSettings& s);
std::string jobEventsTopic(const DdsSettings& s);
std::string jointTrajectoryTopic(const DdsSettings& s);

// A participant as described above; throws DdsError (naming the profiles file when that is the
// cause). Delete it with deleteParticipant.
eprosima::fastdds::dds::DomainParticipant* createParticipant(const DdsSettings& s,
                                                             const std::string& name);
void deleteParticipant(eprosima::fastdds::dds::DomainParticipant* participant);

// `type` registered with the participant and the topic `name` of it; throws DdsError.
eprosima::fastdds::dds::Topic* createTopic(eprosima::fastdds::dds::DomainParticipant* participant,
                                           eprosima::fastdds::dds::TypeSupport type,
                                           const std::string& name);

eprosima::fastdds::dds::DataWriterQos writerQos(int depth);
eprosima::fastdds::dds::DataReaderQos readerQos(int depth);

}  // namespace gaitopt::api
