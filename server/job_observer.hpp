// Who hears about a job's life besides the store: the DDS publisher (server/dds_publisher).
// Called on the thread that made the change, right after the store committed it, in order for
// any one job; an observer must return at once (the publisher only enqueues).
#pragma once

#include <string>

#include "server/job_record.hpp"

namespace gaitopt::server {

class JobObserver {
 public:
  virtual ~JobObserver() = default;
  virtual void statusChanged(const std::string& id, JobStatus status, double at,
                             const std::string& reason) = 0;
  // Before statusChanged(kSucceeded): the stored result JSON of a job that succeeded.
  virtual void succeeded(const std::string& id, const std::string& result_json) = 0;
};

}  // namespace gaitopt::server
