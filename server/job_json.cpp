#include "server/job_json.hpp"

#include <cstdio>
#include <ctime>

#include "api/gait_job.hpp"

namespace gaitopt::server {

using nlohmann::json;

json timestamp(double unix_seconds) {
  if (unix_seconds <= 0.0) return nullptr;
  const auto whole = static_cast<std::time_t>(unix_seconds);
  const int millis = static_cast<int>((unix_seconds - static_cast<double>(whole)) * 1000.0);
  std::tm tm{};
  gmtime_r(&whole, &tm);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, millis);
  return buf;
}

json jobSummary(const std::string& spec) {
  // The defaults parseJob applies, so the summary says what was solved, not what was written.
  static const std::string default_stance = api::GaitJob().stance;
  static const std::string default_cost = api::costTypeName(GaitSolverOptions().cost.type);
  const json s = json::parse(spec, nullptr, false);  // validated when it was submitted
  const auto get = [](const json& object, const char* key) -> json {
    return object.is_object() && object.contains(key) ? object.at(key) : json(nullptr);
  };
  const json model = get(s, "model"), gait = get(s, "gait"), cost = get(s, "cost");
  json name = get(model, "bundled");
  if (name.is_null()) name = get(model, "name");
  const json stance = get(gait, "stance"), type = get(cost, "type");
  return {{"model", name},
          {"stride", get(gait, "stride")},
          {"period", get(gait, "period")},
          {"stance", stance.is_null() ? json(default_stance) : stance},
          {"cost", type.is_null() ? json(default_cost) : type},
          {"support_ratio", get(gait, "support_ratio")}};
}

json jobJson(const JobRecord& job, double now) {
  json out;
  out["id"] = job.id;
  out["status"] = toString(job.status);
  out["summary"] = jobSummary(job.spec);
  out["created_at"] = timestamp(job.created_at);
  out["started_at"] = timestamp(job.started_at);
  out["finished_at"] = timestamp(job.finished_at);
  out["attempts"] = job.attempts;
  out["server"] = job.server.empty() ? json(nullptr) : json(job.server);
  out["cancel_requested"] = job.cancel_requested;
  if (job.status == JobStatus::kRunning) {
    json p = {{"elapsed_seconds", now - job.started_at}};
    if (job.progress) {
      p["iteration"] = job.progress->iteration;
      p["energy_J"] = job.progress->energy_J;
      p["objective"] = job.progress->objective;
      p["gradient_norm"] = job.progress->gradient_norm;
      p["continuity_residual"] = job.progress->residual;
    } else {
      p["iteration"] = nullptr;  // restoring the initial guess's take-off continuity
    }
    out["progress"] = p;
  } else {
    out["progress"] = nullptr;
  }
  out["termination"] = job.termination.empty() ? json(nullptr) : json(job.termination);
  out["error"] = job.error_code.empty()
                     ? json(nullptr)
                     : json{{"code", job.error_code}, {"message", job.error_message}};
  json links = {{"self", "/v1/jobs/" + job.id}};
  if (job.has_result) {
    links["result"] = "/v1/jobs/" + job.id + "/result";
    links["poses"] = "/v1/jobs/" + job.id + "/poses";
  }
  out["links"] = links;
  return out;
}

json jobDetailJson(JobStore& store, const JobRecord& job, double now) {
  json out = jobJson(job, now);
  out["spec"] = json::parse(job.spec, nullptr, false);  // validated when it was submitted
  json history = json::array();
  for (const StatusChange& c : store.history(job.id))
    history.push_back(
        {{"status", toString(c.status)}, {"at", timestamp(c.at)}, {"reason", c.reason}});
  out["history"] = history;
  json plots = json::array();
  for (const std::string& name : store.figureNames(job.id))
    plots.push_back("/v1/jobs/" + job.id + "/plots/" + name + ".svg");
  out["links"]["plots"] = plots;
  return out;
}

}  // namespace gaitopt::server
