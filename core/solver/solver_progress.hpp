// What the solver reports after every iteration of its minimiser: to the progress callback of
// GaitSolverOptions, and from there to a job's live progress in gaitoptd.
#pragma once

namespace gaitopt {

struct SolverProgress {
  int iteration = 0;
  double energy_J = 0.0;       // net actuator work E of the step (eq. 9)
  double objective = 0.0;      // the minimised cost plus regularisation
  double gradient_norm = 0.0;  // projected gradient, metric norm
  double residual = 0.0;       // ||c||, take-off continuity
  double elapsed_seconds = 0.0;
};

}  // namespace gaitopt
