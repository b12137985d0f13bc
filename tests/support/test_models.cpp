#include "tests/support/test_models.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/model/urdf_parser.hpp"

namespace gaitopt::testing {

std::string readModelFile(const std::string& file_name) {
  const std::string path = std::string(GAITOPT_MODELS_DIR) + "/" + file_name;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {
ModelOptions withFeet(FloatingBase base, const std::string& left, const std::string& right,
                      const Eigen::Vector3d& point) {
  ModelOptions options;
  options.base = base;
  options.contacts = {{"left_foot", left, point}, {"right_foot", right, point}};
  return options;
}
}  // namespace

std::shared_ptr<const Model> fiveLinkRunner() {
  static const auto model =
      parseUrdf(readModelFile("five_link_runner.urdf"),
                withFeet(FloatingBase::kPlanar, "left_shin", "right_shin", {0.0, 0.0, -0.3}));
  return model;
}

std::shared_ptr<const Model> biped12() {
  static const auto model =
      parseUrdf(readModelFile("biped12.urdf"),
                withFeet(FloatingBase::kFree, "left_foot", "right_foot", {0.0, 0.0, -0.05}));
  return model;
}

GaitProblem fiveLinkRunningProblem() {
  return makeGaitProblem(fiveLinkRunner(), fiveLinkRunningSpec());
}

GaitProblem biped12RunningProblem() {
  GaitSpec spec = fiveLinkRunningSpec();
  spec.mirror.clear();
  for (const char* joint :
       {"hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"})
    spec.mirror.emplace_back(std::string("left_") + joint, std::string("right_") + joint);
  return makeGaitProblem(biped12(), spec);
}

Eigen::VectorXd runningTestPoint(const GaitProblem& p) {
  Eigen::VectorXd z0p = Eigen::VectorXd::Zero(p.nz0());
  if (p.model->base == FloatingBase::kFree) {
    // Every joint a little off zero, the base tilted, moving forward, sideways and down.
    const int na = p.model->n_actuated;
    for (int j = 0; j < na; ++j) {
      z0p(j) = 0.25 * std::sin(1.3 * j + 0.5);
      z0p(p.ns + j) = 0.8 * std::sin(0.7 * j + 0.2);
    }
    z0p.segment(na, 3) << 0.05, 0.1, -0.05;                       // yaw, pitch, roll
    z0p.segment(p.ns + na, 6) << 0.1, 0.2, -0.1, 1.0, 0.1, -0.5;  // their rates, velocity
    z0p(p.nz0() - 1) = 0.4;
    return z0p;
  }
  z0p.head(p.ns) << 0.3, 0.3, -0.3, 0.3, 0.05;  // left hip, left knee, right hip, right knee, pitch
  z0p.segment(p.ns, p.nq) << -1.0, 0.5, 1.0, -0.5, 0.1, 1.0, -0.5;  // joint, pitch, base rates
  z0p(p.nz0() - 1) = 0.4;                                           // alpha
  return z0p;
}

Eigen::VectorXd randomVector(int n, double scale, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

Eigen::VectorXd constraintRows(const Model& model, const Eigen::Vector3d& w) {
  Eigen::VectorXd r(model.contact_dim());
  for (int i = 0; i < model.contact_dim(); ++i) r(i) = w(model.contactAxis(i));
  return r;
}

Eigen::VectorXd randomCoordinates(const Model& model, std::mt19937& rng) {
  Eigen::VectorXd x = randomVector(model.nq, 0.6, rng);
  x.tail(model.n_position) = randomVector(model.n_position, 1.0, rng);
  return x;
}

Eigen::VectorXd randomVelocities(const Model& model, std::mt19937& rng) {
  return randomVector(model.nq, 2.0, rng);
}

}  // namespace gaitopt::testing
