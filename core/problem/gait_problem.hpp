// The reference's periodic running step as data (section 3): the robot, its feet, the mirror
// matrix K of eq. 11, the stride S and the step period T, and the layout of the Bolza state
// z = (x_s, xd_s, x_f, xd_f, alpha) of eq. 17 on the reflected time tau in [0, 1] (eq. 12).
//
// tau = 0 is the landing: the support phase runs forward from just after it (t = 0), the
// flight phase backward from just before the next one (t = T); both meet at take-off (tau = 1,
// t = alpha T). The support foot ("stance") is at the world origin; the other foot
// ("landing") touches down at (S, L, 0) at t = T (planar: (S, 0)), L the lateral offset.
//
// Left/right symmetry: the next step starts from the reflection of this step's end through
// the world x-z plane, relabelled so that the landing foot becomes the stance foot at the
// origin. On the coordinates (Reflect, eq. 11 and 22-25 in 3D):
//   joints      theta_i -> s_i theta_K(i), K the mirror map, s_i = -1 for mirror_negate joints;
//   orientation base_yaw -> -base_yaw, base_roll -> -base_roll, base_pitch unchanged;
//   position    base_x -> base_x - S, base_y -> -(base_y - L), base_z unchanged;
// velocities the same without the shifts. On a planar base only the joints change (s = +1
// unless negated) and base_x shifts by -S. Periodicity: Reflect(q(T)) = q(0) and
// Reflect(post-impact qd) = qd(0).
//
// makeGaitProblem owns every rule a step must obey (positive stride and period, two feet on
// two legs, a mirror map that swaps the legs joint by joint and is a reflection of the model's
// dynamics, a plausible lateral offset); what breaks one is a ProblemError naming the item
// (core/problem/problem_error.hpp) or, for a contact name the model does not have, a
// ModelError.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/model/model.hpp"
#include "core/problem/problem_error.hpp"

namespace gaitopt {

// What a job says of its step, by name.
struct GaitSpec {
  // The plausible ranges of a step: S in (0, kMaxStride], T in [kMinPeriod, kMaxPeriod].
  static constexpr double kMaxStride = 10.0;  // [m]
  static constexpr double kMinPeriod = 0.01;  // [s]
  static constexpr double kMaxPeriod = 10.0;  // [s]

  std::string stance;   // contact name of the support foot
  std::string landing;  // contact name of the foot that lands at the stride
  // The left/right mirror map K (eq. 11) as pairs of actuated joints; joints in no pair map to
  // themselves. A pair may be given twice, also reversed (a result lists both directions).
  std::vector<std::pair<std::string, std::string>> mirror;
  // Actuated joints whose sign flips under the reflection, after the swap (joints whose axis is
  // mirrored in neither side's URDF, e.g. both hip-roll axes along +x); both joints of a pair.
  std::vector<std::string> mirror_negate;
  double stride = 0.0;  // S [m]
  double period = 0.0;  // T [s]
  // Free base: y of the landing point [m]; empty: the lateral distance of the landing foot
  // from the stance foot with every coordinate zero. A planar base has none.
  std::optional<double> lateral_offset;
};

struct GaitProblem {
  std::shared_ptr<const Model> model;
  int stance = 0;   // contact index of the support foot
  int landing = 1;  // contact index of the foot that lands at the stride
  // Reflect's linear part: coordinate i of the reflection is reflection_sign[i] times
  // coordinate mirror[i] for the joints (K of eq. 11, an involution), coordinate i itself for
  // the base's.
  std::vector<int> mirror;              // (N)
  std::vector<double> reflection_sign;  // (nq): -1 for negated joints, base_yaw, base_roll, base_y
  double stride = 0.0;                  // S [m]
  double period = 0.0;                  // T [s]
  double lateral_offset = 0.0;          // L [m]: the landing point is (S, L, 0); 0 planar

  // Layout of z (eq. 17): offsets and sizes.
  int ns = 0;  // support coordinates n_support = N + 1 (planar), N + 3 (free)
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

// The phases an evaluation covers. On the reflected time the support and flight states do not
// interact inside tau in (0, 1): they meet only at its ends (the landing state, the take-off
// continuity), so each phase's share of the Bolza problem can be integrated alone.
enum class Phases { kSupport = 1, kFlight = 2, kBoth = 3 };
constexpr bool covers(Phases set, Phases phase) {
  return (static_cast<int>(set) & static_cast<int>(phase)) != 0;
}

// The problem of `spec` on `model` (a planar or free floating base). Throws ProblemError
// naming the item, or ModelError (kUnknownContact) for a contact name the model lacks.
GaitProblem makeGaitProblem(std::shared_ptr<const Model> model, const GaitSpec& spec);

// The linear part of Reflect on the first `rows` coordinates (ns: support, nq: all), applied
// to the rows of `in` (a vector or matrix with >= rows rows): out.row(i) = sign_i in.row(j_i).
template <typename In, typename Out>
void reflectRows(const GaitProblem& problem, int rows, const In& in, Out&& out);

// Reflect(q) (nq) with the shifts, and the linear part on velocities.
Eigen::VectorXd reflectCoordinates(const GaitProblem& problem, const Eigen::VectorXd& q);
Eigen::VectorXd reflectVelocities(const GaitProblem& problem, const Eigen::VectorXd& qd);

// The actuated joints on the path from the base link to a contact's body, base first: the
// contact's leg.
std::vector<int> legJoints(const Model& model, int contact);

template <typename In, typename Out>
void reflectRows(const GaitProblem& problem, int rows, const In& in, Out&& out) {
  const int na = static_cast<int>(problem.mirror.size());
  for (int i = 0; i < rows; ++i)
    out.row(i) = problem.reflection_sign[i] * in.row(i < na ? problem.mirror[i] : i);
}

}  // namespace gaitopt
