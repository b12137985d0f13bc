// gaitopt: the command-line client.
//
//   gaitopt solve JOB.json [-o RESULT.json] [--plots DIR] [--threads 2]
//                                                           solve a job in this process
//   gaitopt check JOB.json                                  validate a job, print its problem
//   gaitopt submit | status | wait | result | cancel | list  talk to gaitoptd
//                                                           (clients/remote_commands.hpp)
//
// Exit codes of solve and check: 0 converged (check: valid), 1 not converged (the outputs are
// written all the same), 2 bad input (the message names the job's field), 130 a second Ctrl-C.
// Ctrl-C during a solve raises the solver's cancel flag: the solve stops within about a
// second and the last iterate is reported and written.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <mutex>
#include <string>

#include "api/gait_job.hpp"
#include "api/job_run.hpp"
#include "api/model_catalog.hpp"
#include "api/step_figures.hpp"
#include "api/token_file.hpp"
#include "clients/remote_commands.hpp"

namespace {

using namespace gaitopt;

constexpr int kConverged = 0;
constexpr int kNotConverged = 1;
constexpr int kBadInput = 2;

std::atomic<bool> g_cancel{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void onInterrupt(int) {
  if (g_cancel.exchange(true)) std::_Exit(130);  // the second Ctrl-C: stop at once
}

struct SolveArgs {
  std::string job_file;
  std::string output;
  std::string plots;
  std::string models_dir;
  int threads = 0;  // 0: the job's solver.threads
  bool quiet = false;
};

api::GaitJob loadJob(const std::string& file, const std::string& models_dir) {
  const std::string text = api::readTextFile(file);
  return api::parseJob(text, api::ModelCatalog::load(models_dir));
}

// A file we can write to later, checked before a long solve.
void checkWritable(const std::string& path, const char* what) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::absolute(fs::path(path)).parent_path();
  if (!fs::is_directory(dir) || ::access(dir.c_str(), W_OK) != 0)
    throw api::ApiError("not_writable", path,
                        std::string(what) + " " + path + ": folder " + dir.string() +
                            " does not exist or is not writable");
}

// The live progress line, on stderr: rewritten in place on a terminal, one line every ten
// seconds otherwise.
class ProgressLine {
 public:
  explicit ProgressLine(bool quiet) : quiet_(quiet), tty_(::isatty(STDERR_FILENO) != 0) {}
  void update(const SolverProgress& p) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_ = p;
    have_ = true;
  }
  void tick(double elapsed) {
    if (quiet_) return;
    if (!tty_ && elapsed < next_plain_) return;
    next_plain_ = elapsed + 10.0;
    char line[200];
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (have_) {
        std::snprintf(
            line, sizeof(line), "iteration %4d   E %11.5f J   |grad| %9.3e   |c| %9.3e   %7.1f s",
            last_.iteration, last_.energy_J, last_.gradient_norm, last_.residual, elapsed);
      } else {
        std::snprintf(line, sizeof(line),
                      "restoring take-off continuity of the initial guess ...   %7.1f s", elapsed);
      }
    }
    if (g_cancel.load())
      std::strncat(line, "   (cancelling)", sizeof(line) - std::strlen(line) - 1);
    std::fprintf(stderr, tty_ ? "\r%-96s" : "%s\n", line);
    std::fflush(stderr);
    shown_ = true;
  }
  void finish() {
    if (!quiet_ && tty_ && shown_) std::fprintf(stderr, "\r%-96s\r", "");
  }

 private:
  bool quiet_, tty_;
  bool have_ = false, shown_ = false;
  double next_plain_ = 0.0;
  SolverProgress last_;
  std::mutex mutex_;
};

// The reference's Table 2: each joint pair's figures averaged over left and right.
void printActuatorTable(const api::GaitJob& job, const Model& model, const StepResult& step) {
  struct Column {
    std::string name;
    const JointMetrics* m;
  };
  std::vector<Column> columns;
  std::vector<bool> done(model.n_actuated, false);
  for (int j = 0; j < model.n_actuated; ++j) {
    if (done[j] || j >= static_cast<int>(step.metrics.left_right_mean.size())) continue;
    std::string name = model.coordinate_names[j];
    for (const auto& [l, r] : job.model.mirror) {
      if (l == name || r == name) {
        done[model.coordinateIndex(l)] = done[model.coordinateIndex(r)] = true;
        name = api::pairName(l, r);
      }
    }
    done[j] = true;
    columns.push_back({name, &step.metrics.left_right_mean[j]});
  }
  std::printf("\nActuator requirement (as the reference's Table 2: left and right averaged)\n");
  std::printf("  %-32s", "");
  for (const Column& c : columns) std::printf(" %12s", c.name.c_str());
  std::printf("\n");
  auto row = [&](const char* label, double JointMetrics::*field) {
    std::printf("  %-32s", label);
    for (const Column& c : columns) std::printf(" %12.2f", c.m->*field);
    std::printf("\n");
  };
  row("peak angular velocity [rad/s]", &JointMetrics::peak_velocity);
  row("peak torque [N m]", &JointMetrics::peak_torque);
  row("peak power (positive) [W]", &JointMetrics::peak_power_positive);
  row("peak power (negative) [W]", &JointMetrics::peak_power_negative);
  row("consumption power [W]", &JointMetrics::mean_power);
  const StepMetrics& m = step.metrics;
  std::printf("  %-32s %12.2f\n", "total consumption power [W]", m.mean_power_W);
  std::printf("  %-32s %12.4f\n", "energy per step E [J]", m.energy_J);
  std::printf("  %-32s %12.4f\n", "impact loss [J]", m.impact_loss_J);
  std::printf("  %-32s %12.4f\n", "support ratio alpha", step.support_ratio);
  std::printf("  %-32s %12.4f\n", "cost of transport E / (m g S)", m.cost_of_transport);
}

void printValidity(const StepResult& step) {
  std::printf("\nValidity (physical checks over the samples; the reference applies none)\n");
  int failed = 0;
  for (const ValidityCheck& c : step.validity.checks) {
    const bool min_check = c.name.rfind("min_", 0) == 0;
    std::printf("  %-4s  %-26s %12.4g  %s %-10.4g at t = %.4f s  %s\n", c.ok ? "ok" : "FAIL",
                c.name.c_str(), c.worst, min_check ? ">=" : "<=", c.limit, c.t, c.detail.c_str());
    if (!c.ok) ++failed;
  }
  if (failed == 0) {
    std::printf("  the step is physically valid\n");
  } else {
    std::printf("  the step is NOT physically valid: %d of %zu checks fail\n", failed,
                step.validity.checks.size());
  }
}

// Writes `text` to `path` whole or not at all (a temporary file renamed into place).
void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::ofstream out(tmp, std::ios::binary);
  out << text;
  out.close();
  if (!out || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + path);
  }
}

int solve(const SolveArgs& args) {
  api::GaitJob job;
  try {
    job = loadJob(args.job_file, args.models_dir);  // a bad job is reported before anything runs
    if (args.threads > 0) job.threads = args.threads;
    if (!args.output.empty()) checkWritable(args.output, "-o");
    if (!args.plots.empty()) std::filesystem::create_directories(args.plots);
  } catch (const api::ApiError& e) {
    std::fprintf(stderr, "gaitopt: %s: %s\n", args.job_file.c_str(), e.what());
    return kBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "gaitopt: --plots %s: %s\n", args.plots.c_str(), e.what());
    return kBadInput;
  }

  ProgressLine progress(args.quiet);
  api::JobRunOptions run;
  run.cancel = &g_cancel;
  run.progress = [&](const SolverProgress& p) { progress.update(p); };
  run.figures = !args.plots.empty();
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);

  // The solve runs on its own thread so that this one can tick the progress line; waiting on
  // the future returns the moment the solve ends, not at the next tick.
  const auto start = std::chrono::steady_clock::now();
  std::future<api::JobOutcome> solving =
      std::async(std::launch::async, [&] { return api::runJob(job, run); });
  while (solving.wait_for(std::chrono::milliseconds(200)) != std::future_status::ready)
    progress.tick(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  progress.finish();
  api::JobOutcome outcome;
  try {
    outcome = solving.get();
  } catch (const api::ApiError& e) {
    std::fprintf(stderr, "gaitopt: %s: %s\n", args.job_file.c_str(), e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gaitopt: the solver failed: %s\n", e.what());
    return kNotConverged;
  }
  const GaitSolverSummary& summary = outcome.summary;
  std::printf("%s", summary.fullReport().c_str());
  if (!summary.converged())
    std::printf("\nnote: the solve did not converge (%s); what follows is its last iterate\n",
                toString(summary.termination));
  if (!outcome.step) {
    std::fprintf(stderr,
                 "gaitopt: the step of the last iterate cannot be sampled (%s); no "
                 "result written\n",
                 outcome.sample_error.c_str());
    return kNotConverged;
  }
  printActuatorTable(job, *job.problem.model, *outcome.step);
  printValidity(*outcome.step);

  int status = summary.converged() ? kConverged : kNotConverged;
  if (!args.output.empty()) {
    try {
      writeFileAtomically(args.output, outcome.result_json);
      std::printf("\nresult written to %s\n", args.output.c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gaitopt: result not written: %s\n", e.what());
      status = kNotConverged;
    }
  }
  if (!args.plots.empty()) {
    try {
      for (const api::StepFigure& f : outcome.figures)
        writeFileAtomically((std::filesystem::path(args.plots) / f.file).string(), f.svg);
      std::printf("%zu figures written to %s\n", outcome.figures.size(), args.plots.c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gaitopt: figures not written: %s\n", e.what());
      status = kNotConverged;
    }
  }
  if (g_cancel.load()) std::fprintf(stderr, "gaitopt: cancelled\n");
  return status;
}

int check(const std::string& job_file, const std::string& models_dir) {
  try {
    const api::GaitJob job = loadJob(job_file, models_dir);
    const Model& m = *job.problem.model;
    std::printf("%s: valid\n", job_file.c_str());
    std::printf("  model        %s (%s), %d actuated joints, %.3f kg\n", m.name.c_str(),
                job.model.bundled.empty() ? "inline URDF" : "bundled", m.n_actuated, m.total_mass);
    std::printf("  gait         S = %g m, T = %g s, stance %s\n", job.problem.stride,
                job.problem.period, job.stance.c_str());
    std::printf("  cost         %s\n", api::costTypeName(job.solver.cost.type));
    std::printf("  solver       %s, M = %d nodes, at most %d iterations and %g s, %d thread%s\n",
                api::minimizerName(job.solver.minimizer), job.solver.nodes,
                job.solver.max_iterations, job.solver.max_time_seconds, job.threads,
                job.threads == 1 ? "" : "s");
    std::printf("  constraints  %s\n", job.solver.physical.any() ? "on" : "none");
    std::printf("  start        %s\n",
                job.solver.warm_start ? "the given solution" : "the default initial guess");
    return 0;
  } catch (const api::ApiError& e) {
    std::fprintf(stderr, "gaitopt: %s: %s\n", job_file.c_str(), e.what());
    return kBadInput;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "gaitopt: minimum-energy periodic running gaits for bipeds described in URDF (Fujimoto "
      "2007)"};
  app.require_subcommand(1);
  app.fallthrough();
  SolveArgs args;
  args.models_dir = api::defaultModelsDir();
  app.add_option("--models-dir", args.models_dir, "folder of catalog.json and the bundled URDFs")
      ->envname("GAITOPT_MODELS_DIR")
      ->capture_default_str();

  CLI::App* solve_cmd = app.add_subcommand(
      "solve",
      "Solve a job in this process. Exit 0 converged, 1 not converged (outputs written all the "
      "same), 2 bad input. Ctrl-C stops the solve and writes what it has.");
  solve_cmd->add_option("job", args.job_file, "the job, JSON (see api/openapi.yaml: Job)")
      ->required();
  solve_cmd->add_option("-o,--output", args.output, "write the result JSON here");
  solve_cmd->add_option("--plots", args.plots,
                        "write SVG figures here (joint angles, velocities, torques, powers, "
                        "ground force, base motion, snapshots)");
  solve_cmd->add_flag("-q,--quiet", args.quiet, "no progress line");
  solve_cmd
      ->add_option("--threads", args.threads,
                   "threads of the solve, instead of the job's solver.threads: 2 integrates the "
                   "flight phase and the support phase's last third beside the rest of the "
                   "support phase (the same result, sooner on a free core)")
      ->check(CLI::Range(1, 2));

  CLI::App* check_cmd = app.add_subcommand("check", "Validate a job without solving it");
  std::string check_file;
  check_cmd->add_option("job", check_file, "the job, JSON")->required();

  clients::ServerAccess server;
  std::string token_file;
  app.add_option("--server", server.url, "gaitoptd's URL (submit, status, wait, ...)")
      ->envname("GAITOPT_SERVER")
      ->capture_default_str();
  app.add_option("--token-file", token_file, "file whose first line is gaitoptd's bearer token")
      ->envname("GAITOPT_TOKEN_FILE");

  std::string job_id, idempotency_key, output, status_filter;
  bool raw_json = false, csv = false;
  double timeout = 0.0;
  int limit = 20;
  CLI::App* submit_cmd = app.add_subcommand("submit", "Submit a job to gaitoptd; prints its id");
  submit_cmd->add_option("job", args.job_file, "the job, JSON")->required();
  submit_cmd->add_option("--idempotency-key", idempotency_key,
                         "a retried submission with the same key returns the same job");
  CLI::App* status_cmd = app.add_subcommand("status", "A job's status and live progress");
  status_cmd->add_option("id", job_id, "job id")->required();
  status_cmd->add_flag("--json", raw_json, "print the job resource as JSON");
  CLI::App* wait_cmd = app.add_subcommand(
      "wait",
      "Wait for a job with a progress bar. Exit 0 succeeded, 1 failed or cancelled, "
      "3 timed out");
  wait_cmd->add_option("id", job_id, "job id")->required();
  wait_cmd->add_option("--timeout", timeout, "give up after this long [s]; 0: never")
      ->check(CLI::NonNegativeNumber);
  wait_cmd->add_flag("-q,--quiet", args.quiet, "no progress bar");
  CLI::App* result_cmd = app.add_subcommand("result", "A finished job's result JSON");
  result_cmd->add_option("id", job_id, "job id")->required();
  result_cmd->add_option("-o,--output", output, "write it here (default: stdout)");
  result_cmd->add_flag("--csv", csv, "the trajectory as CSV instead");
  CLI::App* cancel_cmd = app.add_subcommand(
      "cancel", "Cancel a job: a queued one at once, a running one within about a second");
  cancel_cmd->add_option("id", job_id, "job id")->required();
  CLI::App* list_cmd = app.add_subcommand("list", "Jobs, newest first");
  list_cmd->add_option("--status", status_filter, "only jobs with this status")
      ->check(CLI::IsMember({"queued", "running", "succeeded", "failed", "cancelled"}));
  list_cmd->add_option("--limit", limit, "at most this many")->check(CLI::Range(1, 100));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kBadInput;
  }
  if (*solve_cmd) return solve(args);
  if (*check_cmd) return check(check_file, args.models_dir);
  try {
    if (!token_file.empty()) server.token = api::readTokenFile(token_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gaitopt: %s\n", e.what());
    return kBadInput;
  }
  if (*submit_cmd) return clients::submitJob(server, args.job_file, idempotency_key);
  if (*status_cmd) return clients::showStatus(server, job_id, raw_json);
  if (*wait_cmd) return clients::waitForJob(server, job_id, timeout, args.quiet);
  if (*result_cmd) return clients::fetchResult(server, job_id, output, csv);
  if (*cancel_cmd) return clients::cancelJob(server, job_id);
  if (*list_cmd) return clients::listJobs(server, status_filter, limit);
  return kBadInput;
}
