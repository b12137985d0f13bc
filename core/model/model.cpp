#include "core/model/model.hpp"

#include <algorithm>

#include "core/model/model_error.hpp"

namespace gaitopt {
namespace {

template <typename Range, typename Name>
int indexOf(const Range& range, const std::string& name, Name name_of) {
  const auto it = std::find_if(range.begin(), range.end(),
                               [&](const auto& item) { return name_of(item) == name; });
  return it == range.end() ? -1 : static_cast<int>(it - range.begin());
}

}  // namespace

int Model::coordinateIndex(const std::string& name) const {
  return indexOf(coordinate_names, name, [](const std::string& s) { return s; });
}

int Model::contactIndex(const std::string& name) const {
  return indexOf(contacts, name, [](const ContactPoint& c) { return c.name; });
}

int Model::linkIndex(const std::string& name) const {
  return indexOf(links, name, [](const LinkFrame& l) { return l.name; });
}

int Model::requireCoordinateIndex(const std::string& name) const {
  const int i = coordinateIndex(name);
  if (i < 0) {
    throw ModelError(ModelError::Code::kUnknownJoint, name,
                     "model '" + this->name + "' has no joint or coordinate '" + name + "'");
  }
  return i;
}

int Model::requireContactIndex(const std::string& name) const {
  const int i = contactIndex(name);
  if (i < 0) {
    throw ModelError(ModelError::Code::kUnknownContact, name,
                     "model '" + this->name + "' has no contact point '" + name + "'");
  }
  return i;
}

}  // namespace gaitopt
