// A DDS subscription to gaitoptd's topics, shared by gaitopt-listen and gaitopt-play: the
// participant, topics and QoS of api/dds/dds_settings.hpp (matching the publisher's), with a
// poll for the next trajectory or job event.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>

#include "api/dds/dds_settings.hpp"
#include "gaitopt.h"

namespace gaitopt::clients {

class TrajectorySubscription {
 public:
  // Throws api::DdsError when DDS cannot be set up.
  TrajectorySubscription(const api::DdsSettings& settings, bool with_events,
                         const std::string& name);
  ~TrajectorySubscription();
  TrajectorySubscription(const TrajectorySubscription&) = delete;
  TrajectorySubscription& operator=(const TrajectorySubscription&) = delete;

  // Publishers matched on the trajectory topic now.
  int matchedPublishers() const;
  // The next trajectory, waiting up to `wait_seconds`; empty if none arrived.
  std::optional<gaitopt::GaitTrajectory> nextTrajectory(double wait_seconds);
  // The next job event already received (no wait); empty if none.
  std::optional<gaitopt::JobEvent> nextEvent();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The options every DDS client takes, each with the variable gaitoptd's flag has:
// --domain (GAITOPT_DDS_DOMAIN), --topic-prefix (GAITOPT_DDS_TOPIC_PREFIX).
void addDdsOptions(CLI::App& app, api::DdsSettings& settings);

// "queued", ... for a JobEvent's status.
const char* statusName(gaitopt::JobStatus status);

}  // namespace gaitopt::clients
