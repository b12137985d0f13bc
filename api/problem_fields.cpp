#include "api/problem_fields.hpp"

namespace gaitopt::api {
namespace {

// The job path of every item; the model's items are listed apart (they come from the catalog
// for a bundled model).
const char* basePath(ProblemField field) {
  using F = ProblemField;
  switch (field) {
    case F::kBase:
      return "model.base";
    case F::kContacts:
      return "model.contacts";
    case F::kMirror:
      return "model.mirror";
    case F::kMirrorNegate:
      return "model.mirror_negate";
    case F::kStride:
      return "gait.stride";
    case F::kPeriod:
      return "gait.period";
    case F::kLateralOffset:
      return "gait.lateral_offset";
    case F::kSupportRatio:
      return "gait.support_ratio";
    case F::kNodes:
      return "solver.nodes";
    case F::kTorqueWeight:
      return "solver.torque_weight";
    case F::kControlScale:
      return "solver.control_scale";
    case F::kContinuityTolerance:
      return "solver.continuity_tolerance";
    case F::kGradientTolerance:
      return "solver.gradient_tolerance";
    case F::kFunctionTolerance:
      return "solver.function_tolerance";
    case F::kMaxIterations:
      return "solver.max_iterations";
    case F::kMaxTime:
      return "solver.max_time_seconds";
    case F::kMaxCorrections:
      return "solver.max_corrections";
    case F::kIntegrationTolerance:
      return "solver.integration_tolerance";
    case F::kCostTolerance:
      return "solver.cost_tolerance";
    case F::kAdjointTolerance:
      return "solver.adjoint_tolerance";
    case F::kJacobianTolerance:
      return "solver.jacobian_tolerance";
    case F::kCostSmoothing:
      return "cost.smoothing_W";
    case F::kRestorationMaxIterations:
      return "solver.restoration.max_iterations";
    case F::kRestorationTolerance:
      return "solver.restoration.tolerance";
    case F::kRestorationDamping:
      return "solver.restoration.initial_damping";
    case F::kRestorationMaxTime:
      return "solver.restoration.max_time_seconds";
    case F::kRestorationVelocityScale:
      return "solver.restoration.velocity_row_scale_s";
    case F::kFrictionCoefficient:
      return "constraints.friction_coefficient";
    case F::kConstraintWeight:
      return "constraints.weight";
    case F::kConstraintMargin:
      return "constraints.margin";
    case F::kTorqueLimits:
      return "constraints.torque_limits";
    case F::kVelocityLimits:
      return "constraints.velocity_limits";
    case F::kJointLimits:
      return "constraints.joint_limits";
    case F::kSamples:
      return "samples";
    case F::kInitialGuess:
      return "initial_guess";
    case F::kSolution:
      return "solution";
  }
  return "";
}

bool isModelItem(ProblemField field) {
  return field == ProblemField::kBase || field == ProblemField::kContacts ||
         field == ProblemField::kMirror || field == ProblemField::kMirrorNegate;
}

}  // namespace

std::string jobPath(const ProblemError& e, bool bundled_model) {
  const ProblemField f = e.field();
  if (bundled_model && isModelItem(f)) return "model.bundled";
  std::string path = basePath(f);
  if (f == ProblemField::kInitialGuess || f == ProblemField::kSolution) {
    // part: 0 the support posture and velocities z0', 1 the control nodes V, 2 the support
    // ratio of the default guess.
    if (e.part() == 0 || e.index() >= 0) path += ".z0p";
    if (e.part() == 1) path += ".V";
    if (e.part() == 2) path += ".support_ratio";
  }
  auto element = [&path](int i) { path.append("[").append(std::to_string(i)).append("]"); };
  if (e.index() >= 0) element(e.index());
  if (e.part() >= 0 && f == ProblemField::kMirror) element(e.part());
  return path;
}

void throwJobError(const ProblemError& e, bool bundled_model) {
  const std::string path = jobPath(e, bundled_model);
  throw ApiError(isModelItem(e.field()) ? "invalid_model" : "invalid_job", path,
                 path + ": " + e.what());
}

void throwJobError(const ModelError& e, bool bundled_model) {
  const std::string path = bundled_model                                 ? "model.bundled"
                           : e.code() == ModelError::Code::kUnknownJoint ? "model.mirror"
                                                                         : "model.contacts";
  throw ApiError("invalid_model", path, path + ": " + e.what());
}

}  // namespace gaitopt::api
