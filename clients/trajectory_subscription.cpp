#include "clients/trajectory_subscription.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "gaitoptPubSubTypes.h"

namespace gaitopt::clients {

namespace dds = eprosima::fastdds::dds;

struct TrajectorySubscription::Impl {
  dds::DomainParticipant* participant = nullptr;
  dds::DataReader* trajectories = nullptr;
  dds::DataReader* events = nullptr;
  ~Impl() { api::deleteParticipant(participant); }

  dds::DataReader* reader(dds::Subscriber* subscriber, dds::TypeSupport type,
                          const std::string& topic_name, int depth) {
    dds::Topic* topic = api::createTopic(participant, type, topic_name);
    dds::DataReader* r = subscriber->create_datareader(topic, api::readerQos(depth));
    if (r == nullptr) throw api::DdsError("cannot create a reader on " + topic_name);
    return r;
  }
};

TrajectorySubscription::TrajectorySubscription(const api::DdsSettings& settings, bool with_events,
                                               const std::string& name)
    : impl_(std::make_unique<Impl>()) {
  impl_->participant = api::createParticipant(settings, name);
  dds::Subscriber* subscriber = impl_->participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (subscriber == nullptr) throw api::DdsError("cannot create a DDS subscriber");
  impl_->trajectories =
      impl_->reader(subscriber, dds::TypeSupport(new gaitopt::GaitTrajectoryPubSubType()),
                    api::trajectoryTopic(settings), settings.depth);
  if (with_events) {
    impl_->events = impl_->reader(subscriber, dds::TypeSupport(new gaitopt::JobEventPubSubType()),
                                  api::jobEventsTopic(settings), settings.event_depth);
  }
}

TrajectorySubscription::~TrajectorySubscription() = default;

int TrajectorySubscription::matchedPublishers() const {
  dds::SubscriptionMatchedStatus status;
  impl_->trajectories->get_subscription_matched_status(status);
  return status.current_count;
}

std::optional<gaitopt::GaitTrajectory> TrajectorySubscription::nextTrajectory(double wait_seconds) {
  const auto whole = static_cast<int32_t>(wait_seconds);
  const auto nanos = static_cast<uint32_t>((wait_seconds - whole) * 1e9);
  if (!impl_->trajectories->wait_for_unread_message(eprosima::fastrtps::Duration_t(whole, nanos)))
    return std::nullopt;
  gaitopt::GaitTrajectory sample;
  dds::SampleInfo info;
  while (impl_->trajectories->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) return sample;
  }
  return std::nullopt;
}

std::optional<gaitopt::JobEvent> TrajectorySubscription::nextEvent() {
  if (impl_->events == nullptr) return std::nullopt;
  gaitopt::JobEvent event;
  dds::SampleInfo info;
  while (impl_->events->take_next_sample(&event, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) return event;
  }
  return std::nullopt;
}

void addDdsOptions(CLI::App& app, api::DdsSettings& settings) {
  app.add_option("--domain", settings.domain_id, "DDS domain id")
      ->envname("GAITOPT_DDS_DOMAIN")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--topic-prefix", settings.topic_prefix, "as gaitoptd's --dds-topic-prefix")
      ->envname("GAITOPT_DDS_TOPIC_PREFIX")
      ->capture_default_str();
}

const char* statusName(gaitopt::JobStatus status) {
  switch (status) {
    case gaitopt::QUEUED:
      return "queued";
    case gaitopt::RUNNING:
      return "running";
    case gaitopt::SUCCEEDED:
      return "succeeded";
    case gaitopt::FAILED:
      return "failed";
    case gaitopt::CANCELLED:
      return "cancelled";
  }
  return "unknown";
}

}  // namespace gaitopt::clients
