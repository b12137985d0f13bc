// DDS samples made from a stored result (api/result_json.hpp): the doubles on the wire are the
// ones the REST result holds (JSON numbers are written and read back exactly).
//
// gaitopt::GaitTrajectory: every field of the result's model, gait, trajectory, impact and
// metrics, plus the result JSON itself (`result_json`), so a listener can store exactly what
// GET /v1/jobs/{id}/result returns.
//
// trajectory_msgs::msg::dds_::JointTrajectory_ (ROS 2), the mapping:
//   header.stamp     the publication time (Unix time; ROS 2's system clock)
//   header.frame_id  the model's base link
//   joint_names      the actuated joints (model.actuated); the base is not commanded
//   points[k]        positions q, velocities qd, accelerations qdd of those joints [rad,
//                    rad/s, rad/s^2], effort tau [N m], time_from_start t [s] since landing;
//                    one point per sample, except that the take-off instant (sampled once at
//                    the end of support and again at the start of flight) is sent once, as
//                    its flight sample, so that time_from_start increases strictly.
#pragma once

#include <string>

#include "api/api_error.hpp"
#include "gaitopt.h"
#include "ros2_joint_trajectory.h"

namespace gaitopt::api {

// Both samples of one published result, from one parse of its JSON (a large trajectory's
// result is tens of MB).
struct TrajectorySamples {
  gaitopt::GaitTrajectory gait;
  trajectory_msgs::msg::dds_::JointTrajectory_ joint;  // header.stamp = stamp_unix_seconds
};

// Throws ApiError("invalid_result", "", ...) when the text is not a result.
TrajectorySamples trajectorySamples(const std::string& job_id, const std::string& result_json,
                                    double stamp_unix_seconds);

}  // namespace gaitopt::api
