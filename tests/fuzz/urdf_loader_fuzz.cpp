// The URDF loader (core: parseUrdf, from a string) on any bytes: a Model whose indices agree
// with each other and whose mass matrix can be formed, or a ModelError. Each accepted URDF is
// loaded three ways: on the planar base, on the free base, and on the free base with contact
// points on its first and last links.
#include <console_bridge/console.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/dynamics/crba.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/workspace.hpp"
#include "core/model/urdf_parser.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

using gaitopt::fuzz::check;

// The cross-references a Model's users index with, all in range and consistent.
void checkModel(const gaitopt::Model& m) {
  check(m.nq == m.n_actuated + m.n_orientation + m.n_position, "nq");
  check(static_cast<int>(m.coordinate_names.size()) == m.nq, "coordinate_names");
  check(static_cast<int>(m.body_of_coordinate.size()) == m.nq, "body_of_coordinate");
  const int nb = static_cast<int>(m.bodies.size());
  for (int c = 0; c < m.nq; ++c) {
    const int b = m.body_of_coordinate[c];
    check(b >= 0 && b < nb, "coordinate " + m.coordinate_names[c] + " has no body");
    check(m.bodies[b].coordinate == c, "body " + m.bodies[b].link_name + " has another coordinate");
  }
  for (int i = 0; i < nb; ++i) {
    check(m.bodies[i].parent >= -1 && m.bodies[i].parent < i, "a parent after its child");
    check(m.bodies[i].coordinate >= 0 && m.bodies[i].coordinate < m.nq, "a body's coordinate");
  }
  // The ancestor lists the factorisation of H walks: each body's parent chain.
  check(static_cast<int>(m.ancestors_begin.size()) == nb + 1 && m.ancestors_begin[0] == 0 &&
            m.ancestors_begin[nb] == static_cast<int>(m.ancestor_coordinates.size()),
        "ancestors_begin");
  for (int i = 0; i < nb; ++i) {
    int p = m.ancestors_begin[i];
    for (int j = m.bodies[i].parent; j >= 0; j = m.bodies[j].parent, ++p) {
      check(p < m.ancestors_begin[i + 1] && m.ancestor_coordinates[p] == m.bodies[j].coordinate,
            "body " + m.bodies[i].link_name + "'s ancestor list");
    }
    check(p == m.ancestors_begin[i + 1], "body " + m.bodies[i].link_name + "'s ancestor count");
  }
  for (const gaitopt::LinkFrame& l : m.links) check(l.body >= 0 && l.body < nb, "a link's body");
  for (const gaitopt::ContactPoint& c : m.contacts)
    check(c.body >= 0 && c.body < nb, "a contact's body");
  check(std::isfinite(m.total_mass) && m.total_mass > 0.0, "total mass");
}

// Loads and, when accepted, checks the model and forms H(q = 0).
std::shared_ptr<const gaitopt::Model> load(const std::string& xml,
                                           const gaitopt::ModelOptions& options) {
  std::shared_ptr<const gaitopt::Model> model;
  try {
    model = gaitopt::parseUrdf(xml, options);
  } catch (const gaitopt::ModelError&) {
    return nullptr;
  }
  check(model != nullptr, "parseUrdf returned null");
  checkModel(*model);
  gaitopt::Workspace ws(*model);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(model->nq);
  gaitopt::forwardKinematics(*model, ws, q);
  const Eigen::MatrixXd& H = gaitopt::crba(*model, ws, q);
  check(H.rows() == model->nq && H.cols() == model->nq, "H's size");
  return model;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // urdfdom reports every rejected URDF on stderr; the ModelError says it already.
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  gaitopt::ModelOptions planar;
  load(xml, planar);
  gaitopt::ModelOptions free_base;
  free_base.base = gaitopt::FloatingBase::kFree;
  const auto model = load(xml, free_base);
  if (model == nullptr) return 0;
  free_base.contacts = {{"left_foot", model->links.front().name, Eigen::Vector3d(0.0, 0.0, -0.1)},
                        {"right_foot", model->links.back().name, Eigen::Vector3d(0.0, 0.1, 0.0)}};
  const auto with_feet = load(xml, free_base);
  check(with_feet != nullptr && with_feet->contacts.size() == 2, "contacts on its own links");
  return 0;
}
