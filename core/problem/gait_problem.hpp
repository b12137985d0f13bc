// The reference's periodic running step as data (section 3): the robot, its feet, the mirror
// matrix K of eq. 11, the stride S and the step period T, and the layout of the Bolza state
// z = (x_s, xd_s, x_f, xd_f, alpha) of eq. 17 on the reflected time tau in [0, 1] (eq. 12).
//
// tau = 0 is the landing: the support phase runs forward from just after it (t = 0), the
// flight phase backward from just before the next one (t = T); both meet at take-off (tau = 1,
// t = alpha T). The support foot ("stance") is at the world origin; the other foot
// ("landing") touches down at (S, 0) at t = T, after which the labels swap by K.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/model/model.hpp"

namespace gaitopt {

// A gait problem that cannot be built, with the field it is about (stride, period, mirror...).
class ProblemError : public std::invalid_argument {
 public:
  ProblemError(std::string field, const std::string& message)
      : std::invalid_argument(message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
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

// Builds the problem for a model on a planar base with contacts `stance` and `landing`, the
// mirror map given as (left joint, right joint) pairs of actuated joints (joints in no pair
// map to themselves, eq. 11), stride S > 0 [m] and period T > 0 [s]. Throws ProblemError
// naming the field (and ModelError for unknown joint or contact names).
GaitProblem makeGaitProblem(std::shared_ptr<const Model> model, const std::string& stance,
                            const std::string& landing,
                            const std::vector<std::pair<std::string, std::string>>& mirror,
                            double stride, double period);

}  // namespace gaitopt
