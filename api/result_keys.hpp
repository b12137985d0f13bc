// The key names of the result JSON (api/result_json.hpp), defined once for its writer and for
// every reader: the DDS samples (api/dds/trajectory_samples), the CSV (api/result_csv), a
// job's warm start (a result's `solution` is a job's `initial_guess`, api/gait_job) and the
// command line's tables.
#pragma once

namespace gaitopt::api::result_keys {

// Top level, in the order written.
inline constexpr const char* kModel = "model";
inline constexpr const char* kGait = "gait";
inline constexpr const char* kTrajectory = "trajectory";
inline constexpr const char* kImpact = "impact";
inline constexpr const char* kMetrics = "metrics";
inline constexpr const char* kValidity = "validity";
inline constexpr const char* kConvergence = "convergence";
inline constexpr const char* kJob = "job";
inline constexpr const char* kSolution = "solution";

// model
inline constexpr const char* kName = "name";
inline constexpr const char* kUrdf = "urdf";
inline constexpr const char* kBase = "base";
inline constexpr const char* kBaseLink = "base_link";
inline constexpr const char* kCoordinates = "coordinates";
inline constexpr const char* kActuated = "actuated";
inline constexpr const char* kContacts = "contacts";
inline constexpr const char* kLink = "link";
inline constexpr const char* kPoint = "point";
inline constexpr const char* kMirror = "mirror";
inline constexpr const char* kMirrorNegate = "mirror_negate";
inline constexpr const char* kGravity = "gravity";

// gait
inline constexpr const char* kStride = "stride";
inline constexpr const char* kPeriod = "period";
inline constexpr const char* kSupportRatio = "support_ratio";
inline constexpr const char* kSupportRatioHeld = "support_ratio_held";
inline constexpr const char* kStance = "stance";
inline constexpr const char* kLateralOffset = "lateral_offset";

// trajectory: one array entry per sample
inline constexpr const char* kT = "t";
inline constexpr const char* kPhase = "phase";
inline constexpr const char* kQ = "q";
inline constexpr const char* kQd = "qd";
inline constexpr const char* kQdd = "qdd";
inline constexpr const char* kTau = "tau";
inline constexpr const char* kPower = "power";
inline constexpr const char* kGrf = "grf";
inline constexpr const char* kSupport = "support";  // values of `phase`
inline constexpr const char* kFlight = "flight";

// impact
inline constexpr const char* kPreQd = "pre_qd";
inline constexpr const char* kPostQd = "post_qd";
inline constexpr const char* kImpulse = "impulse";
inline constexpr const char* kEnergyLoss = "energy_loss_J";

// metrics, and each joint's entry of its "joints" and "left_right_mean"
inline constexpr const char* kEnergy = "energy_J";
inline constexpr const char* kMeanPowerTotal = "mean_power_W";
inline constexpr const char* kCostOfTransport = "cost_of_transport";
inline constexpr const char* kImpactLoss = "impact_loss_J";
inline constexpr const char* kAbsWork = "abs_work_J";
inline constexpr const char* kJoints = "joints";
inline constexpr const char* kLeftRightMean = "left_right_mean";
inline constexpr const char* kJoint = "joint";
inline constexpr const char* kPeakVelocity = "peak_velocity";
inline constexpr const char* kPeakTorque = "peak_torque";
inline constexpr const char* kPeakPowerPositive = "peak_power_positive";
inline constexpr const char* kPeakPowerNegative = "peak_power_negative";
inline constexpr const char* kMeanPower = "mean_power";

// solution (= a job's initial_guess)
inline constexpr const char* kNodes = "nodes";
inline constexpr const char* kZ0p = "z0p";
inline constexpr const char* kControls = "V";

}  // namespace gaitopt::api::result_keys
