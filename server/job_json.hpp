// A job as the HTTP API shows it (api/openapi.yaml, schemas.JobResource and JobDetail): its
// status, times, live progress, links and a summary of what it solves.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "server/job_record.hpp"
#include "server/job_store.hpp"

namespace gaitopt::server {

// RFC 3339, UTC, milliseconds: "2026-12-14T22:31:05.123Z"; null for 0 ("not yet").
nlohmann::json timestamp(double unix_seconds);

// What a table of jobs shows of the spec, read off its JSON without building the model:
// {"model": the bundled name or the inline model's "name" (null when it gives none),
//  "stride", "period", "stance", "cost" (the cost type), "support_ratio" (null: optimised)}.
nlohmann::json jobSummary(const std::string& spec);

// The job resource (POST /v1/jobs, GET /v1/jobs, DELETE); `now` for a running job's elapsed
// time.
nlohmann::json jobJson(const JobRecord& job, double now);

// The job with its spec, history and figure links (GET /v1/jobs/{id}).
nlohmann::json jobDetailJson(JobStore& store, const JobRecord& job, double now);

}  // namespace gaitopt::server
