// The reference's periodic running step as data (section 3): the robot, its feet, the mirror
// matrix K of eq. 11, the stride S and the step period T, and the layout of the Bolza state
// z = (x_s, xd_s, x_f, xd_f, alpha) of eq. 17 on the reflected time tau in [0, 1] (eq. 12).
//
// tau = 0 is the landing: the support phase runs forward from just after it (t = 0), the
// flight phase backward from just before the next one (t = T); both meet at take-off (tau = 1,
// t = alpha T). The support foot ("stance") is at the world origin; the other foot
// ("landing") touches down at (S, 0) at t = T, after which the labels swap by K.
//
// makeGaitProblem owns every rule a step must obey (positive stride and period, two feet on
// two legs, a mirror map that swaps the legs joint by joint); what breaks one is a
// ProblemError naming the item (core/problem/problem_error.hpp) or, for a contact name the
// model does not have, a ModelError.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/model/model.hpp"
#include "core/problem/problem_error.hpp"

namespace gaitopt {

// What a job says of its step, by name.
struct GaitSpec {
  std::string stance;   // contact name of the support foot
  std::string landing;  // contact name of the foot that lands at the stride
  // The left/right mirror map K (eq. 11) as pairs of actuated joints; joints in no pair map to
  // themselves. A pair may be given twice, also reversed (a result lists both directions).
  std::vector<std::pair<std::string, std::string>> mirror;
  double stride = 0.0;  // S [m]
  double period = 0.0;  // T [s]
};

struct GaitProblem {
  std::shared_ptr<const Model> model;
  int stance = 0;           // contact index of the support foot
  int landing = 1;          // contact index of the foot that lands at the stride
  std::vector<int> mirror;  // (N): (K theta)_i = theta_mirror[i], an involution
  double stride = 0.0;      // S [m]
  double period = 0.0;      // T [s]

  // Layout of z (eq. 17): offsets and sizes.
  int ns = 0;  // support coordinates n_support = N + 1 (planar)
  int nq = 0;  // flight coordinates
  int nz = 0;  // 2 ns + 2 nq + 1
  int xs() const { return 0; }
  int xsd() const { return ns; }
  int xf() const { return 2 * ns; }
  int xfd() const { return 2 * ns + nq; }
  int alpha() const { return 2 * ns + 2 * nq; }
  // Independent initial state z0' = (theta_s(0), phi_s(0), xd_f(0), alpha): ns + nq + 1.
  int nz0() const { return ns + nq + 1; }
  int nv() const { return 2 * model->n_actuated; }  // controls v = (n_s, n_f) (eq. 17)
};

// The problem of `spec` on `model` (a planar floating base). Throws ProblemError
// naming the item, or ModelError (kUnknownContact) for a contact name the model lacks.
GaitProblem makeGaitProblem(std::shared_ptr<const Model> model, const GaitSpec& spec);

// The actuated joints on the path from the base link to a contact's body, base first: the
// contact's leg.
std::vector<int> legJoints(const Model& model, int contact);

}  // namespace gaitopt
