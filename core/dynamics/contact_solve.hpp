// The linear system of a point contact held fixed (eq. 28):
//   [ H   -Jc^T ] [ a ]   [ r ]
//   [ Jc    0   ] [ f ] = [ c ]
// solved by the Schur complement Jc H^-1 Jc^T of the contact (the inverse of Omega, eq. 50).
#pragma once

#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// Factors the system for ws.H (already factored by factorInertiaMatrix) and ws.Jc: fills
// ws.Hinv_JcT and ws.gram_llt. Returns false when the contact Jacobian is rank deficient.
bool factorContactSystem(const Model& model, Workspace& ws);

// Solves in place for any number of right-hand sides: r (nq x m) becomes a, c (nc x m) becomes f.
void solveContactSystem(const Model& model, const Workspace& ws, Eigen::Ref<Eigen::MatrixXd> r,
                        Eigen::Ref<Eigen::MatrixXd> c);
// The same with a row-major r: the form for many right-hand sides (solveInertiaRows).
void solveContactSystemRows(const Model& model, const Workspace& ws, Eigen::Ref<RowMatrixXd> r,
                            Eigen::Ref<Eigen::MatrixXd> c);

}  // namespace gaitopt
