#include "api/step_figures.hpp"

#include <algorithm>
#include <functional>

#include "api/step_drawings.hpp"
#include "api/svg_plot.hpp"

namespace gaitopt::api {
namespace {

// A panel's joints: a left/right pair, or one joint alone.
struct JointGroup {
  std::string name;
  int left = -1;
  int right = -1;  // -1 for a joint alone (then in `left`)
};

std::vector<JointGroup> jointGroups(
    const Model& model, const std::vector<std::pair<std::string, std::string>>& mirror) {
  std::vector<JointGroup> groups;
  std::vector<bool> done(model.n_actuated, false);
  for (int j = 0; j < model.n_actuated; ++j) {
    if (done[j]) continue;
    JointGroup g;
    g.left = j;
    g.name = model.coordinate_names[j];
    for (const auto& [l, r] : mirror) {
      const std::string& name = model.coordinate_names[j];
      if (name != l && name != r) continue;
      g.left = model.coordinateIndex(l);
      g.right = model.coordinateIndex(r);
      g.name = pairName(l, r);
    }
    done[g.left] = true;
    if (g.right >= 0) done[g.right] = true;
    groups.push_back(g);
  }
  return groups;
}

bool prismatic(const Model& model, int coordinate) {
  return model.bodies[model.body_of_coordinate[coordinate]].joint_type == JointType::kPrismatic;
}

Figure timeFigure(const std::string& title, const StepResult& step) {
  Figure f;
  f.title = title;
  f.x_label = "t [s]   (0: just after landing, T: just before the next landing)";
  f.x_min = 0.0;
  f.x_max = step.period;
  return f;
}

void markPhases(Panel& p, const StepResult& step) {
  p.vertical_lines = {step.takeoff_time};
  p.bands = {{step.takeoff_time, step.period}};
  p.band_label = "flight";
}

// One figure of a per-joint quantity, a panel per joint group.
Figure jointFigure(const std::string& title, const std::string& quantity,
                   const std::string& revolute_unit, const std::string& prismatic_unit,
                   const Model& model, const StepResult& step,
                   const std::vector<JointGroup>& groups,
                   const std::function<double(const StepSample&, int)>& value) {
  Figure f = timeFigure(title, step);
  for (const JointGroup& g : groups) {
    Panel p;
    p.title = g.name;
    p.y_label = quantity + " [" + (prismatic(model, g.left) ? prismatic_unit : revolute_unit) + "]";
    auto series = [&](int j, const char* color, bool dashed) {
      Series s;
      s.label = model.coordinate_names[j];
      s.color = color;
      s.dashed = dashed;
      for (const StepSample& sample : step.samples) {
        s.x.push_back(sample.t);
        s.y.push_back(value(sample, j));
      }
      return s;
    };
    if (g.right >= 0) {
      p.series.push_back(series(g.right, kRightColor, false));
      p.series.push_back(series(g.left, kLeftColor, true));
    } else {
      p.series.push_back(series(g.left, kBodyColor, false));
    }
    markPhases(p, step);
    f.panels.push_back(p);
  }
  return f;
}

Figure groundForceFigure(const std::string& title, const Model& model, const StepResult& step) {
  Figure f = timeFigure(title, step);
  const char* axes = "xyz";
  for (int r = 0; r < model.contact_dim(); ++r) {
    const int axis = model.contactAxis(r);
    Panel p;
    p.title = std::string("ground force on the stance foot, ") +
              (axis == 2 ? "normal fz" : std::string("tangential f") + axes[axis]);
    p.y_label = "force [N]";
    Series s;
    s.label = std::string("f") + axes[axis];
    s.color = kBodyColor;
    for (const StepSample& sample : step.samples) {
      if (sample.phase != StepPhase::kSupport || sample.grf.size() != model.contact_dim()) continue;
      s.x.push_back(sample.t);
      s.y.push_back(sample.grf(r));
    }
    p.series.push_back(s);
    markPhases(p, step);
    f.panels.push_back(p);
  }
  return f;
}

Figure baseFigure(const std::string& title, const Model& model, const StepResult& step) {
  Figure f = timeFigure(title, step);
  for (int i = model.n_actuated; i < model.nq; ++i) {
    const std::string& name = model.coordinate_names[i];
    const bool angle = i < model.n_actuated + model.n_orientation;
    Panel p;
    p.title = name;
    p.y_label = angle ? "angle [rad]" : "position [m]";
    Series s;
    s.label = name;
    s.color = kBodyColor;
    for (const StepSample& sample : step.samples) {
      s.x.push_back(sample.t);
      s.y.push_back(sample.q(i));
    }
    p.series.push_back(s);
    markPhases(p, step);
    f.panels.push_back(p);
  }
  f.panel_height = 150;
  return f;
}

}  // namespace

std::string pairName(const std::string& left, const std::string& right) {
  auto strip = [](std::string s) {
    for (const char* prefix : {"left_", "right_", "l_", "r_", "Left", "Right", "L_", "R_"}) {
      if (s.rfind(prefix, 0) == 0) return s.substr(std::string(prefix).size());
    }
    for (const char* suffix : {"_left", "_right", "_l", "_r", "_L", "_R"}) {
      const std::string x = suffix;
      if (s.size() > x.size() && s.compare(s.size() - x.size(), x.size(), x) == 0)
        return s.substr(0, s.size() - x.size());
    }
    return s;
  };
  const std::string a = strip(left), b = strip(right);
  return a == b && a != left ? a : left + " / " + right;
}

std::vector<StepFigure> stepFigures(const GaitProblem& problem, const StepResult& step,
                                    const std::vector<std::pair<std::string, std::string>>& mirror,
                                    const std::string& title) {
  const Model& model = *problem.model;
  const std::vector<JointGroup> groups = jointGroups(model, mirror);
  std::vector<StepFigure> out;
  out.push_back(
      {"joint_angles.svg",
       renderSvg(jointFigure("Joint angles: " + title, "angle", "rad", "m", model, step, groups,
                             [](const StepSample& s, int j) { return s.q(j); }))});
  out.push_back(
      {"joint_velocities.svg",
       renderSvg(jointFigure("Joint velocities: " + title, "velocity", "rad/s", "m/s", model, step,
                             groups, [](const StepSample& s, int j) { return s.qd(j); }))});
  out.push_back(
      {"joint_torques.svg",
       renderSvg(jointFigure("Joint torques: " + title, "torque", "N m", "N", model, step, groups,
                             [](const StepSample& s, int j) { return s.tau(j); }))});
  out.push_back(
      {"joint_powers.svg",
       renderSvg(jointFigure("Joint powers: " + title, "power", "W", "W", model, step, groups,
                             [](const StepSample& s, int j) { return s.power(j); }))});
  out.push_back(
      {"ground_force.svg", renderSvg(groundForceFigure("Ground force: " + title, model, step))});
  out.push_back({"base_motion.svg", renderSvg(baseFigure("Base motion: " + title, model, step))});
  out.push_back({"snapshots.svg", snapshotsSvg("Snapshots: " + title, problem, step, 0)});
  if (model.base == FloatingBase::kFree) {
    out.push_back({"snapshots_front.svg",
                   snapshotsSvg("Snapshots from the front: " + title, problem, step, 1)});
    out.push_back({"footprints.svg", footprintsSvg("Footprints: " + title, problem, step)});
  }
  return out;
}

}  // namespace gaitopt::api
