#include "core/dynamics/contact_solve.hpp"

#include "core/dynamics/inertia_factorization.hpp"

namespace gaitopt {

bool factorContactSystem(const Model& model, Workspace& ws) {
  ws.Hinv_JcT = ws.Jc.transpose();
  solveInertia(model, ws, ws.Hinv_JcT);
  ws.contact_gram.noalias() = ws.Jc * ws.Hinv_JcT;
  ws.gram_llt.compute(ws.contact_gram);
  return ws.gram_llt.info() == Eigen::Success;
}

void solveContactSystem(const Model& model, const Workspace& ws, Eigen::Ref<Eigen::MatrixXd> r,
                        Eigen::Ref<Eigen::MatrixXd> c) {
  // a = H^-1 (r + Jc^T f),  f = (Jc H^-1 Jc^T)^-1 (c - Jc H^-1 r)
  solveInertia(model, ws, r);
  c.noalias() -= ws.Jc * r;
  ws.gram_llt.solveInPlace(c);
  r.noalias() += ws.Hinv_JcT * c;
}

void solveContactSystemRows(const Model& model, const Workspace& ws, Eigen::Ref<RowMatrixXd> r,
                            Eigen::Ref<Eigen::MatrixXd> c) {
  solveInertiaRows(model, ws, r);
  c.noalias() -= ws.Jc * r;
  ws.gram_llt.solveInPlace(c);
  r.noalias() += ws.Hinv_JcT * c;
}

}  // namespace gaitopt
