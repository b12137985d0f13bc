// The tree-sparse L^T D L factorisation of the inertia matrix (Featherstone, Rigid Body
// Dynamics Algorithms, section 6.5): L has nonzeros only between a joint and its ancestors,
// so factorising costs O(n d^2) and solving O(n d) for a tree of depth d, against O(n^3) and
// O(n^2) for a dense Cholesky factor (the legs of a biped do not couple in L).
#pragma once

#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// Factors ws.H into ws.H_ltdl (D on the diagonal, L_ki at (k, i) for i an ancestor of k).
// False when H is not numerically positive definite: a pivot D_kk <= 0, or below 1e-12 of the
// largest, as at a free base's Euler-angle singularity (base_pitch = +-pi/2).
bool factorInertiaMatrix(const Model& model, Workspace& ws);

// b <- H^-1 b in place, for b (nq x m), after factorInertiaMatrix. Its row operations run
// along contiguous memory for a row-major b: the form for many right-hand sides.
void solveInertia(const Model& model, const Workspace& ws, Eigen::Ref<Eigen::MatrixXd> b);
void solveInertiaRows(const Model& model, const Workspace& ws, Eigen::Ref<RowMatrixXd> b);

}  // namespace gaitopt
