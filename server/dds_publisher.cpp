#include "server/dds_publisher.hpp"

#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "api/dds/trajectory_samples.hpp"
#include "gaitoptPubSubTypes.h"
#include "ros2_joint_trajectoryPubSubTypes.h"

namespace gaitopt::server {

namespace dds = eprosima::fastdds::dds;

struct DdsPublisher::Impl {
  dds::DomainParticipant* participant = nullptr;
  dds::DataWriter* trajectory = nullptr;
  dds::DataWriter* joint_trajectory = nullptr;
  dds::DataWriter* events = nullptr;
  unsigned long long event_seq = 0;

  ~Impl() { api::deleteParticipant(participant); }

  dds::DataWriter* writer(dds::Publisher* publisher, dds::TypeSupport type,
                          const std::string& topic_name, int depth) {
    dds::Topic* topic = api::createTopic(participant, type, topic_name);
    dds::DataWriter* w = publisher->create_datawriter(topic, api::writerQos(depth));
    if (w == nullptr) throw api::DdsError("cannot create a writer on " + topic_name);
    return w;
  }
};

namespace {

gaitopt::JobStatus wireStatus(JobStatus s) {
  switch (s) {
    case JobStatus::kQueued:
      return gaitopt::QUEUED;
    case JobStatus::kRunning:
      return gaitopt::RUNNING;
    case JobStatus::kSucceeded:
      return gaitopt::SUCCEEDED;
    case JobStatus::kFailed:
      return gaitopt::FAILED;
    case JobStatus::kCancelled:
      return gaitopt::CANCELLED;
  }
  return gaitopt::FAILED;
}

}  // namespace

DdsPublisher::DdsPublisher(api::DdsSettings settings, ServerMetrics& metrics) : metrics_(metrics) {
  try {
    auto impl = std::make_unique<Impl>();
    impl->participant = api::createParticipant(settings, "gaitoptd");
    dds::Publisher* publisher = impl->participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    if (publisher == nullptr) throw api::DdsError("cannot create a DDS publisher");
    impl->trajectory =
        impl->writer(publisher, dds::TypeSupport(new gaitopt::GaitTrajectoryPubSubType()),
                     api::trajectoryTopic(settings), settings.depth);
    impl->joint_trajectory = impl->writer(
        publisher, dds::TypeSupport(new trajectory_msgs::msg::dds_::JointTrajectory_PubSubType()),
        api::jointTrajectoryTopic(settings), settings.depth);
    impl->events = impl->writer(publisher, dds::TypeSupport(new gaitopt::JobEventPubSubType()),
                                api::jobEventsTopic(settings), settings.event_depth);
    impl_ = std::move(impl);
  } catch (const std::exception& e) {
    error_ = e.what();
    std::fprintf(stderr, "gaitoptd: DDS is off: %s; jobs run and are stored as usual\n",
                 error_.c_str());
  }
  thread_ = std::thread([this] { run(); });
}

DdsPublisher::~DdsPublisher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  ready_.notify_all();
  thread_.join();
  if (impl_) {
    for (dds::DataWriter* w : {impl_->trajectory, impl_->joint_trajectory, impl_->events})
      w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  }
}

void DdsPublisher::statusChanged(const std::string& id, JobStatus status, double at,
                                 const std::string& reason) {
  enqueue({false, id, status, at, reason});
}

void DdsPublisher::succeeded(const std::string& id, const std::string& result_json) {
  enqueue({true, id, JobStatus::kSucceeded, unixNow(), result_json});
}

void DdsPublisher::enqueue(Item item) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    items_.push_back(std::move(item));
  }
  ready_.notify_one();
}

void DdsPublisher::run() {
  for (;;) {
    Item item;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      ready_.wait(lock, [&] { return stopping_ || !items_.empty(); });
      if (items_.empty()) return;  // stopping, and everything queued was published
      item = std::move(items_.front());
      items_.pop_front();
    }
    publish(item);
  }
}

void DdsPublisher::publish(const Item& item) {
  const char* what = item.trajectory ? "trajectory" : "job event";
  try {
    if (!impl_) throw api::DdsError(error_);
    if (item.trajectory) {
      api::TrajectorySamples samples = api::trajectorySamples(item.id, item.text, item.at);
      if (!impl_->trajectory->write(&samples.gait))
        throw api::DdsError("the trajectory writer refused the sample");
      if (!impl_->joint_trajectory->write(&samples.joint))
        throw api::DdsError("the joint_trajectory writer refused the sample");
    } else {
      gaitopt::JobEvent event;
      event.job_id(item.id);
      event.status(wireStatus(item.status));
      event.at(item.at);
      event.seq(++impl_->event_seq);
      event.reason(item.text);
      if (!impl_->events->write(&event))
        throw api::DdsError("the job event writer refused the sample");
    }
  } catch (const std::exception& e) {
    metrics_.countDdsFailure();
    std::fprintf(stderr, "gaitoptd: job %s: %s not published on DDS: %s\n", item.id.c_str(), what,
                 e.what());
  }
}

}  // namespace gaitopt::server
