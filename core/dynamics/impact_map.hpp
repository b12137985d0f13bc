// Impact map (eq. 26-29): a perfectly inelastic landing of a contact point. The landing point
// stops at once; the velocity jumps by H^-1 Jc^T F with F the impulse of the ground.
#pragma once

#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// Post-impact velocity, impulse and their exact derivatives; sized once from the model.
struct ImpactMap {
  explicit ImpactMap(const Model& model);
  Eigen::VectorXd xd_post;      // (nq)
  Eigen::VectorXd impulse;      // of the ground on the landing foot (contact_dim), world axes [N s]
  Eigen::MatrixXd dxdpost_dx;   // d xd_post / d x       (nq x nq)
  Eigen::MatrixXd dxdpost_dxd;  // d xd_post / d xd_pre  (nq x nq), the matrix of eq. 29
  Eigen::MatrixXd dimpulse_dx;  // (contact_dim x nq)
  Eigen::MatrixXd dimpulse_dxd;  // (contact_dim x nq)
};

// xd_post = (I - H^-1 Jc^T (Jc H^-1 Jc^T)^-1 Jc) xd_pre at coordinates x, landing on `contact`.
// Returns false on a singular inertia or contact Jacobian.
[[nodiscard]] bool impactMap(const Model& model, Workspace& ws, int contact,
                             const Eigen::Ref<const Eigen::VectorXd>& x,
                             const Eigen::Ref<const Eigen::VectorXd>& xd_pre, ImpactMap& out);

// The same, plus the derivatives w.r.t. the pre-impact state, by the implicit function theorem
// on H (xd_post - xd_pre) = Jc^T F, Jc xd_post = 0 (differentiated exactly).
[[nodiscard]] bool impactMapDerivatives(const Model& model, Workspace& ws, int contact,
                                        const Eigen::Ref<const Eigen::VectorXd>& x,
                                        const Eigen::Ref<const Eigen::VectorXd>& xd_pre,
                                        ImpactMap& out);

// After impactMap: the x-derivatives of its residuals H(x) (xd_post - xd_pre) - Jc(x)^T F (into
// ws.dres_dstate's first nq columns) and Jc(x) xd_post (ws.dcon_dstate's), analytic
// (rnea_derivatives.hpp): the implicit function theorem's right-hand sides.
void impactResidualDerivatives(const Model& model, Workspace& ws, int contact,
                               const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& xd_pre,
                               const ImpactMap& out);

// The same by forward-mode differentiation of the RNEA and velocity passes: the oracle the
// analytic derivatives are tested against.
void impactResidualDerivativesAD(const Model& model, Workspace& ws, int contact,
                                 const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& xd_pre,
                                 const ImpactMap& out);

}  // namespace gaitopt
