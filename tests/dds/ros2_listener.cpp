// A ROS 2-style subscriber for the DDS tests, built from tests/dds/ros2_trajectory_msgs.idl
// (not from gaitopt's IDL): takes every JointTrajectory on rt/PREFIX/joint_trajectory (the
// publisher's TRANSIENT_LOCAL history) within TIMEOUT seconds of the first and prints the last
// as JSON: {"count", "frame_id", "joint_names", "points", "first_positions", "first_effort",
// "last_time", "positions", "velocities", "accelerations", "efforts", "times" (every point)}.
// Usage: ros2_listener DOMAIN PREFIX TIMEOUT. Loopback transports only.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "ros2_trajectory_msgsPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
using Msg = trajectory_msgs::msg::dds_::JointTrajectory_;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: ros2_listener DOMAIN PREFIX TIMEOUT\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const std::string topic_name = std::string("rt/") + argv[2] + "/joint_trajectory";
  const int timeout = std::atoi(argv[3]);

  // The same loopback-only discovery as gaitopt's default, written out independently.
  fdds::DomainParticipantQos pq;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  udp->maxInitialPeersRange = 32;
  pq.transport().user_transports.push_back(udp);
  pq.transport().use_builtin_transports = false;
  eprosima::fastrtps::rtps::Locator_t peer;
  peer.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
  pq.wire_protocol().builtin.initialPeersList.push_back(peer);
  pq.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod = {0, 300000000};
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* p = factory->create_participant(domain, pq);
  fdds::TypeSupport type(new trajectory_msgs::msg::dds_::JointTrajectory_PubSubType());
  type.register_type(p);
  fdds::Topic* topic = p->create_topic(topic_name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 10;
  fdds::DataReader* reader =
      p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader(topic, rq);
  std::printf("ros2_listener: subscribed to %s as %s\n", topic_name.c_str(),
              type.get_type_name().c_str());
  std::fflush(stdout);

  std::optional<Msg> last;
  int count = 0;
  // Wait for the first sample, then take what else the history holds.
  for (int waited = 0; waited < 10 * timeout; ++waited) {
    if (!reader->wait_for_unread_message({0, 100000000})) {
      if (last) break;
      continue;
    }
    Msg m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      last = m;
      ++count;
    }
  }
  int code = 3;
  if (last) {
    nlohmann::json out;
    out["count"] = count;
    out["type"] = type.get_type_name();
    out["frame_id"] = last->header_().frame_id_();
    out["joint_names"] = last->joint_names_();
    out["points"] = last->points_().size();
    out["first_positions"] = last->points_().front().positions_();
    out["first_velocities"] = last->points_().front().velocities_();
    out["first_effort"] = last->points_().front().effort_();
    const auto& d = last->points_().back().time_from_start_();
    out["last_time"] = d.sec_() + 1e-9 * d.nanosec_();
    for (const auto& point : last->points_()) {
      out["positions"].push_back(point.positions_());
      out["velocities"].push_back(point.velocities_());
      out["accelerations"].push_back(point.accelerations_());
      out["efforts"].push_back(point.effort_());
      const auto& t = point.time_from_start_();
      out["times"].push_back(t.sec_() + 1e-9 * t.nanosec_());
    }
    std::printf("%s\n", out.dump().c_str());
    code = 0;
  }
  p->delete_contained_entities();
  factory->delete_participant(p);
  return code;
}
