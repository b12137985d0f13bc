// MuJoCo as an independent peer: it loads the same URDF with its own parser (inertia handling,
// fixed-joint fusion), on a floating base of virtual joints equal to ours, for the cross-check
// test and the benchmarks.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/model/model.hpp"

namespace gaitopt::testing {

// Name of the static root link the virtual base chain hangs from.
inline constexpr const char* kMujocoWorldLink = "gaitopt_world";

// Placeholder mass [kg] and principal inertias [kg m^2] of the virtual base links in the URDF
// text: MuJoCo's compiler rejects massless moving bodies (mjMINVAL = 1e-15), so they get this
// much and MujocoUrdfModel zeroes it again in the compiled mjModel.
inline constexpr double kVirtualLinkPlaceholderMass = 1e-14;

// `urdf_xml` with, prepended inside <robot>: a <mujoco> element that keeps MuJoCo's import
// exact, a root link kMujocoWorldLink and the virtual links and joints of `base` ending in
// `base_link` (the original root). The virtual joints are named as our base coordinates:
//  - planar: prismatic base_x (x), prismatic base_z (z), continuous base_pitch (y);
//  - free: prismatic base_x, base_y, base_z, continuous base_yaw (z), base_pitch (y), base_roll
//  (x).
std::string urdfWithVirtualBase(const std::string& urdf_xml, FloatingBase base,
                                const std::string& base_link);

// A MuJoCo model and data compiled from urdfWithVirtualBase(urdf_xml, ...) by mj_loadXML, with
// the virtual links made exactly massless and our coordinates mapped to MuJoCo's by joint name.
// Constraints (joint limits; there are no contacts) are disabled in m->opt, so mj_forward gives
// the unconstrained accelerations. Throws std::runtime_error on load or mapping failure.
class MujocoUrdfModel {
 public:
  // The URDF is written to a unique file under temp_dir (mj_loadXML reads files), then removed.
  MujocoUrdfModel(const std::string& urdf_xml, const Model& model, const std::string& temp_dir);
  ~MujocoUrdfModel();
  MujocoUrdfModel(const MujocoUrdfModel&) = delete;
  MujocoUrdfModel& operator=(const MujocoUrdfModel&) = delete;

  const mjModel* m() const { return m_; }
  mjData* d() { return d_; }

  // MuJoCo joint id, qpos address and dof address of each of our coordinates (model.nq each).
  const std::vector<int>& jointOfCoordinate() const { return joint_; }
  const std::vector<int>& qposOfCoordinate() const { return qpos_; }
  const std::vector<int>& dofOfCoordinate() const { return dof_; }

  // Our (x, xd) (nq each) into d->qpos, d->qvel; our joint torques n (N) into d->qfrc_applied.
  void setState(const Eigen::VectorXd& x, const Eigen::VectorXd& xd);
  void setJointTorques(const Eigen::VectorXd& n, const Model& model);

  // From d (after mj_forward, or mj_crb / mj_rne), in our coordinate order:
  Eigen::MatrixXd inertiaMatrix() const;  // mj_fullM of d->qM (nq x nq)
  Eigen::VectorXd bias() const;           // d->qfrc_bias (nq)
  Eigen::VectorXd acceleration() const;   // d->qacc (nq)

 private:
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::vector<int> joint_, qpos_, dof_;
};

}  // namespace gaitopt::testing
