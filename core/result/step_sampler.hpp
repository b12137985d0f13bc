// The solved step as a StepResult (core/result/step_result.hpp): the Bolza state integrated
// once on the reflected time tau in [0, 1] with CVODES and read out at dense samples of the
// real time t in [0, T], the dynamics re-evaluated at every sample, the impact at t = T, the
// actuator metrics and the validity report (core/result/step_validity.hpp).
//
// Time map (eq. 12): a support sample at t comes from the support part of z at
// tau = t / (alpha T), a flight sample from the flight part at tau = (T - t) / ((1 - alpha) T).
// The Bolza state holds true velocities d/dt in both phases (bolzaDynamics scales them by
// alpha T and (alpha - 1) T into d/dtau), so they are the samples' qd without a sign change.
#pragma once

#include "core/problem/gait_problem.hpp"
#include "core/result/step_result.hpp"
#include "core/solver/initial_guess.hpp"

namespace gaitopt {

struct StepSamplerOptions {
  // Total number of samples in [kMinSamples, kMaxSamples]: split between the phases in
  // proportion to alpha, each with at least kMinSamples / 2 (both include the take-off
  // instant, so it appears twice).
  int samples = 500;
  static constexpr int kMinSamples = 200;
  static constexpr int kMaxSamples = 20000;
  double integration_tolerance = 1e-12;  // CVODES rtol = atol, state and work quadratures
  double friction_coefficient = 1.0;     // mu of the friction check (validatePhysicalConstraints)

  // Throws ProblemError (kSamples, kIntegrationTolerance) for a value out of range.
  void validate() const;
};

// The step of `solution` (z0' (nz0), V (M x 2N), M >= 2) on `problem`, sampled as described
// above. The energy E and the per-joint mean powers are CVODES quadratures of the power
// integrated with the state (E is the integral of f0, eq. 18), not sums over the samples; the
// peaks are over the samples. Throws ProblemError(kSolution) when the sizes are wrong, an entry
// is not finite, alpha is outside (0, 1) or the step cannot be integrated (failed dynamics,
// CVODES failure), and options.validate()'s error for a bad option.
StepResult sampleStep(const GaitProblem& problem, const GaitSolution& solution,
                      const StepSamplerOptions& options = {});

}  // namespace gaitopt
