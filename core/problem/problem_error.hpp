// The one exception core/ throws for a gait problem, solver or sampler setting, or a solution
// that it cannot accept. It names what it is about with an enum, never a string to parse, so
// that api/ maps it to the job's JSON path in one table (api/problem_fields.cpp); list-valued
// items also carry the offending entry's index.
#pragma once

#include <stdexcept>
#include <string>

namespace gaitopt {

enum class ProblemField {
  // The step (GaitSpec, core/problem/gait_problem.hpp).
  kBase,           // the model's floating base
  kContacts,       // the two feet: distinct, on two legs
  kMirror,         // the left/right mirror map; index: the pair, part: 0 left, 1 right
  kMirrorNegate,   // the joints negated by the reflection; index: the entry
  kStride,         // S [m]
  kPeriod,         // T [s]
  kLateralOffset,  // y of the landing point [m]
  // The solver's options (GaitSolverOptions, core/solver/gait_solver.hpp).
  kSupportRatio,  // the held support ratio
  kNodes,
  kTorqueWeight,
  kControlScale,
  kContinuityTolerance,
  kGradientTolerance,
  kFunctionTolerance,
  kMaxIterations,
  kMaxTime,
  kMaxCorrections,
  kIntegrationTolerance,
  kCostTolerance,
  kAdjointTolerance,
  kJacobianTolerance,
  kCostSmoothing,
  kRestorationMaxIterations,
  kRestorationTolerance,
  kRestorationDamping,
  kRestorationMaxTime,
  kRestorationVelocityScale,
  // The physical constraints (PhysicalConstraints, core/problem/physical_constraints.hpp).
  kFrictionCoefficient,
  kConstraintWeight,
  kConstraintMargin,
  kTorqueLimits,
  kVelocityLimits,
  kJointLimits,
  // The sampler's options (StepSamplerOptions, core/result/step_sampler.hpp).
  kSamples,
  // A solution handed in: the solver's starting point, or the solution to sample.
  kInitialGuess,  // part: 0 z0', 1 the controls V, 2 the default guess's ratio; index: z0' entry
  kSolution,
};

class ProblemError : public std::invalid_argument {
 public:
  ProblemError(ProblemField field, const std::string& message, int index = -1, int part = -1)
      : std::invalid_argument(message), field_(field), index_(index), part_(part) {}
  ProblemField field() const { return field_; }
  int index() const { return index_; }  // the list entry concerned, or -1
  int part() const { return part_; }    // a part of that entry (a mirror pair's side), or -1

 private:
  ProblemField field_;
  int index_;
  int part_;
};

}  // namespace gaitopt
