#include "api/step_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>

#include "api/svg_plot.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/workspace.hpp"

namespace gaitopt::api {
namespace {

const char* kRightColor = "#c0392b";  // right leg: solid, as in the reference
const char* kLeftColor = "#1f5fa8";   // left leg: dashed
const char* kBodyColor = "#222222";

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

Figure groundForceFigure(const std::string& title, const StepResult& step) {
  Figure f = timeFigure(title, step);
  const char* names[] = {"tangential fx", "normal fz"};
  for (int r = 0; r < 2; ++r) {
    Panel p;
    p.title = std::string("ground force on the stance foot, ") + names[r];
    p.y_label = "force [N]";
    Series s;
    s.label = r == 0 ? "fx" : "fz";
    s.color = kBodyColor;
    for (const StepSample& sample : step.samples) {
      if (sample.phase != StepPhase::kSupport || sample.grf.size() < 2) continue;
      s.x.push_back(sample.t);
      s.y.push_back(sample.grf(sample.grf.size() == 3 ? 2 * r : r));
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

// The segments of the stick figure at q, in world x-z [m], with the leg each belongs to.
struct Segment {
  Eigen::Vector2d a, b;
  int side;  // 0 left, 1 right, 2 neither
};

struct StickFigure {
  std::vector<Segment> segments;
  std::vector<Eigen::Vector2d> joints;
  Eigen::Vector2d feet[2];
  double min_x = 0, max_x = 0, max_z = 0;
};

class StickFigureBuilder {
 public:
  explicit StickFigureBuilder(const Model& model) : model_(model), ws_(model) {
    const int nb = static_cast<int>(model.bodies.size());
    side_.assign(nb, 2);
    for (int side = 0; side < 2 && side < static_cast<int>(model.contacts.size()); ++side) {
      for (int b = model.contacts[side].body; b >= 0; b = model.bodies[b].parent) {
        if (model.bodies[b].link_name == model.base_link) break;
        side_[b] = side;
      }
    }
  }

  StickFigure at(const Eigen::VectorXd& q) {
    forwardKinematics(model_, ws_, q);
    StickFigure f;
    auto world = [&](int b, const Eigen::Vector3d& p) {
      const auto& M = ws_.tree.worldMbody[b];
      const Eigen::Vector3d w = M.R * p + M.p;
      return Eigen::Vector2d(w.x(), w.z());
    };
    const int nb = static_cast<int>(model_.bodies.size());
    for (int b = 0; b < nb; ++b) {
      const Body& body = model_.bodies[b];
      if (!real(b)) continue;
      const Eigen::Vector2d o = world(b, Eigen::Vector3d::Zero());
      f.joints.push_back(o);
      bool drawn = false;
      auto add = [&](const Eigen::Vector2d& end, int side) {
        f.segments.push_back({o, end, side});
        drawn = drawn || (end - o).norm() > 1e-3;
      };
      for (int c = 0; c < nb; ++c) {
        if (model_.bodies[c].parent == b && real(c))
          add(world(c, Eigen::Vector3d::Zero()), side_[b]);
      }
      for (const ContactPoint& cp : model_.contacts) {
        if (cp.body == b) add(world(b, cp.point_B), side_[b]);
      }
      // A body that reaches nowhere (a torso with both hips at its origin): a rod through its
      // centre of mass, twice as long.
      const Eigen::Vector3d com = body.inertia_B.com();
      if (!drawn && com.norm() > 1e-3) add(world(b, 2.0 * com), side_[b]);
    }
    for (int side = 0; side < 2 && side < static_cast<int>(model_.contacts.size()); ++side)
      f.feet[side] = world(model_.contacts[side].body, model_.contacts[side].point_B);
    f.min_x = f.max_x = f.joints.empty() ? 0.0 : f.joints[0].x();
    for (const Segment& s : f.segments) {
      for (const Eigen::Vector2d& p : {s.a, s.b}) {
        f.min_x = std::min(f.min_x, p.x());
        f.max_x = std::max(f.max_x, p.x());
        f.max_z = std::max(f.max_z, p.y());
      }
    }
    return f;
  }

 private:
  bool real(int b) const {
    return model_.bodies[b].actuated || model_.bodies[b].link_name == model_.base_link;
  }
  const Model& model_;
  Workspace ws_;
  std::vector<int> side_;
};

void drawStick(Canvas& c, const StickFigure& f, double dx, double dz, double opacity) {
  const char* colors[] = {kLeftColor, kRightColor, kBodyColor};
  for (const Segment& s : f.segments) {
    c.line(s.a.x() + dx, s.a.y() + dz, s.b.x() + dx, s.b.y() + dz, colors[s.side], 3.0, s.side == 0,
           opacity);
  }
  for (const Eigen::Vector2d& j : f.joints)
    c.circle(j.x() + dx, j.y() + dz, 2.5, kBodyColor, opacity);
}

std::string snapshotsSvg(const std::string& title, const GaitProblem& problem,
                         const StepResult& step) {
  const Model& model = *problem.model;
  StickFigureBuilder builder(model);
  // Frames evenly spread in time, the take-off instant among them.
  const int frames = 9;
  std::vector<const StepSample*> picked;
  for (int k = 0; k < frames; ++k) {
    const double t = step.period * k / (frames - 1);
    const StepSample* best = &step.samples.front();
    for (const StepSample& s : step.samples)
      if (std::abs(s.t - t) < std::abs(best->t - t)) best = &s;
    if (picked.empty() || picked.back() != best) picked.push_back(best);
  }
  std::vector<StickFigure> figs;
  for (const StepSample* s : picked) figs.push_back(builder.at(s->q));

  // Row 1: the true positions superimposed. Row 2: the same frames moved apart.
  const double gap = 0.12;
  std::vector<double> shift(figs.size(), 0.0);
  for (std::size_t k = 1; k < figs.size(); ++k)
    shift[k] = std::max(shift[k - 1], figs[k - 1].max_x + shift[k - 1] + gap - figs[k].min_x);
  double height = 0.0, x0 = 0.0, x1 = problem.stride;
  for (std::size_t k = 0; k < figs.size(); ++k) {
    height = std::max(height, figs[k].max_z);
    x0 = std::min(x0, figs[k].min_x);
    x1 = std::max(x1, figs[k].max_x + shift[k]);
  }
  const double row = height + 0.45;  // the second row's ground is this far below the first's
  const double scale = std::clamp(900.0 / (x1 - x0 + 0.4), 80.0, 220.0);
  Canvas c(x0 - 0.2, x1 + 0.2, -row - 0.2, height + 0.35, scale, 20);

  c.text(0.5 * (x0 + x1), height + 0.3, title, 16, "middle");
  c.text(x0 - 0.15, height + 0.12, "true positions, superimposed (darker: later)", 12, "start");
  c.text(x0 - 0.15, height - row + 0.12,
         "the same frames moved apart (right leg solid red, left leg dashed blue)", 12, "start");
  for (double z : {0.0, -row}) {
    c.line(x0 - 0.2, z, x1 + 0.2, z, "#777777", 1.5);
  }
  // Row 1.
  for (std::size_t k = 0; k < figs.size(); ++k) {
    const double opacity =
        0.25 + 0.75 * static_cast<double>(k) / std::max<std::size_t>(1, figs.size() - 1);
    drawStick(c, figs[k], 0.0, 0.0, opacity);
  }
  c.circle(0.0, 0.0, 4, "#000000");
  c.text(0.0, 0.0, "stance foot", 10, "middle", 14);
  c.circle(problem.stride, 0.0, 4, "#000000");
  c.text(problem.stride, 0.0, "landing at S", 10, "middle", 14);
  // Row 2.
  for (std::size_t k = 0; k < figs.size(); ++k) {
    drawStick(c, figs[k], shift[k], -row, 1.0);
    char label[64];
    std::snprintf(label, sizeof(label), "t = %.3f s", picked[k]->t);
    const double mid = 0.5 * (figs[k].min_x + figs[k].max_x) + shift[k];
    c.text(mid, -row, label, 10, "middle", 14);
    c.text(mid, -row, picked[k]->phase == StepPhase::kSupport ? "support" : "flight", 10, "middle",
           26);
  }
  return c.svg();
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
  out.push_back({"ground_force.svg", renderSvg(groundForceFigure("Ground force: " + title, step))});
  out.push_back({"base_motion.svg", renderSvg(baseFigure("Base motion: " + title, model, step))});
  out.push_back({"snapshots.svg", snapshotsSvg("Snapshots: " + title, problem, step)});
  return out;
}

}  // namespace gaitopt::api
