// The `gaitopt` commands that talk to a gaitoptd server over HTTP (api/openapi.yaml):
//   submit JOB.json [--idempotency-key K]   prints the new job's id
//   status ID [--json]                      status, times, live progress, error
//   wait ID [--timeout S]                   a progress bar until the job finishes
//   result ID [-o FILE] [--csv]             the result JSON (or CSV), to stdout or a file
//   cancel ID                               DELETE: queued stops at once, running within ~1 s
//   list [--status S] [--limit N]           newest first
// Exit codes: 0 done (wait: succeeded), 1 the job failed or was cancelled, or the server could
// not be reached, 2 bad input (the server's message names the field), 3 wait timed out.
#pragma once

#include <string>

namespace gaitopt::clients {

struct ServerAccess {
  std::string url = "http://127.0.0.1:8080";  // --server, GAITOPT_SERVER
  std::string token;                          // --token-file, GAITOPT_TOKEN_FILE (read)
};

int submitJob(const ServerAccess& server, const std::string& job_file,
              const std::string& idempotency_key);
int showStatus(const ServerAccess& server, const std::string& id, bool raw_json);
int waitForJob(const ServerAccess& server, const std::string& id, double timeout_seconds,
               bool quiet);
int fetchResult(const ServerAccess& server, const std::string& id, const std::string& output,
                bool csv);
int cancelJob(const ServerAccess& server, const std::string& id);
int listJobs(const ServerAccess& server, const std::string& status, int limit);

}  // namespace gaitopt::clients
