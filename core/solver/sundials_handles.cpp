#include "core/solver/sundials_handles.hpp"

#include <cstdlib>
#include <stdexcept>

namespace gaitopt::sundials {
namespace {
template <typename Handle>
Handle checked(Handle handle, const char* what) {
  if (!handle) throw std::runtime_error(std::string("SUNDIALS could not allocate ") + what);
  return handle;
}
}  // namespace

Context makeContext() {
  SUNContext context = nullptr;
  if (SUNContext_Create(nullptr, &context) != 0) context = nullptr;
  return checked(Context(context), "a context");
}

Vector makeVector(long length, SUNContext context) {
  Vector v = checked(Vector(N_VNew_Serial(length, context)), "a vector");
  view(v.get()).setZero();
  return v;
}

Matrix makeDenseMatrix(long rows, long cols, SUNContext context) {
  return checked(Matrix(SUNDenseMatrix(rows, cols, context)), "a dense matrix");
}

LinearSolver makeDenseSolver(N_Vector y, SUNMatrix J, SUNContext context) {
  return checked(LinearSolver(SUNLinSol_Dense(y, J, context)), "a dense linear solver");
}

Cvode makeCvode(int method, SUNContext context) {
  return checked(Cvode(CVodeCreate(method, context)), "the CVODES memory");
}

std::string flagName(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string s = name != nullptr ? name : "unknown flag";
  std::free(name);
  return s;
}

}  // namespace gaitopt::sundials
