#include "core/problem/gait_problem.hpp"

#include <algorithm>
#include <cmath>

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
  if (model->base != FloatingBase::kPlanar) {
    throw ProblemError(ProblemField::kBase, "the running problem needs a planar floating base");
  }
  if (!(spec.stride > 0.0) || !std::isfinite(spec.stride))
    throw ProblemError(ProblemField::kStride, "must be > 0 [m]");
  if (!(spec.period > 0.0) || !std::isfinite(spec.period))
    throw ProblemError(ProblemField::kPeriod, "must be > 0 [s]");
  GaitProblem p;
  p.stance = model->requireContactIndex(spec.stance);
  p.landing = model->requireContactIndex(spec.landing);
  if (p.stance == p.landing) {
    throw ProblemError(ProblemField::kContacts,
                       "the stance and landing feet must be different contacts");
  }
  p.mirror = mirrorMap(*model, spec);
  checkLegs(*model, p.stance, p.landing, p.mirror);
  p.stride = spec.stride;
  p.period = spec.period;
  p.ns = model->n_support();
  p.nq = model->nq;
  p.nz = 2 * p.ns + 2 * p.nq + 1;
  p.model = std::move(model);
  return p;
}

}  // namespace gaitopt
