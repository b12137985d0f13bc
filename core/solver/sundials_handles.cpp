#include "core/solver/sundials_handles.hpp"

#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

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
  useVectorisedOps(v.get());
  view(v.get()).setZero();
  return v;
}

NonlinearSolver makeFixedPointSolver(N_Vector y, SUNContext context) {
  return checked(NonlinearSolver(SUNNonlinSol_FixedPoint(y, 0, context)), "a fixed-point solver");
}

Cvode makeStateCvode(SUNContext context) {
  Cvode mem = checked(Cvode(CVodeCreate(CV_ADAMS, context)), "the CVODES memory");
  CVodeSetNonlinConvCoef(mem.get(), kFixedPointConvergence);
  return mem;
}

std::string flagName(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string s = name != nullptr ? name : "unknown flag";
  std::free(name);
  return s;
}

}  // namespace gaitopt::sundials
