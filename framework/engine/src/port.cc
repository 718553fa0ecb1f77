#include "fusegraph/port.hpp"

#include <charconv>

namespace fusegraph {

std::string PortType::component(int i) const {
  if (i >= 0 && i < static_cast<int>(components.size())) return components[i];
  return std::to_string(i);
}

namespace types {
const PortType kScalar{"scalar", 1, {}};
const PortType kFlag{"flag", 1, {}};
const PortType kVector3{"vector3", 3, {"x", "y", "z"}};
const PortType kEuler{"euler", 3, {"roll", "pitch", "yaw"}};
const PortType kQuaternion{"quaternion", 4, {"w", "x", "y", "z"}};
const PortType kImu{"imu", 7, {"gx", "gy", "gz", "ax", "ay", "az", "temp"}};
const PortType kAny{"any", 0, {}};

PortType vector(int n) { return {"vector<" + std::to_string(n) + ">", n, {}}; }

PortType covariance(int n) {
  PortType t{"covariance<" + std::to_string(n) + ">", n * n, {}};
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) t.components.push_back(std::to_string(i) + std::to_string(j));
  }
  return t;
}

namespace {
// "vector<5>" -> 5 for prefix "vector<"; 0 when it does not match.
int bracketed(std::string_view name, std::string_view prefix) {
  if (name.size() <= prefix.size() + 1 || name.substr(0, prefix.size()) != prefix ||
      name.back() != '>') {
    return 0;
  }
  int n = 0;
  const char* b = name.data() + prefix.size();
  const char* e = name.data() + name.size() - 1;
  auto [p, ec] = std::from_chars(b, e, n);
  return (ec == std::errc() && p == e && n > 0 && n <= 4096) ? n : 0;
}
}  // namespace

PortType by_name(std::string_view name) {
  for (const PortType* t : {&kScalar, &kFlag, &kVector3, &kEuler, &kQuaternion, &kImu}) {
    if (t->name == name) return *t;
  }
  if (int n = bracketed(name, "vector<")) return vector(n);
  if (int n = bracketed(name, "covariance<")) return covariance(n);
  return {std::string(name), 0, {}};
}
}  // namespace types

namespace detail {
const PortValue* unconnected_value() {
  static const PortValue value{};
  return &value;
}
}  // namespace detail

}  // namespace fusegraph
