// gaitopt-play: the controller-side example. Takes the latest trajectory gaitoptd published on
// DDS and streams joint set-points (positions, velocities of the actuated joints) at a fixed
// rate for a number of steps, swapping the legs at every step boundary
// (clients/trajectory_player.hpp). Writes CSV: "t,step,stance,<joint>...,<joint>.velocity..."
// to stdout or --out. Paced in real time unless --no-pacing.
//
// Exit codes: 0 done, 2 bad arguments or DDS cannot start, 3 no trajectory within --timeout.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <thread>

#include "clients/trajectory_player.hpp"
#include "clients/trajectory_subscription.hpp"

int main(int argc, char** argv) {
  gaitopt::api::DdsSettings settings;
  double rate = 1000.0, timeout = 30.0, settle = 0.5;
  int steps = 4;
  std::string out;
  bool no_pacing = false;
  CLI::App app{"gaitopt-play: streams joint set-points from the latest published gait"};
  gaitopt::clients::addDdsOptions(app, settings);
  app.add_option("--rate", rate, "set-points per second [Hz]")
      ->check(CLI::Range(1.0, 100000.0))
      ->capture_default_str();
  app.add_option("--steps", steps, "steps to play")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--out", out, "write the set-points here (default: stdout)");
  app.add_option("--timeout", timeout, "wait this long for a trajectory [s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--settle", settle,
                 "after the first trajectory, take later ones arriving within this long [s] "
                 "(the publisher's history), and play the newest")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--no-pacing", no_pacing, "write as fast as possible instead of in real time");
  CLI11_PARSE(app, argc, argv);

  try {
    gaitopt::clients::TrajectorySubscription sub(settings, false, "gaitopt-play");
    auto latest = sub.nextTrajectory(timeout);
    if (!latest) {
      std::fprintf(stderr, "gaitopt-play: no trajectory within %.0f s\n", timeout);
      return 3;
    }
    while (auto newer = sub.nextTrajectory(settle)) latest = std::move(newer);
    const gaitopt::clients::TrajectoryPlayer player(*latest);
    std::fprintf(stderr, "gaitopt-play: job %s (%s), %d steps of %.3f s at %.0f Hz\n",
                 latest->job_id().c_str(), latest->model_name().c_str(), steps, player.period(),
                 rate);

    std::ofstream file;
    if (!out.empty()) {
      file.open(out, std::ios::binary);
      if (!file) throw std::runtime_error("cannot write " + out);
    }
    std::ostream& os = out.empty() ? std::cout : file;
    os << "t,step,stance";
    for (const auto& j : player.joints()) os << ',' << j;
    for (const auto& j : player.joints()) os << ',' << j << ".velocity";
    os << '\n';
    const long long n = static_cast<long long>(std::llround(steps * player.period() * rate));
    const auto start = std::chrono::steady_clock::now();
    char buf[32];
    gaitopt::clients::SetPoint sp;
    for (long long k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / rate;
      if (!no_pacing) std::this_thread::sleep_until(start + std::chrono::duration<double>(t));
      player.at(t, sp);
      std::snprintf(buf, sizeof(buf), "%.6f", t);
      os << buf << ',' << sp.step << ',' << sp.stance;
      for (double v : sp.position) {
        std::snprintf(buf, sizeof(buf), ",%.9g", v);
        os << buf;
      }
      for (double v : sp.velocity) {
        std::snprintf(buf, sizeof(buf), ",%.9g", v);
        os << buf;
      }
      os << '\n';
    }
    os.flush();
    if (!os) throw std::runtime_error("writing the set-points failed");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gaitopt-play: %s\n", e.what());
    return 2;
  }
  return 0;
}
