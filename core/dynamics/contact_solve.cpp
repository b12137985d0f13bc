#include "core/dynamics/contact_solve.hpp"

namespace gaitopt {

bool factorContactSystem(Workspace& ws) {
  ws.Hinv_JcT = ws.Jc.transpose();
  ws.H_llt.solveInPlace(ws.Hinv_JcT);
  ws.contact_gram.noalias() = ws.Jc * ws.Hinv_JcT;
  ws.gram_llt.compute(ws.contact_gram);
  return ws.gram_llt.info() == Eigen::Success;
}

void solveContactSystem(const Workspace& ws, Eigen::Ref<Eigen::MatrixXd> r,
                        Eigen::Ref<Eigen::MatrixXd> c) {
  // a = H^-1 (r + Jc^T f),  f = (Jc H^-1 Jc^T)^-1 (c - Jc H^-1 r)
  ws.H_llt.solveInPlace(r);
  c.noalias() -= ws.Jc * r;
  ws.gram_llt.solveInPlace(c);
  r.noalias() += ws.Hinv_JcT * c;
}

}  // namespace gaitopt
