#include "core/model/urdf_parser.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

using testing::biped12;
using testing::fiveLinkRunner;
using Code = ModelError::Code;

TEST(UrdfParser, FiveLinkRunnerCoordinatesAndMasses) {
  const auto model = fiveLinkRunner();
  EXPECT_EQ(model->name, "five_link_runner");
  EXPECT_EQ(model->base_link, "torso");
  EXPECT_EQ(model->coordinate_names,
            (std::vector<std::string>{"left_hip", "left_knee", "right_hip", "right_knee",
                                      "base_pitch", "base_x", "base_z"}));
  EXPECT_EQ(model->n_actuated, 4);
  EXPECT_EQ(model->n_support(), 5);
  EXPECT_EQ(model->contact_dim(), 2);
  EXPECT_DOUBLE_EQ(model->total_mass, 60.0);
  const Body& knee = model->bodies[model->body_of_coordinate[model->coordinateIndex("left_knee")]];
  EXPECT_EQ(knee.link_name, "left_shin");
  EXPECT_DOUBLE_EQ(knee.limits.upper, 2.5);
  EXPECT_DOUBLE_EQ(knee.limits.effort, 150.0);
  EXPECT_DOUBLE_EQ(knee.limits.velocity, 20.0);
  EXPECT_TRUE(knee.limits.has_position_limits);
  // Slender rod: pitch inertia m L^2 / 12 about the centre, the centre 0.15 m below the knee.
  EXPECT_NEAR(knee.inertia_B.inertiaAboutCom()(1, 1), 10.0 * 0.09 / 12.0, 1e-15);
  EXPECT_TRUE(knee.inertia_B.com().isApprox(Eigen::Vector3d(0, 0, -0.15), 1e-15));
  const ContactPoint& foot = model->contacts[model->contactIndex("right_foot")];
  EXPECT_EQ(model->bodies[foot.body].link_name, "right_shin");
  EXPECT_TRUE(foot.point_B.isApprox(Eigen::Vector3d(0, 0, -0.3)));
}

TEST(UrdfParser, Biped12FreeBaseAndFixedJointMerging) {
  const auto model = biped12();
  EXPECT_EQ(model->n_actuated, 12);
  EXPECT_EQ(model->nq, 18);
  EXPECT_EQ(model->contact_dim(), 3);
  const std::vector<std::string> base(model->coordinate_names.end() - 6,
                                      model->coordinate_names.end());
  EXPECT_EQ(base, (std::vector<std::string>{"base_yaw", "base_pitch", "base_roll", "base_x",
                                            "base_y", "base_z"}));
  EXPECT_EQ(model->coordinate_names[0], "left_hip_yaw");
  EXPECT_NEAR(model->total_mass, 60.0, 1e-12);
  // The torso is merged into the pelvis body: 12 joint bodies + the base body.
  EXPECT_EQ(model->bodies.size(), 6u + 12u);
  const LinkFrame& torso = model->links[model->linkIndex("torso")];
  EXPECT_EQ(model->bodies[torso.body].link_name, "pelvis");
  EXPECT_TRUE(torso.bodyMlink.p.isApprox(Eigen::Vector3d(0, 0, 0.05)));
  const Body& pelvis = model->bodies[torso.body];
  EXPECT_NEAR(pelvis.inertia_B.m, 24.0, 1e-12);
  // A foot's ancestors, parent first: its leg's joints, then the base coordinates.
  const int foot = model->body_of_coordinate[model->coordinateIndex("left_ankle_roll")];
  const std::vector<int> ancestors(
      model->ancestor_coordinates.begin() + model->ancestors_begin[foot],
      model->ancestor_coordinates.begin() + model->ancestors_begin[foot + 1]);
  std::vector<int> expected;
  for (const char* name :
       {"left_ankle_pitch", "left_knee", "left_hip_pitch", "left_hip_roll", "left_hip_yaw",
        "base_roll", "base_pitch", "base_yaw", "base_z", "base_y", "base_x"}) {
    expected.push_back(model->coordinateIndex(name));
  }
  EXPECT_EQ(ancestors, expected);
}

// Combining the inertias of fixed links must equal the inertia of the rigid union computed
// by hand: masses add, centres of mass average, tensors shift by the parallel-axis theorem.
TEST(UrdfParser, MergedInertiaIsExact) {
  const std::string urdf = R"(<robot name="merge">
    <link name="a"><inertial><origin xyz="0.1 0 0"/><mass value="2"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
    <link name="b"><inertial><origin xyz="0 0.2 0" rpy="0 0 1.5707963267948966"/><mass value="3"/>
      <inertia ixx="0.4" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.6"/></inertial></link>
    <joint name="ab" type="fixed"><parent link="a"/><child link="b"/>
      <origin xyz="0 0 0.5"/></joint>
  </robot>)";
  const auto model = parseUrdf(urdf, ModelOptions{FloatingBase::kFree, {}, {0, 0, -9.81}, 64});
  ASSERT_EQ(model->bodies.size(), 6u);
  const spatial::Inertia& I = model->bodies.back().inertia_B;
  const Eigen::Vector3d ca(0.1, 0, 0), cb(0, 0.2, 0.5);
  const Eigen::Vector3d c = (2 * ca + 3 * cb) / 5;
  EXPECT_NEAR(I.m, 5.0, 1e-15);
  EXPECT_TRUE(I.com().isApprox(c, 1e-14));
  auto shift = [](double m, const Eigen::Vector3d& d) {
    return m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  // b's tensor is rotated by 90 degrees about z: its x and y moments swap.
  const Eigen::Matrix3d Ib = Eigen::Vector3d(0.5, 0.4, 0.6).asDiagonal();
  const Eigen::Matrix3d expected = Eigen::Matrix3d(Eigen::Vector3d(0.1, 0.2, 0.3).asDiagonal()) +
                                   shift(2, ca - c) + Ib + shift(3, cb - c);
  EXPECT_TRUE(I.inertiaAboutCom().isApprox(expected, 1e-12)) << I.inertiaAboutCom();
}

// The error a URDF gets, with its code and subject.
struct BadUrdf {
  const char* what;
  std::string urdf;
  ModelOptions options;
  Code code;
  std::string subject;
  std::string message_part;
};

const char* kLink = R"(<link name="%s"><inertial><mass value="1"/>
  <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>)";

std::string link(const std::string& name) {
  std::string s = kLink;
  return s.replace(s.find("%s"), 2, name);
}
std::string joint(const std::string& name, const std::string& parent, const std::string& child,
                  const std::string& type = "continuous", const std::string& axis = "0 1 0") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/><axis xyz=\"" + axis + "\"/></joint>";
}
std::string robot(const std::string& body) { return "<robot name=\"r\">" + body + "</robot>"; }

class UrdfErrors : public ::testing::TestWithParam<BadUrdf> {};

TEST_P(UrdfErrors, NameTheProblem) {
  const BadUrdf& c = GetParam();
  try {
    parseUrdf(c.urdf, c.options);
    FAIL() << c.what << ": no error";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.code(), c.code) << c.what << ": " << e.what();
    EXPECT_EQ(e.subject(), c.subject) << c.what << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(c.message_part), std::string::npos)
        << c.what << ": '" << e.what() << "' lacks '" << c.message_part << "'";
  }
}

ModelOptions planar() { return ModelOptions{}; }
ModelOptions withContact(const std::string& link) {
  ModelOptions o;
  o.contacts = {{"foot", link, Eigen::Vector3d::Zero()}};
  return o;
}
ModelOptions sidewaysGravity() {
  ModelOptions o;
  o.gravity_W = {0.0, -9.81, 0.0};
  return o;
}
ModelOptions maxBodies(int n) {
  ModelOptions o;
  o.max_bodies = n;
  return o;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, UrdfErrors,
    ::testing::Values(
        BadUrdf{"not xml", "<robot name='r'><link name='a'>", planar(), Code::kUnparsable, "",
                "not well-formed XML"},
        BadUrdf{"no robot", "<robbot/>", planar(), Code::kUnparsable, "", "no <robot>"},
        BadUrdf{"two roots", robot(link("a") + link("b")), planar(), Code::kSeveralRoots, "a",
                "several root links"},
        BadUrdf{"two parents",
                robot(link("a") + link("b") + link("c") + joint("j1", "a", "c") +
                      joint("j2", "b", "c")),
                planar(), Code::kLoop, "c", "two parent joints"},
        BadUrdf{"cycle",
                robot(link("a") + link("b") + joint("j1", "a", "b") + joint("j2", "b", "a")),
                planar(), Code::kLoop, "", "loop"},
        BadUrdf{"loop below the root",
                robot(link("a") + link("b") + link("c") + joint("j1", "a", "b") +
                      joint("j2", "b", "c") + joint("j3", "c", "b")),
                planar(), Code::kLoop, "b", "two parent joints"},
        BadUrdf{"detached loop",
                robot(link("a") + link("b") + link("c") + joint("j1", "b", "c") +
                      joint("j2", "c", "b")),
                planar(), Code::kLoop, "b", "loop of joints apart from the root"},
        BadUrdf{"joint to unknown link", robot(link("a") + joint("j1", "a", "ghost")), planar(),
                Code::kUnknownLink, "ghost", "unknown link 'ghost'"},
        BadUrdf{"contact on unknown link", robot(link("a") + link("b") + joint("j", "a", "b")),
                withContact("shin"), Code::kUnknownLink, "shin", "unknown link 'shin'"},
        BadUrdf{"massless moving body",
                robot(link("a") + "<link name=\"b\"/>" + joint("j", "a", "b")), planar(),
                Code::kBadInertia, "b", "zero mass"},
        BadUrdf{"inertia not positive definite",
                robot(link("a") + R"(<link name="b"><inertial><mass value="1"/>
                  <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="-0.1"/></inertial></link>)" +
                      joint("j", "a", "b")),
                planar(), Code::kBadInertia, "b", "not positive definite"},
        BadUrdf{"too many bodies",
                robot(link("a") + link("b") + link("c") + joint("j1", "a", "b") +
                      joint("j2", "b", "c")),
                maxBodies(2), Code::kTooLarge, "r", "over the limit of 2"},
        BadUrdf{"revolute without limit",
                robot(link("a") + link("b") + joint("hip", "a", "b", "revolute")), planar(),
                Code::kUnparsable, "hip", "needs a <limit> element"},
        BadUrdf{"out of plane",
                robot(link("a") + link("b") + joint("hip", "a", "b", "continuous", "1 0 0")),
                planar(), Code::kNotPlanar, "hip", "out of the x-z plane"},
        BadUrdf{"gravity out of the plane", robot(link("a")), sidewaysGravity(), Code::kBadOption,
                "gravity", "no y component"},
        BadUrdf{"floating joint", robot(link("a") + link("b") + joint("j", "a", "b", "floating")),
                planar(), Code::kUnsupportedJoint, "j", "unsupported type"},
        BadUrdf{"joint named like a base coordinate",
                robot(link("a") + link("b") + joint("base_x", "a", "b")), planar(),
                Code::kUnsupportedJoint, "base_x", "name of a floating-base coordinate"}),
    [](const ::testing::TestParamInfo<BadUrdf>& info) {
      std::string name = info.param.what;
      for (char& ch : name) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
      return name;
    });

TEST(UrdfParser, ContinuousJointHasNoPositionLimits) {
  const auto model = parseUrdf(robot(link("a") + link("b") + joint("j", "a", "b")), planar());
  EXPECT_FALSE(model->bodies.back().limits.has_position_limits);
}

TEST(UrdfParser, UnknownNamesGiveMinusOne) {
  const auto model = fiveLinkRunner();
  EXPECT_EQ(model->coordinateIndex("elbow"), -1);
  EXPECT_EQ(model->contactIndex("hand"), -1);
  EXPECT_EQ(model->linkIndex("head"), -1);
}

TEST(UrdfParser, RequiredNamesThrowNamingThem) {
  const auto model = fiveLinkRunner();
  EXPECT_EQ(model->requireCoordinateIndex("right_knee"), 3);
  try {
    model->requireCoordinateIndex("elbow");
    FAIL() << "no error";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.code(), Code::kUnknownJoint);
    EXPECT_EQ(e.subject(), "elbow");
  }
  try {
    model->requireContactIndex("hand");
    FAIL() << "no error";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.code(), Code::kUnknownContact);
    EXPECT_EQ(e.subject(), "hand");
  }
}

}  // namespace
}  // namespace gaitopt
