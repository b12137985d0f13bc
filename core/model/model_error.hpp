// The one exception core/ throws for a model it cannot build, with a machine-readable code
// and the offending name, so api/ can turn it into a structured error naming the field.
#pragma once

#include <stdexcept>
#include <string>

namespace gaitopt {

class ModelError : public std::invalid_argument {
 public:
  enum class Code {
    kUnparsable,        // not XML, or not a URDF urdfdom accepts
    kSeveralRoots,      // more than one link is no joint's child
    kLoop,              // a link with two parents, or no root at all
    kUnknownLink,       // a name that is no link of the model
    kUnknownJoint,      // a name that is no joint of the model
    kUnknownContact,    // a name that is no contact point of the model
    kUnsupportedJoint,  // floating or planar URDF joints, zero axes
    kBadInertia,        // zero mass or non-positive-definite inertia on a moving body
    kTooLarge,          // more moving bodies than ModelOptions::max_bodies
    kNotPlanar,         // a planar base with joints that move out of the x-z plane
    kBadOption,         // a ModelOptions value out of range
  };

  ModelError(Code code, std::string subject, const std::string& message)
      : std::invalid_argument(message), code_(code), subject_(std::move(subject)) {}

  Code code() const { return code_; }
  // The link, joint or option the error is about (may be empty).
  const std::string& subject() const { return subject_; }

 private:
  Code code_;
  std::string subject_;
};

}  // namespace gaitopt
