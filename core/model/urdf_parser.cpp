#include "core/model/urdf_parser.hpp"

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <map>
#include <set>

namespace gaitopt {
namespace {

using Code = ModelError::Code;
using spatial::Placement;

Placement<double> toPlacement(const urdf::Pose& pose) {
  const Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  return {q.normalized().toRotationMatrix(),
          Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z)};
}

// The tree urdfdom needs, checked before it runs, with errors that name the link or joint
// (urdfdom returns null without saying why). Checked first, not after a rejection: on a joint
// loop urdfdom leaks the loop's links (their shared pointers hold each other), which a server
// parsing its clients' URDFs cannot afford.
void checkUrdfTree(const std::string& xml) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    throw ModelError(Code::kUnparsable, "",
                     "URDF is not well-formed XML: " + std::string(doc.ErrorDesc()) + " (line " +
                         std::to_string(doc.ErrorRow()) + ", column " +
                         std::to_string(doc.ErrorCol()) + ")");
  }
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) {
    throw ModelError(Code::kUnparsable, "", "URDF has no <robot> element");
  }
  std::set<std::string> links;
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l;
       l = l->NextSiblingElement("link")) {
    if (const char* name = l->Attribute("name")) links.insert(name);
  }
  std::map<std::string, std::string> parent_joint_of;  // child link -> joint
  std::multimap<std::string, std::string> children;    // parent link -> child links
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint")) {
    const char* jname = j->Attribute("name");
    const std::string joint = jname ? jname : "?";
    const TiXmlElement* parent = j->FirstChildElement("parent");
    const TiXmlElement* child = j->FirstChildElement("child");
    const char* pl = parent ? parent->Attribute("link") : nullptr;
    const char* cl = child ? child->Attribute("link") : nullptr;
    if (pl == nullptr || cl == nullptr) {
      throw ModelError(Code::kUnparsable, joint,
                       "URDF joint '" + joint + "' lacks a parent or child link");
    }
    for (const char* l : {pl, cl}) {
      if (!links.count(l)) {
        throw ModelError(
            Code::kUnknownLink, l,
            "URDF joint '" + joint + "' refers to unknown link '" + std::string(l) + "'");
      }
    }
    const char* type = j->Attribute("type");
    const std::string t = type ? type : "";
    if ((t == "revolute" || t == "prismatic") && j->FirstChildElement("limit") == nullptr) {
      throw ModelError(Code::kUnparsable, joint,
                       "URDF joint '" + joint + "' of type " + t +
                           " needs a <limit> element (lower, upper, effort, velocity)");
    }
    children.emplace(pl, cl);
    auto [it, inserted] = parent_joint_of.emplace(cl, joint);
    if (!inserted) {
      throw ModelError(Code::kLoop, cl,
                       "URDF link '" + std::string(cl) + "' has two parent joints ('" + it->second +
                           "' and '" + joint + "'): kinematic loops are not supported");
    }
  }
  std::vector<std::string> roots;
  for (const auto& l : links) {
    if (!parent_joint_of.count(l)) roots.push_back(l);
  }
  if (roots.size() > 1) {
    throw ModelError(Code::kSeveralRoots, roots[0],
                     "URDF has several root links ('" + roots[0] + "', '" + roots[1] +
                         "', ...): a robot must be one tree");
  }
  if (roots.empty() && !links.empty()) {
    throw ModelError(Code::kLoop, "", "URDF has no root link: its joints form a loop");
  }
  // With one parent per link and one root, a link the root's tree does not reach is on a
  // loop of its own.
  std::set<std::string> reached(roots.begin(), roots.end());
  std::vector<std::string> open = roots;
  while (!open.empty()) {
    const std::string l = open.back();
    open.pop_back();
    const auto [first, last] = children.equal_range(l);
    for (auto c = first; c != last; ++c) {
      if (reached.insert(c->second).second) open.push_back(c->second);
    }
  }
  for (const auto& l : links) {
    if (!reached.count(l)) {
      throw ModelError(Code::kLoop, l,
                       "URDF link '" + l + "' is on a loop of joints apart from the root's tree");
    }
  }
}

// Mass, centre of mass and rotational inertia of a URDF link, about the link origin, in the
// link frame. The tensor is given in the inertial frame, which may be rotated.
spatial::Inertia linkInertia(const urdf::Link& link) {
  if (!link.inertial) return {};
  const urdf::Inertial& in = *link.inertial;
  Eigen::Matrix3d I_inertial;
  I_inertial << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Placement<double> lMi = toPlacement(in.origin);
  return spatial::Inertia::FromMassComInertia(in.mass, lMi.p,
                                              lMi.R * I_inertial * lMi.R.transpose());
}

class TreeBuilder {
 public:
  TreeBuilder(const urdf::ModelInterface& urdf, Model& model) : urdf_(urdf), model_(model) {}

  // Depth-first from `link`, which sits at bodyMlink on body `body`.
  void visit(const urdf::Link& link, int body, const Placement<double>& bodyMlink) {
    model_.links.push_back({link.name, body, bodyMlink});
    model_.bodies[body].inertia_B += spatial::act(bodyMlink, linkInertia(link));

    std::vector<urdf::JointSharedPtr> joints = link.child_joints;
    std::sort(joints.begin(), joints.end(),
              [](const auto& a, const auto& b) { return a->name < b->name; });
    for (const auto& joint : joints) {
      const urdf::LinkConstSharedPtr child = urdf_.getLink(joint->child_link_name);
      const Placement<double> bodyMjoint =
          spatial::compose(bodyMlink, toPlacement(joint->parent_to_joint_origin_transform));
      if (joint->type == urdf::Joint::FIXED) {
        visit(*child, body, bodyMjoint);
        continue;
      }
      visit(*child, addJointBody(*joint, body, bodyMjoint), Placement<double>::Identity());
    }
  }

 private:
  int addJointBody(const urdf::Joint& joint, int parent, const Placement<double>& parentMjoint) {
    Body b;
    b.link_name = joint.child_link_name;
    b.joint_name = joint.name;
    b.parent = parent;
    b.parentMjoint = parentMjoint;
    b.actuated = true;
    switch (joint.type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        b.joint_type = JointType::kRevolute;
        break;
      case urdf::Joint::PRISMATIC:
        b.joint_type = JointType::kPrismatic;
        break;
      default:
        throw ModelError(Code::kUnsupportedJoint, joint.name,
                         "URDF joint '" + joint.name +
                             "' has an unsupported type (supported: revolute, continuous, "
                             "prismatic, fixed; the floating base is chosen by the caller)");
    }
    // Coordinates are found by name: a URDF joint named like a base coordinate would take
    // that coordinate's place and leave the base's own without a body.
    for (const char* base : {"base_x", "base_y", "base_z", "base_yaw", "base_pitch", "base_roll"}) {
      if (joint.name == base) {
        throw ModelError(Code::kUnsupportedJoint, joint.name,
                         "URDF joint '" + joint.name +
                             "' has the name of a floating-base coordinate (base_x, base_y, "
                             "base_z, base_yaw, base_pitch, base_roll): rename it");
      }
    }
    const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
    if (axis.norm() < 1e-12) {
      throw ModelError(Code::kUnsupportedJoint, joint.name,
                       "URDF joint '" + joint.name + "' has a zero axis");
    }
    b.axis_B = axis.normalized();
    if (joint.limits) {
      b.limits.has_position_limits = joint.type != urdf::Joint::CONTINUOUS;
      b.limits.lower = joint.limits->lower;
      b.limits.upper = joint.limits->upper;
      b.limits.velocity = joint.limits->velocity;
      b.limits.effort = joint.limits->effort;
    }
    model_.bodies.push_back(b);
    return static_cast<int>(model_.bodies.size()) - 1;
  }

  const urdf::ModelInterface& urdf_;
  Model& model_;
};

// The massless virtual bodies of the floating base, translations then rotations; the last
// base coordinate's joint carries the base link itself. Returns the base link's body index.
int addFloatingBase(Model& model, const std::string& base_link) {
  struct Virtual {
    const char* name;
    JointType type;
    Eigen::Vector3d axis;
  };
  std::vector<Virtual> chain;
  if (model.base == FloatingBase::kPlanar) {
    chain = {{"base_x", JointType::kPrismatic, Eigen::Vector3d::UnitX()},
             {"base_z", JointType::kPrismatic, Eigen::Vector3d::UnitZ()},
             {"base_pitch", JointType::kRevolute, Eigen::Vector3d::UnitY()}};
  } else {
    chain = {{"base_x", JointType::kPrismatic, Eigen::Vector3d::UnitX()},
             {"base_y", JointType::kPrismatic, Eigen::Vector3d::UnitY()},
             {"base_z", JointType::kPrismatic, Eigen::Vector3d::UnitZ()},
             {"base_yaw", JointType::kRevolute, Eigen::Vector3d::UnitZ()},
             {"base_pitch", JointType::kRevolute, Eigen::Vector3d::UnitY()},
             {"base_roll", JointType::kRevolute, Eigen::Vector3d::UnitX()}};
  }
  for (size_t i = 0; i < chain.size(); ++i) {
    Body b;
    b.link_name = i + 1 == chain.size() ? base_link : chain[i].name;
    b.joint_name = chain[i].name;
    b.parent = static_cast<int>(i) - 1;
    b.joint_type = chain[i].type;
    b.axis_B = chain[i].axis;
    model.bodies.push_back(b);
  }
  return static_cast<int>(chain.size()) - 1;
}

// Facts about each joint that let the recursive passes skip work.
void classifyJoints(Model& model) {
  for (Body& b : model.bodies) {
    b.joint_rotation_identity = b.parentMjoint.R == Eigen::Matrix3d::Identity();
    b.translation_only = b.joint_type == JointType::kPrismatic && b.joint_rotation_identity;
    b.principal_axis = -1;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(b.axis_B(k)) == 1.0) b.principal_axis = k;
    }
  }
}

void assignCoordinates(Model& model) {
  // theta in tree order, then phi, then p (eq. 1).
  const std::vector<std::string> phi =
      model.base == FloatingBase::kPlanar
          ? std::vector<std::string>{"base_pitch"}
          : std::vector<std::string>{"base_yaw", "base_pitch", "base_roll"};
  const std::vector<std::string> p = model.base == FloatingBase::kPlanar
                                         ? std::vector<std::string>{"base_x", "base_z"}
                                         : std::vector<std::string>{"base_x", "base_y", "base_z"};
  model.n_orientation = static_cast<int>(phi.size());
  model.n_position = static_cast<int>(p.size());
  model.n_actuated = 0;
  for (const Body& b : model.bodies) model.n_actuated += b.actuated ? 1 : 0;
  model.nq = model.n_actuated + model.n_orientation + model.n_position;

  for (const Body& b : model.bodies) {
    if (b.actuated) model.coordinate_names.push_back(b.joint_name);
  }
  model.coordinate_names.insert(model.coordinate_names.end(), phi.begin(), phi.end());
  model.coordinate_names.insert(model.coordinate_names.end(), p.begin(), p.end());

  model.body_of_coordinate.assign(model.nq, -1);
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    Body& b = model.bodies[i];
    const auto it =
        std::find(model.coordinate_names.begin(), model.coordinate_names.end(), b.joint_name);
    b.coordinate = static_cast<int>(it - model.coordinate_names.begin());
    model.body_of_coordinate[b.coordinate] = static_cast<int>(i);
  }
  model.ancestors_begin.assign(1, 0);
  model.ancestor_coordinates.clear();
  for (const Body& b : model.bodies) {
    for (int j = b.parent; j >= 0; j = model.bodies[j].parent) {
      model.ancestor_coordinates.push_back(model.bodies[j].coordinate);
    }
    model.ancestors_begin.push_back(static_cast<int>(model.ancestor_coordinates.size()));
  }
}

void checkInertias(const Model& model, int base_body) {
  for (size_t i = base_body; i < model.bodies.size(); ++i) {
    const Body& b = model.bodies[i];
    if (!(b.inertia_B.m > 0.0)) {
      throw ModelError(Code::kBadInertia, b.link_name,
                       "moving body '" + b.link_name +
                           "' has zero mass (give its URDF link an "
                           "<inertial>, or merge it with a fixed joint)");
    }
    const Eigen::Matrix3d I_c = b.inertia_B.inertiaAboutCom();
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I_c).eigenvalues()(0);
    if (!(smallest > 1e-12 * std::max(1.0, I_c.trace()))) {
      throw ModelError(Code::kBadInertia, b.link_name,
                       "moving body '" + b.link_name +
                           "' has a rotational inertia that is not positive definite (smallest "
                           "principal moment " +
                           std::to_string(smallest) + " kg m^2)");
    }
  }
}

// With a planar base every joint must keep the motion in the x-z plane: revolute axes along
// the base's y, prismatic axes across it. Checking at zero configuration suffices, since
// rotations about y keep every such axis in place.
void checkPlanar(const Model& model, int base_body) {
  std::vector<Eigen::Matrix3d> baseRbody(model.bodies.size(), Eigen::Matrix3d::Identity());
  for (size_t i = base_body + 1; i < model.bodies.size(); ++i) {
    const Body& b = model.bodies[i];
    baseRbody[i] = baseRbody[b.parent] * b.parentMjoint.R;
    const double along_y = std::abs((baseRbody[i] * b.axis_B).y());
    const bool ok = b.joint_type == JointType::kRevolute ? along_y > 1.0 - 1e-9 : along_y < 1e-9;
    if (!ok) {
      throw ModelError(Code::kNotPlanar, b.joint_name,
                       "joint '" + b.joint_name +
                           "' moves out of the x-z plane, so the model "
                           "cannot have a planar base (revolute axes must be along y, prismatic "
                           "axes perpendicular to it); use the free base");
    }
  }
}

}  // namespace

std::shared_ptr<const Model> parseUrdf(const std::string& urdf_xml, const ModelOptions& options) {
  if (options.max_bodies < 1) {
    throw ModelError(Code::kBadOption, "max_bodies", "max_bodies must be at least 1");
  }
  if (!options.gravity_W.allFinite()) {
    throw ModelError(Code::kBadOption, "gravity", "gravity must be finite");
  }
  if (options.base == FloatingBase::kPlanar && options.gravity_W.y() != 0.0) {
    throw ModelError(Code::kBadOption, "gravity",
                     "a planar base moves in the x-z plane: gravity must have no y component");
  }
  checkUrdfTree(urdf_xml);
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(urdf_xml);
  if (!urdf) {
    throw ModelError(Code::kUnparsable, "",
                     "urdfdom rejected the URDF (missing or malformed element)");
  }
  if (!urdf->getRoot()) {
    throw ModelError(Code::kUnparsable, "", "URDF has no links");
  }

  auto model = std::make_shared<Model>();
  model->name = urdf->getName();
  model->base = options.base;
  model->gravity_W = options.gravity_W;
  model->base_link = urdf->getRoot()->name;

  const int base_body = addFloatingBase(*model, model->base_link);
  TreeBuilder(*urdf, *model).visit(*urdf->getRoot(), base_body, Placement<double>::Identity());

  const int moving = static_cast<int>(model->bodies.size()) - base_body;
  if (moving > options.max_bodies) {
    throw ModelError(Code::kTooLarge, model->name,
                     "model has " + std::to_string(moving) + " moving bodies, over the limit of " +
                         std::to_string(options.max_bodies));
  }
  checkInertias(*model, base_body);
  if (model->base == FloatingBase::kPlanar) checkPlanar(*model, base_body);
  assignCoordinates(*model);
  classifyJoints(*model);
  for (const Body& b : model->bodies) model->total_mass += b.inertia_B.m;

  for (const ContactSpec& spec : options.contacts) {
    const int link = model->linkIndex(spec.link);
    if (link < 0) {
      throw ModelError(Code::kUnknownLink, spec.link,
                       "contact '" + spec.name + "' is on unknown link '" + spec.link + "'");
    }
    if (model->contactIndex(spec.name) >= 0) {
      throw ModelError(Code::kBadOption, spec.name,
                       "contact name '" + spec.name + "' is used twice");
    }
    const LinkFrame& frame = model->links[link];
    model->contacts.push_back(
        {spec.name, spec.link, frame.body, frame.bodyMlink.R * spec.point_L + frame.bodyMlink.p});
  }
  return model;
}

}  // namespace gaitopt
