// gaitoptd's DDS publisher: every succeeded job's trajectory on "gaitopt/trajectory"
// (gaitopt::GaitTrajectory) and on ROS 2's "rt/gaitopt/joint_trajectory"
// (trajectory_msgs::msg::dds_::JointTrajectory_), every status change on "gaitopt/job_events"
// (gaitopt::JobEvent). QoS, transports and the sample mapping: api/dds/dds_settings.hpp,
// api/dds/trajectory_samples.hpp, docs/dds.md.
//
// Publishing never blocks a solver or an HTTP thread: the observer calls only enqueue, and one
// thread of its own converts and writes. A DDS failure never loses a result: the job is stored
// before it is published; the failure is logged and counted in /metrics
// (gaitopt_dds_publish_failures_total).
#pragma once

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "api/dds/dds_settings.hpp"
#include "server/job_observer.hpp"
#include "server/server_metrics.hpp"

namespace gaitopt::server {

class DdsPublisher final : public JobObserver {
 public:
  // Never throws: when DDS cannot be set up (e.g. an invalid profiles file), the publisher is
  // disabled, error() says why, and every sample it is given counts as a failure.
  DdsPublisher(api::DdsSettings settings, ServerMetrics& metrics);
  // Publishes what is queued, waits up to 2 s for readers to acknowledge it, and leaves DDS.
  ~DdsPublisher() override;
  DdsPublisher(const DdsPublisher&) = delete;
  DdsPublisher& operator=(const DdsPublisher&) = delete;

  bool enabled() const { return impl_ != nullptr; }
  const std::string& error() const { return error_; }

  void statusChanged(const std::string& id, JobStatus status, double at,
                     const std::string& reason) override;
  void succeeded(const std::string& id, const std::string& result_json) override;

 private:
  struct Item {
    bool trajectory = false;
    std::string id;
    JobStatus status = JobStatus::kQueued;
    double at = 0.0;
    std::string text;  // the result JSON, or the event's reason
  };
  struct Impl;
  void enqueue(Item item);
  void run();
  void publish(const Item& item);

  ServerMetrics& metrics_;
  std::string error_;
  std::unique_ptr<Impl> impl_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Item> items_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace gaitopt::server
