// gaitopt-listen: subscribes to gaitoptd's trajectories (and, with --events, its job events)
// and prints one line per sample; --out DIR writes each trajectory as DIR/JOB_ID.json, the
// same JSON as GET /v1/jobs/{id}/result. Transports as api/dds/dds_settings.hpp: loopback
// unless FASTRTPS_DEFAULT_PROFILES_FILE names a profiles file.
//
// Prints "gaitopt-listen: matched N publisher(s)" once a publisher is matched (scripts wait
// for it). Exit codes: 0 done (or Ctrl-C), 2 bad arguments or DDS cannot start, 3 --timeout
// passed before the samples asked for (--once, --count) arrived.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include "clients/trajectory_subscription.hpp"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop = true; }

void writeAtomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  std::ofstream out(tmp, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + tmp.string());
  std::filesystem::rename(tmp, path);
}

}  // namespace

int main(int argc, char** argv) {
  gaitopt::api::DdsSettings settings;
  std::string out_dir;
  bool once = false, events = false;
  int count = 0;
  double timeout = 0.0;
  CLI::App app{"gaitopt-listen: prints the gait trajectories gaitoptd publishes on DDS"};
  gaitopt::clients::addDdsOptions(app, settings);
  app.add_option("--depth", settings.depth, "history kept (KEEP_LAST), as the publisher's")
      ->envname("GAITOPT_DDS_DEPTH")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--out", out_dir, "write each trajectory's result JSON to DIR/JOB_ID.json");
  app.add_flag("--once", once, "exit after one trajectory");
  app.add_option("--count", count, "exit after this many trajectories")->check(CLI::PositiveNumber);
  app.add_option("--timeout", timeout,
                 "exit with code 3 if the trajectories asked for have not arrived after this "
                 "long [s] (with neither --once nor --count: if none arrived)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--events", events, "also print the job events (status changes)");
  CLI11_PARSE(app, argc, argv);
  if (once) count = 1;

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  try {
    if (!out_dir.empty()) std::filesystem::create_directories(out_dir);
    gaitopt::clients::TrajectorySubscription sub(settings, events, "gaitopt-listen");
    std::printf("gaitopt-listen: subscribed to %s on domain %d\n",
                gaitopt::api::trajectoryTopic(settings).c_str(), settings.domain_id);
    std::fflush(stdout);
    const auto start = std::chrono::steady_clock::now();
    int received = 0, matched = 0;
    // With --events, the trajectories counted by --once / --count wait for their jobs'
    // "succeeded" events (a second topic, so they may come a little later), for up to 2 s.
    std::set<std::string> awaiting_event;
    std::optional<std::chrono::steady_clock::time_point> done_at;
    while (!g_stop) {
      const int now_matched = sub.matchedPublishers();
      if (now_matched != matched) {
        matched = now_matched;
        std::printf("gaitopt-listen: matched %d publisher(s)\n", matched);
        std::fflush(stdout);
      }
      while (auto e = sub.nextEvent()) {
        if (e->status() == gaitopt::SUCCEEDED) awaiting_event.erase(e->job_id());
        std::printf("event %s %s seq %llu%s%s\n", e->job_id().c_str(),
                    gaitopt::clients::statusName(e->status()),
                    static_cast<unsigned long long>(e->seq()), e->reason().empty() ? "" : " ",
                    e->reason().c_str());
        std::fflush(stdout);
      }
      if (done_at) {
        if (awaiting_event.empty() ||
            std::chrono::steady_clock::now() - *done_at > std::chrono::seconds(2))
          break;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      if (auto t = sub.nextTrajectory(0.1)) {
        ++received;
        if (events) awaiting_event.insert(t->job_id());
        std::printf(
            "trajectory %s %s S %.4g m T %.4g s alpha %.4f E %.6g J P %.6g W samples %zu "
            "joints %zu\n",
            t->job_id().c_str(), t->model_name().c_str(), t->stride(), t->period(),
            t->support_ratio(), t->metrics().energy_J(), t->metrics().mean_power_W(),
            t->samples().size(), t->actuated_joint_names().size());
        std::fflush(stdout);
        if (!out_dir.empty())
          writeAtomically(std::filesystem::path(out_dir) / (t->job_id() + ".json"),
                          t->result_json());
        if (count > 0 && received >= count) done_at = std::chrono::steady_clock::now();
      }
      const double waited =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const bool waiting_for_more = count > 0 ? received < count : received == 0;
      if (timeout > 0.0 && waited > timeout && waiting_for_more) {
        std::fprintf(stderr, "gaitopt-listen: %d trajectory(ies) after %.0f s, wanted %d\n",
                     received, timeout, count > 0 ? count : 1);
        return 3;
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gaitopt-listen: %s\n", e.what());
    return 2;
  }
  return 0;
}
