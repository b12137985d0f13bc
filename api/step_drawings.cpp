#include "api/step_drawings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "api/svg_plot.hpp"
#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/workspace.hpp"

namespace gaitopt::api {
namespace {

// The segments of the stick figure at q projected on a vertical world plane, x-z (the side
// view) or y-z (the front view, seen from the front: +y to the left) [m], with the leg each
// belongs to.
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

  // horizontal: 0 for x (side view), 1 for y (front view, drawn with -y to the right).
  StickFigure at(const Eigen::VectorXd& q, int horizontal = 0) {
    forwardKinematics(model_, ws_, q);
    StickFigure f;
    auto world = [&](int b, const Eigen::Vector3d& p) {
      const auto& M = ws_.tree.worldMbody[b];
      const Eigen::Vector3d w = M.R * p + M.p;
      return Eigen::Vector2d(horizontal == 0 ? w.x() : -w.y(), w.z());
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

// The frames of the snapshots: nine instants evenly spread over the step, take-off among them.
std::vector<const StepSample*> snapshotFrames(const StepResult& step) {
  const int frames = 9;
  std::vector<const StepSample*> picked;
  for (int k = 0; k < frames; ++k) {
    const double t = step.period * k / (frames - 1);
    const StepSample* best = &step.samples.front();
    for (const StepSample& s : step.samples)
      if (std::abs(s.t - t) < std::abs(best->t - t)) best = &s;
    if (picked.empty() || picked.back() != best) picked.push_back(best);
  }
  return picked;
}

}  // namespace

// The stick figures from the side (horizontal 0: x-z, the reference's Fig. 7) or from the
// front (1: y-z), in two rows: superimposed, then moved apart.
std::string snapshotsSvg(const std::string& title, const GaitProblem& problem,
                         const StepResult& step, int horizontal) {
  const Model& model = *problem.model;
  StickFigureBuilder builder(model);
  const std::vector<const StepSample*> picked = snapshotFrames(step);
  std::vector<StickFigure> figs;
  for (const StepSample* s : picked) figs.push_back(builder.at(s->q, horizontal));

  // Row 1: the true positions superimposed. Row 2: the same frames moved apart.
  const double gap = 0.12;
  std::vector<double> shift(figs.size(), 0.0);
  for (std::size_t k = 1; k < figs.size(); ++k)
    shift[k] = std::max(shift[k - 1], figs[k - 1].max_x + shift[k - 1] + gap - figs[k].min_x);
  // Where the feet touch the ground in this view: the stance foot at the origin, the landing
  // point at (S, L).
  const double landing = horizontal == 0 ? problem.stride : -problem.lateral_offset;
  double height = 0.0, x0 = std::min(0.0, landing), x1 = std::max(0.0, landing);
  for (std::size_t k = 0; k < figs.size(); ++k) {
    height = std::max(height, figs[k].max_z);
    x0 = std::min(x0, figs[k].min_x);
    x1 = std::max(x1, figs[k].max_x + shift[k]);
  }
  const double row = height + 0.45;  // the second row's ground is this far below the first's
  const double scale = std::clamp(900.0 / (x1 - x0 + 0.4), 80.0, 220.0);
  Canvas c(x0 - 0.2, x1 + 0.2, -row - 0.2, height + 0.35, scale, 20);

  c.text(0.5 * (x0 + x1), height + 0.3, title, 16, "middle");
  c.text(x0 - 0.15, height + 0.12,
         std::string(horizontal == 0 ? "side view (x-z)" : "front view (y-z, +y to the left)") +
             ": true positions, superimposed (darker: later)",
         12, "start");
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
  c.circle(landing, 0.0, 4, "#000000");
  c.text(landing, 0.0, horizontal == 0 ? "landing at S" : "landing at L", 10, "middle", 26);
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

// The footprints and paths from above (x forward to the right, y up the page) over two steps:
// this step (the stance foot at the origin, the landing at (S, L)) and the next, its
// reflection about the landing point, whose foot lands back on y = 0 at 2 S.
std::string footprintsSvg(const std::string& title, const GaitProblem& problem,
                          const StepResult& step) {
  const Model& model = *problem.model;
  Workspace ws(model);
  const double S = problem.stride, L = problem.lateral_offset;
  // World (x, y) of the base origin and of each foot at every sample, for both steps.
  struct Path {
    std::vector<double> x, y;
  };
  Path base[2], feet[2][2];
  double x0 = 0.0, x1 = 2.0 * S, y0 = std::min(0.0, L), y1 = std::max(0.0, L);
  int base_body = 0;
  while (model.bodies[base_body].link_name != model.base_link) ++base_body;
  for (const StepSample& s : step.samples) {
    forwardKinematics(model, ws, s.q);
    const Eigen::Vector3d b = ws.tree.worldMbody[base_body].p;
    Eigen::Vector3d f[2];
    for (int side = 0; side < 2; ++side) f[side] = contactPosition(model, ws.tree, side);
    for (int k = 0; k < 2; ++k) {
      // Step 2: x + S, y reflected about the landing point (y -> L - y), the legs swapped.
      auto place = [&](const Eigen::Vector3d& w, Path& path) {
        path.x.push_back(k == 0 ? w.x() : w.x() + S);
        path.y.push_back(k == 0 ? w.y() : L - w.y());
        x0 = std::min(x0, path.x.back());
        x1 = std::max(x1, path.x.back());
        y0 = std::min(y0, path.y.back());
        y1 = std::max(y1, path.y.back());
      };
      place(b, base[k]);
      for (int side = 0; side < 2; ++side) place(f[side], feet[k][k == 0 ? side : 1 - side]);
    }
  }
  x0 -= 0.1;
  x1 += 0.1;
  const double scale = std::clamp(900.0 / (x1 - x0), 80.0, 400.0);
  Canvas c(x0, x1, y0 - 0.25, y1 + 0.3, scale, 20);
  c.text(0.5 * (x0 + x1), y1 + 0.25, title, 16, "middle");
  c.text(x0 + 0.05, y1 + 0.12,
         "from above: base path (black), feet (left dashed blue, right solid red); two steps", 12,
         "start");
  const char* colors[] = {kLeftColor, kRightColor};
  for (int k = 0; k < 2; ++k) {
    const double opacity = k == 0 ? 1.0 : 0.5;
    c.polyline(base[k].x, base[k].y, kBodyColor, 2.0, false, opacity);
    for (int side = 0; side < 2; ++side)
      c.polyline(feet[k][side].x, feet[k][side].y, colors[side], 1.5, side == 0, opacity);
  }
  const std::pair<double, double> prints[] = {{0.0, 0.0}, {S, L}, {2.0 * S, 0.0}};
  const char* labels[] = {"stance foot", "landing (S, L)", "next landing (2 S, 0)"};
  for (int i = 0; i < 3; ++i) {
    c.circle(prints[i].first, prints[i].second, 6, "#000000");
    c.text(prints[i].first, prints[i].second, labels[i], 10, "middle", 18);
  }
  return c.svg();
}

}  // namespace gaitopt::api
