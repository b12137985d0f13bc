// Owning handles of the SUNDIALS objects core/ creates: each frees its object when it goes, so
// a setup that fails half-way leaks nothing. Declare them in creation order, the context
// first: members are destroyed in reverse, the CVODES memory before what it uses.
#pragma once

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <type_traits>

namespace gaitopt::sundials {

namespace detail {
template <typename Handle, auto Free>
struct Deleter {
  void operator()(Handle h) const { Free(h); }
};
inline void freeContext(SUNContext c) { SUNContext_Free(&c); }
inline void freeCvode(void* m) { CVodeFree(&m); }  // also frees the adjoint and backward memory
}  // namespace detail

using Context = std::unique_ptr<std::remove_pointer_t<SUNContext>,
                                detail::Deleter<SUNContext, &detail::freeContext>>;
using Vector =
    std::unique_ptr<std::remove_pointer_t<N_Vector>, detail::Deleter<N_Vector, &N_VDestroy>>;
using NonlinearSolver = std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>,
                                        detail::Deleter<SUNNonlinearSolver, &SUNNonlinSolFree>>;
using Cvode = std::unique_ptr<void, detail::Deleter<void*, &detail::freeCvode>>;

// Constructors of the handles; each throws std::runtime_error when SUNDIALS cannot allocate.
Context makeContext();
// Zero-filled, with useVectorisedOps: CVODES clones its own vectors from the ones it is given,
// so every vector of an integration inherits them.
Vector makeVector(long length, SUNContext context);
// Replaces a serial vector's operations by vectorised ones of the same semantics
// (sundials_vector_ops.cpp: Debian's SUNDIALS is built without optimisation).
void useVectorisedOps(N_Vector v);
// Fixed-point (functional) iteration for CVodeSetNonlinearSolver[B], on vectors like y.
NonlinearSolver makeFixedPointSolver(N_Vector y, SUNContext context);

// The CVODES memory of the Bolza state, for the forward solves and the sampler alike:
// Adams-Moulton (orders 1-12), to be given makeFixedPointSolver's iteration after CVodeInit,
// its convergence test at kFixedPointConvergence.
// The state's equations are not stiff: the joint accelerations are the controls, so the
// joints are double integrators and only the base's accelerations depend on the state, through
// the momentum and the stance constraint. At the solver's tolerance BDF (orders up to 5) took
// 2.3 times as many steps, each with a Newton iteration on a dense LU (docs/solver.md).
Cvode makeStateCvode(SUNContext context);

// The fixed-point iteration's convergence test (CVodeSetNonlinConvCoef), for the state's and
// the costate's memories: the iteration's error held below 0.3 of the error test's tolerance,
// not CVODES's 0.1, so that a step's correction mostly converges in one iteration. The
// faithful example's solve then evaluates 17 % fewer state and 16 % fewer costate right-hand
// sides in the same steps, and the adjoint's finite-difference checks stay as close; at 0.5
// the steps grow (docs/solver.md).
inline constexpr double kFixedPointConvergence = 0.3;

// A serial vector's entries as an Eigen vector (no copy).
inline Eigen::Map<Eigen::VectorXd> view(N_Vector v) {
  return {N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v))};
}

// CVODES's name of a return flag ("CV_TOO_MUCH_WORK").
std::string flagName(int flag);

}  // namespace gaitopt::sundials
