// Builds a Model from URDF text with urdfdom.
#pragma once

#include <memory>
#include <string>

#include "core/model/model.hpp"
#include "core/model/model_error.hpp"

namespace gaitopt {

// Parses URDF XML into an immutable Model on the floating base and with the contact points
// of `options`. The root link becomes the base link. Fixed joints are merged into their parent
// body (inertia combined exactly: masses, first moments and rotational inertias added about a
// common origin). Revolute, continuous and prismatic joints become the actuated joints.
// Throws ModelError naming the problem (see ModelError::Code).
std::shared_ptr<const Model> parseUrdf(const std::string& urdf_xml, const ModelOptions& options);

}  // namespace gaitopt
