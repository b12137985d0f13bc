// For the DDS tests: publishes one large trajectory through gaitoptd's own publisher
// (server/dds_publisher): 10,000 samples of a 12-joint robot (18 coordinates), a synthetic
// result JSON of the layout of api/result_json.hpp, which it also writes to OUT_JSON. Then
// keeps the writer (and its TRANSIENT_LOCAL history) alive until stdin closes, so that a
// subscriber started afterwards receives it.
// Usage: publish_large_trajectory DOMAIN PREFIX OUT_JSON
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "server/dds_publisher.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: publish_large_trajectory DOMAIN PREFIX OUT_JSON\n");
    return 2;
  }
  constexpr int kSamples = 10000, kJoints = 12, kCoordinates = kJoints + 6;
  using nlohmann::json;
  json r;
  std::vector<std::string> coordinates, actuated;
  for (int j = 0; j < kJoints; ++j) actuated.push_back("joint_" + std::to_string(j));
  coordinates = actuated;
  for (const char* b : {"base_yaw", "base_pitch", "base_roll", "base_x", "base_y", "base_z"})
    coordinates.push_back(b);
  json mirror = json::array();
  for (int j = 0; j < kJoints / 2; ++j) {
    mirror.push_back({actuated[j], actuated[j + kJoints / 2]});
    mirror.push_back({actuated[j + kJoints / 2], actuated[j]});
  }
  r["model"] = {{"name", "large_test_robot"},    {"base", "free"},       {"base_link", "pelvis"},
                {"coordinates", coordinates},    {"actuated", actuated}, {"mirror", mirror},
                {"mirror_negate", json::array()}};
  r["gait"] = {{"stride", 0.5},
               {"period", 0.5},
               {"support_ratio", 0.6},
               {"stance", "left"},
               {"lateral_offset", -0.2}};
  json t = json::array(), phase = json::array(), q = json::array(), qd = json::array(),
       qdd = json::array(), tau = json::array(), power = json::array(), grf = json::array();
  for (int k = 0; k < kSamples; ++k) {
    const double time = 0.5 * k / (kSamples - 1);
    t.push_back(time);
    const bool support = time < 0.3;
    phase.push_back(support ? "support" : "flight");
    std::vector<double> a(kCoordinates), b(kCoordinates), c(kCoordinates), e(kJoints), f(kJoints);
    for (int j = 0; j < kCoordinates; ++j) {
      a[j] = std::sin(0.1 * j + 12.566 * time) / 3.0;  // not short decimals: all 17 digits
      b[j] = std::cos(0.1 * j + 12.566 * time) * 4.1887;
      c[j] = -a[j] * 157.91;
    }
    for (int j = 0; j < kJoints; ++j) {
      e[j] = 40.0 * std::cos(0.3 * j + 6.283 * time);
      f[j] = e[j] * b[j];
    }
    q.push_back(a);
    qd.push_back(b);
    qdd.push_back(c);
    tau.push_back(e);
    power.push_back(f);
    grf.push_back(support ? json{10.0 * time, -2.0 * time, 588.6} : json(nullptr));
  }
  r["trajectory"] = {{"t", t},     {"phase", phase}, {"q", q},         {"qd", qd},
                     {"qdd", qdd}, {"tau", tau},     {"power", power}, {"grf", grf}};
  r["impact"] = {{"pre_qd", std::vector<double>(kCoordinates, 1.0)},
                 {"post_qd", std::vector<double>(kCoordinates, 0.5)},
                 {"impulse", {-3.0, 0.5, 40.0}},
                 {"energy_loss_J", 12.5}};
  json joints = json::array();
  for (const auto& name : actuated)
    joints.push_back({{"joint", name},
                      {"peak_velocity", 4.2},
                      {"peak_torque", 40.0},
                      {"peak_power_positive", 170.0},
                      {"peak_power_negative", -170.0},
                      {"mean_power", 1.0}});
  r["metrics"] = {{"energy_J", 12.5},      {"mean_power_W", 25.0}, {"cost_of_transport", 0.04},
                  {"impact_loss_J", 12.5}, {"abs_work_J", 80.0},   {"joints", joints}};
  const std::string text = r.dump();
  {
    std::ofstream out(argv[3], std::ios::binary);
    out << text;
    if (!out) {
      std::fprintf(stderr, "cannot write %s\n", argv[3]);
      return 2;
    }
  }
  gaitopt::api::DdsSettings settings;
  settings.domain_id = std::atoi(argv[1]);
  settings.topic_prefix = argv[2];
  gaitopt::server::ServerMetrics metrics;
  gaitopt::server::DdsPublisher publisher(settings, metrics);
  if (!publisher.enabled()) {
    std::fprintf(stderr, "DDS: %s\n", publisher.error().c_str());
    return 1;
  }
  publisher.succeeded("jlarge0000000000", text);
  std::printf("published %zu bytes of result JSON\n", text.size());
  std::fflush(stdout);
  std::string line;
  while (std::getline(std::cin, line)) {
  }
  return 0;
}
