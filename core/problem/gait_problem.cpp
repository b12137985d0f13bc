#include "core/problem/gait_problem.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/crba.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/rnea.hpp"
#include "core/dynamics/workspace.hpp"
#include "core/model/model_error.hpp"

namespace gaitopt {
namespace {

// K of eq. 11 from the named pairs: (N) with mirror[i] the joint i maps to.
std::vector<int> mirrorMap(const Model& model, const GaitSpec& spec) {
  const int na = model.n_actuated;
  std::vector<int> map(na, -1);
  std::vector<int> pair_of(na, -1);  // the pair that set map[i]
  for (int i = 0; i < static_cast<int>(spec.mirror.size()); ++i) {
    const std::string* names[2] = {&spec.mirror[i].first, &spec.mirror[i].second};
    int index[2];
    for (int k = 0; k < 2; ++k) {
      index[k] = model.coordinateIndex(*names[k]);
      if (index[k] < 0)
        throw ProblemError(ProblemField::kMirror, "unknown joint '" + *names[k] + "'", i, k);
      if (index[k] >= na)
        throw ProblemError(ProblemField::kMirror, "'" + *names[k] + "' is not an actuated joint", i,
                           k);
    }
    const int l = index[0], r = index[1];
    if (l == r)
      throw ProblemError(ProblemField::kMirror,
                         "maps '" + *names[0] + "' to itself (joints in no pair already do)", i);
    if (map[l] == r && map[r] == l) continue;  // the same pair again, or reversed
    for (const int j : {l, r}) {
      if (map[j] >= 0)
        throw ProblemError(ProblemField::kMirror, "not a one-to-one map of the actuated joints: '" +
                                                      model.coordinate_names[j] + "' is in pairs " +
                                                      std::to_string(pair_of[j]) + " and " +
                                                      std::to_string(i));
    }
    map[l] = r, map[r] = l;
    pair_of[l] = pair_of[r] = i;
  }
  for (int i = 0; i < na; ++i) {
    if (map[i] < 0) map[i] = i;  // body joints: I_b of eq. 11
  }
  return map;
}

// The two feet on two legs, and K swapping those legs joint by joint from the base down.
void checkLegs(const Model& model, int stance, int landing, const std::vector<int>& map) {
  const std::string& a = model.contacts[stance].name;
  const std::string& b = model.contacts[landing].name;
  const std::vector<int> leg_a = legJoints(model, stance);
  const std::vector<int> leg_b = legJoints(model, landing);
  // One foot's leg a part of the other's: both feet on one chain from the base.
  auto prefix = [](const std::vector<int>& x, const std::vector<int>& y) {
    return x.size() <= y.size() && std::equal(x.begin(), x.end(), y.begin());
  };
  if (prefix(leg_a, leg_b) || prefix(leg_b, leg_a))
    throw ProblemError(ProblemField::kContacts, "the feet '" + a + "' and '" + b +
                                                    "' must be on two legs, not on one chain "
                                                    "of joints from the base");
  if (leg_a.size() != leg_b.size())
    throw ProblemError(ProblemField::kContacts,
                       "the leg of '" + a + "' has " + std::to_string(leg_a.size()) +
                           " actuated joints and the leg of '" + b + "' " +
                           std::to_string(leg_b.size()) + ": no mirror map can swap them");
  for (std::size_t k = 0; k < leg_a.size(); ++k) {
    if (map[leg_a[k]] == leg_b[k]) continue;
    const std::string& l = model.coordinate_names[leg_a[k]];
    const std::string& r = model.coordinate_names[leg_b[k]];
    if (map[leg_a[k]] == leg_a[k])
      throw ProblemError(ProblemField::kMirror, "not a mirror of the legs: '" + l + "' (leg of '" +
                                                    a + "') is in no pair; it must map to '" + r +
                                                    "'");
    throw ProblemError(ProblemField::kMirror,
                       "not a mirror of the legs: '" + l + "' (joint " + std::to_string(k + 1) +
                           " of the leg of '" + a + "') must map to '" + r + "' (joint " +
                           std::to_string(k + 1) + " of the leg of '" + b + "'), not '" +
                           model.coordinate_names[map[leg_a[k]]] + "'");
  }
}

// Reflect's signs (nq): the negated joints, then the base's.
std::vector<double> reflectionSigns(const Model& model, const GaitSpec& spec,
                                    const std::vector<int>& map) {
  const int na = model.n_actuated;
  std::vector<double> sign(model.nq, 1.0);
  for (int i = 0; i < static_cast<int>(spec.mirror_negate.size()); ++i) {
    const std::string& name = spec.mirror_negate[i];
    const int j = model.coordinateIndex(name);
    if (j < 0) throw ProblemError(ProblemField::kMirrorNegate, "unknown joint '" + name + "'", i);
    if (j >= na)
      throw ProblemError(ProblemField::kMirrorNegate, "'" + name + "' is not an actuated joint", i);
    if (sign[j] < 0.0)
      throw ProblemError(ProblemField::kMirrorNegate, "'" + name + "' is named twice", i);
    sign[j] = -1.0;
  }
  for (int j = 0; j < na; ++j) {
    if (sign[j] != sign[map[j]])
      throw ProblemError(ProblemField::kMirrorNegate,
                         "'" + model.coordinate_names[sign[j] < 0.0 ? j : map[j]] +
                             "' is negated but its mirror joint '" +
                             model.coordinate_names[sign[j] < 0.0 ? map[j] : j] +
                             "' is not: a reflection negates both joints of a pair or neither");
  }
  // Through the world x-z plane: yaw and roll change sign, pitch does not; y does.
  for (const char* name : {"base_yaw", "base_roll", "base_y"}) {
    const int j = model.coordinateIndex(name);
    if (j >= 0) sign[j] = -1.0;
  }
  return sign;
}

// The depth of the stance foot below the base at zero coordinates [m]: the leg's length.
double legLength(const Model& model, Workspace& ws, int stance) {
  forwardKinematics(model, ws, Eigen::VectorXd::Zero(model.nq));
  return std::abs(contactPosition(model, ws.tree, stance).z());
}

// L: the job's, checked, or the zero pose's lateral distance between the feet.
double lateralOffset(const GaitProblem& p, const GaitSpec& spec, Workspace& ws) {
  const Model& model = *p.model;
  if (model.base == FloatingBase::kPlanar) {
    if (spec.lateral_offset)
      throw ProblemError(ProblemField::kLateralOffset,
                         "applies to a free base only (a planar step has no lateral motion)");
    return 0.0;
  }
  forwardKinematics(model, ws, Eigen::VectorXd::Zero(model.nq));
  const double natural = contactPosition(model, ws.tree, p.landing).y() -
                         contactPosition(model, ws.tree, p.stance).y();
  if (!spec.lateral_offset) return natural;
  const double L = *spec.lateral_offset;
  const double leg = legLength(model, ws, p.stance);
  char bound[160];
  std::snprintf(bound, sizeof(bound),
                "must be finite and within the leg's length of the stance foot (|L| <= %.3g m)",
                leg);
  if (!std::isfinite(L) || std::abs(L) > leg)
    throw ProblemError(ProblemField::kLateralOffset, bound);
  if (L * natural < 0.0)
    throw ProblemError(ProblemField::kLateralOffset,
                       "puts the landing foot on the stance foot's side of the other leg (legs "
                       "crossed): its sign must be that of the feet's lateral distance, " +
                           std::to_string(natural) + " m");
  return L;
}

// Reflect is a symmetry of the model: at reflected configurations the feet are each other's
// mirror images and the equations of motion are the reflected ones. Checked at two fixed
// generic configurations, to 1e-3 of each quantity's scale (URDFs from CAD are symmetric
// to a few digits, a wrong pair or a missing negation is off by the whole quantity).
void checkReflection(const GaitProblem& p, Workspace& ws) {
  const Model& model = *p.model;
  const int nq = model.nq;
  const double leg = std::max(legLength(model, ws, p.stance), 1e-3);
  Eigen::VectorXd q(nq), qd(nq), rq(nq), rqd(nq);
  for (int trial = 0; trial < 2; ++trial) {
    for (int i = 0; i < nq; ++i) {
      q(i) = 0.4 * std::sin(2.3 * i + 1.1 + trial);  // generic, away from pitch = +-pi/2
      qd(i) = std::cos(1.3 * i + 0.2 + trial);
    }
    reflectRows(p, nq, q, rq);
    reflectRows(p, nq, qd, rqd);
    // Feet: the stance foot at the reflection of the landing foot and back (y negated).
    forwardKinematics(model, ws, q);
    Eigen::Vector3d feet[2] = {contactPosition(model, ws.tree, p.stance),
                               contactPosition(model, ws.tree, p.landing)};
    forwardKinematics(model, ws, rq);
    const Eigen::Vector3d reflected[2] = {contactPosition(model, ws.tree, p.landing),
                                          contactPosition(model, ws.tree, p.stance)};
    double foot_error = 0.0;
    for (int k = 0; k < 2; ++k) {
      feet[k].y() = model.base == FloatingBase::kFree ? -feet[k].y() : feet[k].y();
      foot_error = std::max(foot_error, (feet[k] - reflected[k]).norm());
    }
    // Dynamics: H(Pq) = P H(q) P^T and b(Pq, P qd) = P b(q, qd).
    const Eigen::MatrixXd H = crba(model, ws, q);
    Eigen::MatrixXd PH(nq, nq), PHP(nq, nq);
    reflectRows(p, nq, H, PH);
    reflectRows(p, nq, PH.transpose(), PHP);
    const Eigen::VectorXd b = nonLinearEffects(model, ws, q, qd);
    Eigen::VectorXd Pb(nq);
    reflectRows(p, nq, b, Pb);
    const double H_error = (crba(model, ws, rq) - PHP).cwiseAbs().maxCoeff() /
                           std::max(1e-12, H.cwiseAbs().maxCoeff());
    const double b_error = (nonLinearEffects(model, ws, rq, rqd) - Pb).cwiseAbs().maxCoeff() /
                           std::max(1e-12, b.cwiseAbs().maxCoeff());
    if (foot_error > 1e-3 * leg || H_error > 1e-3 || b_error > 1e-3) {
      char what[200];
      std::snprintf(what, sizeof(what),
                    "is not a reflection of the model: at a reflected configuration the feet "
                    "are %.3g m from each other's mirror images and the inertia matrix and bias "
                    "differ by %.2g and %.2g of their size",
                    foot_error, H_error, b_error);
      throw ProblemError(ProblemField::kMirror,
                         std::string(what) +
                             " (pair each joint with its mirror joint; joints "
                             "whose axes both URDF sides give alike belong in "
                             "mirror_negate)");
    }
  }
}

}  // namespace

std::vector<int> legJoints(const Model& model, int contact) {
  std::vector<int> joints;
  for (int b = model.contacts[contact].body; b >= 0; b = model.bodies[b].parent) {
    if (model.bodies[b].actuated) joints.push_back(model.bodies[b].coordinate);
  }
  std::reverse(joints.begin(), joints.end());
  return joints;
}

GaitProblem makeGaitProblem(std::shared_ptr<const Model> model, const GaitSpec& spec) {
  // Beyond these plausible ranges (api/openapi.yaml) a step is a typing error, not a gait.
  if (!(spec.stride > 0.0 && spec.stride <= GaitSpec::kMaxStride))
    throw ProblemError(ProblemField::kStride, "must be in (0, 10] [m]");
  if (!(spec.period >= GaitSpec::kMinPeriod && spec.period <= GaitSpec::kMaxPeriod))
    throw ProblemError(ProblemField::kPeriod, "must be in [0.01, 10] [s]");
  GaitProblem p;
  p.stance = model->requireContactIndex(spec.stance);
  p.landing = model->requireContactIndex(spec.landing);
  if (p.stance == p.landing) {
    throw ProblemError(ProblemField::kContacts,
                       "the stance and landing feet must be different contacts");
  }
  p.mirror = mirrorMap(*model, spec);
  checkLegs(*model, p.stance, p.landing, p.mirror);
  p.reflection_sign = reflectionSigns(*model, spec, p.mirror);
  p.stride = spec.stride;
  p.period = spec.period;
  p.ns = model->n_support();
  p.nq = model->nq;
  p.nz = 2 * p.ns + 2 * p.nq + 1;
  p.model = std::move(model);
  Workspace ws(*p.model);
  p.lateral_offset = lateralOffset(p, spec, ws);
  checkReflection(p, ws);
  return p;
}

Eigen::VectorXd reflectVelocities(const GaitProblem& p, const Eigen::VectorXd& qd) {
  Eigen::VectorXd out(p.nq);
  reflectRows(p, p.nq, qd, out);
  return out;
}

Eigen::VectorXd reflectCoordinates(const GaitProblem& p, const Eigen::VectorXd& q) {
  Eigen::VectorXd out = reflectVelocities(p, q);
  const Model& model = *p.model;
  // The landing point (S, L, 0) becomes the origin: x - S, and -(y - L) = -y + L.
  out(model.coordinateIndex("base_x")) -= p.stride;
  if (const int y = model.coordinateIndex("base_y"); y >= 0) out(y) += p.lateral_offset;
  return out;
}

}  // namespace gaitopt
