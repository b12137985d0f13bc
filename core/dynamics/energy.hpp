// Energy and momentum of the whole robot, for the conservation laws the tests check and for
// the energy figures of a gait.
#pragma once

#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// Kinetic energy (1/2) xd^T H xd at (x, xd) [J], summed body by body.
double kineticEnergy(const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& x,
                     const Eigen::Ref<const Eigen::VectorXd>& xd);

// Potential energy -m g . c of the robot in gravity [J], zero with the centre of mass at the
// origin.
double potentialEnergy(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& x);

struct Momentum {
  Eigen::Vector3d com_W;      // centre of mass [m]
  Eigen::Vector3d linear_W;   // linear momentum [kg m/s]
  Eigen::Vector3d angular_W;  // angular momentum about the world origin [kg m^2/s]
  // Angular momentum about a world point [kg m^2/s].
  Eigen::Vector3d angularAbout(const Eigen::Vector3d& point_W) const {
    return angular_W - point_W.cross(linear_W);
  }
};

// Centre of mass and momentum of the robot at (x, xd), world axes.
Momentum momentum(const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& xd);

}  // namespace gaitopt
