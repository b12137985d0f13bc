#include "core/problem/gait_problem.hpp"

#include "core/model/model_error.hpp"

namespace gaitopt {

GaitProblem makeGaitProblem(std::shared_ptr<const Model> model, const std::string& stance,
                            const std::string& landing,
                            const std::vector<std::pair<std::string, std::string>>& mirror,
                            double stride, double period) {
  if (model->base != FloatingBase::kPlanar) {
    throw ProblemError("model.base", "the running problem needs a planar floating base");
  }
  if (!(stride > 0.0)) throw ProblemError("gait.stride", "stride must be positive [m]");
  if (!(period > 0.0)) throw ProblemError("gait.period", "period must be positive [s]");
  GaitProblem p;
  p.stance = model->requireContactIndex(stance);
  p.landing = model->requireContactIndex(landing);
  if (p.stance == p.landing) {
    throw ProblemError("contacts", "the stance and landing feet must be different contacts");
  }
  const int na = model->n_actuated;
  p.mirror.assign(na, -1);
  for (const auto& [left, right] : mirror) {
    const int l = model->requireCoordinateIndex(left);
    const int r = model->requireCoordinateIndex(right);
    if (l >= na || r >= na) {
      throw ProblemError("mirror", "mirror map entry '" + left + "' <-> '" + right +
                                       "' is not a pair of actuated joints");
    }
    if (l == r || p.mirror[l] >= 0 || p.mirror[r] >= 0) {
      throw ProblemError("mirror",
                         "mirror map is not one-to-one: '" + left + "' <-> '" + right + "'");
    }
    p.mirror[l] = r;
    p.mirror[r] = l;
  }
  for (int i = 0; i < na; ++i) {
    if (p.mirror[i] < 0) p.mirror[i] = i;  // body joints: I_b of eq. 11
  }
  p.stride = stride;
  p.period = period;
  p.ns = model->n_support();
  p.nq = model->nq;
  p.nz = 2 * p.ns + 2 * p.nq + 1;
  p.model = std::move(model);
  return p;
}

}  // namespace gaitopt
