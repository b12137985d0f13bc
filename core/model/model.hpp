// The robot model: an immutable kinematic tree of rigid bodies on a floating base.
//
// Built once from URDF (core/model/urdf_parser.hpp) and then shared read-only between threads;
// every computed quantity lives in a per-thread Workspace (core/dynamics/workspace.hpp).
//
// Generalized coordinates x = (theta, phi, p), eq. 1 of the reference:
//  - theta: the actuated joints, in depth-first order from the base link, siblings in
//    alphabetical order of joint name [rad or m];
//  - phi: the base orientation; planar: base_pitch [rad] about world +y; free: ZYX Euler
//    angles base_yaw, base_pitch, base_roll [rad] (R_WB = Rz(yaw) Ry(pitch) Rx(roll));
//  - p: the base position in the world; planar: base_x, base_z; free: base_x, base_y, base_z [m].
// Velocities are the time derivatives of the coordinates. World: x forward, z up.
//
// The floating base is realised as a chain of massless virtual bodies, one per base coordinate
// (translations first, then rotations), ending in the base link; so one set of recursive 1-dof
// algorithms serves the whole tree and base velocities are exact coordinate derivatives.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/math/spatial.hpp"

namespace gaitopt {

enum class FloatingBase {
  kPlanar,  // base moves in the world x-z plane: base_pitch, base_x, base_z
  kFree,    // base moves in 3D: base_yaw, base_pitch, base_roll, base_x, base_y, base_z
};

enum class JointType { kRevolute, kPrismatic };

// Limits from the URDF <limit> element, kept for validity checks.
struct JointLimits {
  bool has_position_limits = false;  // false for continuous joints and base coordinates
  double lower = 0.0;                // [rad] or [m]
  double upper = 0.0;                // [rad] or [m]
  double velocity = 0.0;             // [rad/s] or [m/s]; 0 = not given
  double effort = 0.0;               // [N m] or [N]; 0 = not given
};

// A moving body of the tree, with the 1-dof joint that connects it to its parent.
struct Body {
  std::string link_name;   // URDF link (virtual base bodies: the base coordinate's name)
  std::string joint_name;  // URDF joint, or the base coordinate's name
  int parent = -1;         // index into Model::bodies; -1 for the world
  JointType joint_type = JointType::kRevolute;
  Eigen::Vector3d axis_B = Eigen::Vector3d::UnitZ();  // unit joint axis, in this body's frame
  int principal_axis = 2;  // 0, 1, 2 when axis_B is +-x, +-y, +-z (cheaper rotations); else -1
  // Pose of this body's frame at zero joint coordinate in the parent body's frame
  // (URDF joint origin, composed with any merged fixed joints).
  spatial::Placement<double> parentMjoint = spatial::Placement<double>::Identity();
  bool joint_rotation_identity = true;  // parentMjoint.R is exactly the identity
  bool translation_only = false;  // prismatic with joint_rotation_identity: parent pose (I, p)
  spatial::Inertia
      inertia_B;          // about this body's origin, in its frame; merged fixed links included
  int coordinate = -1;    // index of this joint's coordinate in x
  bool actuated = false;  // true for URDF joints, false for the base coordinates
  JointLimits limits;
};

// A URDF link and where it sits on the moving body it was merged into.
struct LinkFrame {
  std::string name;
  int body = -1;  // Model::bodies index
  spatial::Placement<double> bodyMlink = spatial::Placement<double>::Identity();  // link in body
};

// A named point fixed on a body (a point foot).
struct ContactPoint {
  std::string name;
  std::string link_name;  // URDF link the point was given on
  int body = -1;          // Model::bodies index of the moving body carrying it
  Eigen::Vector3d point_B = Eigen::Vector3d::Zero();  // in the body's frame [m]
};

// A contact point requested by name on a URDF link, at point_L in the link's frame [m].
struct ContactSpec {
  std::string name;
  std::string link;
  Eigen::Vector3d point_L = Eigen::Vector3d::Zero();
};

struct ModelOptions {
  FloatingBase base = FloatingBase::kPlanar;
  std::vector<ContactSpec> contacts;
  Eigen::Vector3d gravity_W = Eigen::Vector3d(0.0, 0.0, -9.81);  // [m/s^2]
  int max_bodies = 64;  // limit on moving URDF bodies after fixed-joint merging
};

struct Model {
  std::string name;  // URDF robot name
  FloatingBase base = FloatingBase::kPlanar;
  std::string base_link;
  Eigen::Vector3d gravity_W = Eigen::Vector3d(0.0, 0.0, -9.81);  // [m/s^2]

  int nq = 0;             // number of coordinates in x
  int n_actuated = 0;     // N, the length of theta
  int n_orientation = 0;  // length of phi: 1 planar, 3 free
  int n_position = 0;     // length of p: 2 planar, 3 free
  // Support-phase coordinates x_s = (theta, phi) are the first n_support of x.
  int n_support() const { return n_actuated + n_orientation; }
  // The base link's body: the last virtual base body. The ones before it are massless.
  int baseBody() const { return nq - n_actuated - 1; }
  // Rows of a contact constraint: planar (x, z) = 2, free (x, y, z) = 3.
  int contact_dim() const { return n_position; }

  std::vector<std::string> coordinate_names;  // names of x, in order
  std::vector<Body> bodies;                   // parents before children; virtual base bodies first
  std::vector<int> body_of_coordinate;        // inverse of Body::coordinate
  // Body i's ancestors' coordinates, parent first, are ancestor_coordinates[ancestors_begin[i]]
  // up to ancestor_coordinates[ancestors_begin[i + 1]]: the tree-sparse factorisation of H
  // walks them as arrays instead of chasing parents through the bodies.
  std::vector<int> ancestors_begin;  // (bodies + 1)
  std::vector<int> ancestor_coordinates;
  std::vector<LinkFrame> links;  // every URDF link, merged or not
  std::vector<ContactPoint> contacts;
  double total_mass = 0.0;  // [kg]

  // Indices by name; -1 when absent.
  int coordinateIndex(const std::string& name) const;
  int contactIndex(const std::string& name) const;
  int linkIndex(const std::string& name) const;  // The same, throwing ModelError (kUnknownJoint,
                                                 // kUnknownContact) naming the missing name.
  int requireCoordinateIndex(const std::string& name) const;
  int requireContactIndex(const std::string& name) const;
  // Row of the world axis (0 x, 1 y, 2 z) behind constraint row r of a contact.
  int contactAxis(int r) const { return base == FloatingBase::kPlanar ? (r == 0 ? 0 : 2) : r; }
};

}  // namespace gaitopt
