#include "api/step_figures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <sstream>

#include "api/gait_job.hpp"
#include "api/svg_plot.hpp"

namespace gaitopt::api {
namespace {

// A made-up step (not a solution) over T = 0.5 s, take-off at 0.3 s, 61 samples: the
// figures' structure only; `fill` sets each sample's q, qd, qdd, tau, power and ground force.
StepResult madeUpStep(const std::function<void(StepSample&)>& fill) {
  StepResult step;
  step.stride = step.period = 0.5;
  step.support_ratio = 0.6;
  step.takeoff_time = 0.3;
  for (int k = 0; k <= 60; ++k) {
    StepSample s;
    s.t = k <= 30 ? 0.01 * k : 0.01 * (k - 1);
    s.phase = k <= 30 ? StepPhase::kSupport : StepPhase::kFlight;
    fill(s);
    step.samples.push_back(s);
  }
  return step;
}

TEST(SvgPlot, NiceTicksCoverTheRangeInRoundSteps) {
  const std::vector<double> time = niceTicks(0.0, 0.5, 10);
  ASSERT_EQ(time.size(), 11u);
  for (std::size_t i = 0; i < time.size(); ++i) EXPECT_NEAR(time[i], 0.05 * i, 1e-15);
  const std::vector<double> t = niceTicks(-699.0, 1265.0, 5);
  EXPECT_LE(t.front(), -699.0);
  EXPECT_GE(t.back(), 1265.0);
  EXPECT_EQ(t[1] - t[0], 500.0);
  EXPECT_EQ(niceTicks(2.0, 2.0).size(), 5u);  // a flat curve still gets an axis
  EXPECT_EQ(tickLabel(0.25, 0.05), "0.25");
  EXPECT_EQ(tickLabel(-100.0, 50.0), "-100");
  EXPECT_EQ(tickLabel(1e-17, 0.1), "0.0");
}

TEST(SvgPlot, JointPairsAreNamedWithoutTheirSide) {
  EXPECT_EQ(pairName("left_hip", "right_hip"), "hip");
  EXPECT_EQ(pairName("knee_l", "knee_r"), "knee");
  EXPECT_EQ(pairName("a", "b"), "a / b");
  EXPECT_EQ(escapeXml("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
}

// A made-up step of the five-link runner (not a solution): the figures' structure only.
TEST(StepFigures, EveryFigureIsAWellFormedSvgWithOnePanelPerJointPair) {
  const api::ModelCatalog catalog = api::ModelCatalog::load(GAITOPT_MODELS_DIR);
  const api::GaitJob job = api::parseJob(
      R"({"model": {"bundled": "five_link_runner"}, "gait": {"stride": 0.5, "period": 0.5}})",
      catalog);
  const GaitProblem& problem = job.problem;
  const Model& model = *problem.model;
  const StepResult step = madeUpStep([&](StepSample& s) {
    const double w = 2.0 * M_PI * s.t / 0.5;
    s.q = Eigen::VectorXd::Zero(model.nq);
    s.q << -0.4 * std::cos(w), 0.3 + 0.2 * std::sin(w), 0.4 * std::cos(w), 0.6 - 0.2 * std::sin(w),
        0.05, -0.25 + s.t, 0.58;
    s.qd = Eigen::VectorXd::Constant(model.nq, std::sin(w));
    s.qdd = Eigen::VectorXd::Zero(model.nq);
    s.tau = Eigen::VectorXd::Constant(model.n_actuated, 40.0 * std::cos(w));
    s.power = s.tau.cwiseProduct(s.qd.head(model.n_actuated));
    if (s.phase == StepPhase::kSupport) s.grf = (Eigen::VectorXd(2) << 50.0, 600.0).finished();
  });
  const auto figures = stepFigures(problem, step, job.model.mirror, "test");
  ASSERT_EQ(figures.size(), 7u);
  for (const StepFigure& f : figures) {
    SCOPED_TRACE(f.file);
    EXPECT_EQ(f.svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
    EXPECT_EQ(f.svg.substr(f.svg.size() - 7), "</svg>\n");
    EXPECT_EQ(f.svg.find("nan"), std::string::npos);
    EXPECT_EQ(f.svg.find("inf"), std::string::npos);
  }
  auto count = [](const std::string& s, const std::string& what) {
    int n = 0;
    for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
    return n;
  };
  // Angles: a hip and a knee panel, each with the right leg solid and the left leg dashed.
  const std::string& angles = figures[0].svg;
  EXPECT_EQ(figures[0].file, "joint_angles.svg");
  EXPECT_EQ(count(angles, "<polyline"), 4);
  EXPECT_NE(angles.find(">hip</text>"), std::string::npos);
  EXPECT_NE(angles.find(">knee</text>"), std::string::npos);
  EXPECT_NE(angles.find("angle [rad]"), std::string::npos);
  EXPECT_NE(angles.find(">right_hip</text>"), std::string::npos);
  EXPECT_NE(angles.find(">take-off</text>"), std::string::npos);
  EXPECT_NE(figures[3].svg.find("power [W]"), std::string::npos);
  EXPECT_NE(figures[2].svg.find("torque [N m]"), std::string::npos);
  // Snapshots: five links per frame, nine frames in each of the two rows.
  const std::string& snapshots = figures[6].svg;
  EXPECT_EQ(figures[6].file, "snapshots.svg");
  EXPECT_GE(count(snapshots, "<line"), 2 * 9 * 5);
  EXPECT_NE(snapshots.find("t = 0.250 s"), std::string::npos);
  for (const StepFigure& f : figures) EXPECT_GT(f.svg.size(), 1000u) << f.file;
}

// On a free base: fx, fy, fz panels, the six base coordinates, and the front view and the
// footprints besides the side view.
TEST(StepFigures, AFreeBaseStepAlsoGetsTheFrontViewAndTheFootprints) {
  const api::ModelCatalog catalog = api::ModelCatalog::load(GAITOPT_MODELS_DIR);
  const api::GaitJob job = api::parseJob(
      R"({"model": {"bundled": "biped12"}, "gait": {"stride": 0.5, "period": 0.5}})", catalog);
  const GaitProblem& problem = job.problem;
  const Model& model = *problem.model;
  const StepResult step = madeUpStep([&](StepSample& s) {
    s.q = Eigen::VectorXd::Zero(model.nq);
    s.q(model.coordinateIndex("base_x")) = -0.45 + s.t;  // from a stride behind
    s.q(model.coordinateIndex("base_y")) = -0.1;
    s.q(model.coordinateIndex("base_z")) = 0.8;
    s.qd = s.qdd = Eigen::VectorXd::Zero(model.nq);
    s.tau = s.power = Eigen::VectorXd::Zero(model.n_actuated);
    if (s.phase == StepPhase::kSupport)
      s.grf = (Eigen::VectorXd(3) << 20.0, -5.0, 600.0).finished();
  });
  const auto figures = stepFigures(problem, step, job.model.mirror, "3d");
  ASSERT_EQ(figures.size(), 9u);
  EXPECT_EQ(figures[7].file, "snapshots_front.svg");
  EXPECT_EQ(figures[8].file, "footprints.svg");
  EXPECT_NE(figures[7].svg.find("front view (y-z"), std::string::npos);
  EXPECT_NE(figures[8].svg.find("next landing (2 S, 0)"), std::string::npos);
  {
    // The base and both feet over two steps: six paths, each one polyline, every point inside
    // the picture (the swing foot starts a stride behind the stance foot).
    const std::string& svg = figures[8].svg;
    const double width = std::stod(svg.substr(svg.find("width=\"") + 7));
    const double height = std::stod(svg.substr(svg.find("height=\"") + 8));
    int paths = 0;
    for (std::size_t at = svg.find("<polyline points=\""); at != std::string::npos;
         at = svg.find("<polyline points=\"", at + 1)) {
      ++paths;
      std::istringstream points(svg.substr(at + 18, svg.find('"', at + 18) - at - 18));
      double x = 0.0, y = 0.0;
      char comma = 0;
      while (points >> x >> comma >> y) {
        EXPECT_GE(x, 0.0);
        EXPECT_LE(x, width);
        EXPECT_GE(y, 0.0);
        EXPECT_LE(y, height);
      }
    }
    EXPECT_EQ(paths, 6);
  }
  EXPECT_NE(figures[4].svg.find("tangential fy"), std::string::npos);
  EXPECT_NE(figures[5].svg.find(">base_roll</text>"), std::string::npos);
  // Six joint pairs: hip_yaw ... ankle_roll, one panel each.
  EXPECT_NE(figures[0].svg.find(">hip_roll</text>"), std::string::npos);
  EXPECT_NE(figures[0].svg.find(">ankle_roll</text>"), std::string::npos);
  for (const StepFigure& f : figures) {
    SCOPED_TRACE(f.file);
    EXPECT_EQ(f.svg.find("nan"), std::string::npos);
    EXPECT_EQ(f.svg.substr(f.svg.size() - 7), "</svg>\n");
  }
}

}  // namespace
}  // namespace gaitopt::api
