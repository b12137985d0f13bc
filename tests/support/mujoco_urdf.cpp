#include "tests/support/mujoco_urdf.hpp"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace gaitopt::testing {

namespace {

struct VirtualJoint {
  const char* name;  // our base coordinate
  const char* type;  // URDF joint type
  const char* axis;
};

// Our base chains (core/model/model.hpp): translations, then rotations, then the base link.
const std::vector<VirtualJoint>& virtualJoints(FloatingBase base) {
  static const std::vector<VirtualJoint> planar = {
      {"base_x", "prismatic", "1 0 0"},
      {"base_z", "prismatic", "0 0 1"},
      {"base_pitch", "continuous", "0 1 0"},
  };
  static const std::vector<VirtualJoint> free = {
      {"base_x", "prismatic", "1 0 0"},      {"base_y", "prismatic", "0 1 0"},
      {"base_z", "prismatic", "0 0 1"},      {"base_yaw", "continuous", "0 0 1"},
      {"base_pitch", "continuous", "0 1 0"}, {"base_roll", "continuous", "1 0 0"},
  };
  return base == FloatingBase::kPlanar ? planar : free;
}

std::string virtualLinkName(const VirtualJoint& joint) {
  return std::string("gaitopt_") + joint.name + "_link";
}

}  // namespace

std::string urdfWithVirtualBase(const std::string& urdf_xml, FloatingBase base,
                                const std::string& base_link) {
  const std::size_t robot = urdf_xml.find("<robot");
  const std::size_t open_end = robot == std::string::npos ? robot : urdf_xml.find('>', robot);
  if (open_end == std::string::npos) throw std::runtime_error("URDF has no <robot> element");

  std::ostringstream s;
  s.precision(17);
  // fusestatic merges fixed-joint children into their parent body; inertiafromgeom="false"
  // and balanceinertia="false" keep the URDF inertials untouched.
  s << "\n  <mujoco><compiler fusestatic=\"true\" discardvisual=\"true\" balanceinertia=\"false\""
       " inertiafromgeom=\"false\" boundmass=\"0\" boundinertia=\"0\"/></mujoco>\n";
  s << "  <link name=\"" << kMujocoWorldLink << "\"/>\n";
  const auto& joints = virtualJoints(base);
  std::string parent = kMujocoWorldLink;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const bool last = i + 1 == joints.size();
    const std::string child = last ? base_link : virtualLinkName(joints[i]);
    if (!last) {
      const double m = kVirtualLinkPlaceholderMass;
      s << "  <link name=\"" << child << "\"><inertial><mass value=\"" << m << "\"/><inertia ixx=\""
        << m << "\" ixy=\"0\" ixz=\"0\" iyy=\"" << m << "\" iyz=\"0\" izz=\"" << m
        << "\"/></inertial></link>\n";
    }
    s << "  <joint name=\"" << joints[i].name << "\" type=\"" << joints[i].type
      << "\"><parent link=\"" << parent << "\"/><child link=\"" << child
      << "\"/><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><axis xyz=\"" << joints[i].axis
      << "\"/></joint>\n";
    parent = child;
  }
  return urdf_xml.substr(0, open_end + 1) + s.str() + urdf_xml.substr(open_end + 1);
}

MujocoUrdfModel::MujocoUrdfModel(const std::string& urdf_xml, const Model& model,
                                 const std::string& temp_dir) {
  // Unique per process and instance: ctest runs test cases as parallel processes.
  static std::atomic<int> counter{0};
  const std::filesystem::path path =
      std::filesystem::path(temp_dir) /
      ("gaitopt_mujoco_" + model.name + "_" + std::to_string(::getpid()) + "_" +
       std::to_string(counter++) + ".urdf");
  {
    std::ofstream out(path);
    out << urdfWithVirtualBase(urdf_xml, model.base, model.base_link);
    if (!out) throw std::runtime_error("cannot write " + path.string());
  }
  char error[1024] = "";
  m_ = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  std::filesystem::remove(path);
  if (!m_) throw std::runtime_error(std::string("mj_loadXML: ") + error);
  d_ = mj_makeData(m_);

  // Make the virtual links exactly massless again; mj_setConst recomputes the subtree masses
  // and the other constants derived from body masses.
  for (const VirtualJoint& joint : virtualJoints(model.base)) {
    const int body = mj_name2id(m_, mjOBJ_BODY, virtualLinkName(joint).c_str());
    if (body < 0) continue;  // the last joint's child is the base link, not virtual
    m_->body_mass[body] = 0.0;
    for (int k = 0; k < 3; ++k) m_->body_inertia[3 * body + k] = 0.0;
  }
  mj_setConst(m_, d_);
  m_->opt.disableflags |= mjDSBL_CONSTRAINT;

  for (const std::string& name : model.coordinate_names) {
    const int j = mj_name2id(m_, mjOBJ_JOINT, name.c_str());
    if (j < 0) throw std::runtime_error("MuJoCo model has no joint " + name);
    joint_.push_back(j);
    qpos_.push_back(m_->jnt_qposadr[j]);
    dof_.push_back(m_->jnt_dofadr[j]);
  }
}

MujocoUrdfModel::~MujocoUrdfModel() {
  mj_deleteData(d_);
  mj_deleteModel(m_);
}

void MujocoUrdfModel::setState(const Eigen::VectorXd& x, const Eigen::VectorXd& xd) {
  for (std::size_t i = 0; i < qpos_.size(); ++i) {
    d_->qpos[qpos_[i]] = x(i);
    d_->qvel[dof_[i]] = xd(i);
  }
}

void MujocoUrdfModel::setJointTorques(const Eigen::VectorXd& n, const Model& model) {
  for (int i = 0; i < m_->nv; ++i) d_->qfrc_applied[i] = 0.0;
  for (int i = 0; i < model.n_actuated; ++i) d_->qfrc_applied[dof_[i]] = n(i);
}

Eigen::MatrixXd MujocoUrdfModel::inertiaMatrix() const {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> full(m_->nv, m_->nv);
  mj_fullM(m_, full.data(), d_->qM);
  const int n = static_cast<int>(dof_.size());
  Eigen::MatrixXd H(n, n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) H(i, k) = full(dof_[i], dof_[k]);
  return H;
}

Eigen::VectorXd MujocoUrdfModel::bias() const {
  Eigen::VectorXd b(dof_.size());
  for (std::size_t i = 0; i < dof_.size(); ++i) b(i) = d_->qfrc_bias[dof_[i]];
  return b;
}

Eigen::VectorXd MujocoUrdfModel::acceleration() const {
  Eigen::VectorXd a(dof_.size());
  for (std::size_t i = 0; i < dof_.size(); ++i) a(i) = d_->qacc[dof_[i]];
  return a;
}

}  // namespace gaitopt::testing
