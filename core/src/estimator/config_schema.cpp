#include "config_schema.hpp"

#include <cmath>
#include <cstdint>
#include <set>
#include <string>

#include <Eigen/LU>

namespace licd::estimator::config_schema {
namespace {

using config::MapReader;

std::int64_t integer_bound(double v) {
  constexpr double kLimit = 1e15;  // inside int64 and exactly representable
  return static_cast<std::int64_t>(std::fmax(-kLimit, std::fmin(kLimit, v)));
}

// The checks that a typed read cannot express.
void check_rotation(MapReader& reader, const std::string& leaf, const Eigen::Matrix3d& R) {
  const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (orth > 1e-5 || R.determinant() < 0) {
    reader.error(leaf, "not a rotation matrix (|R^T R - I| = " + config::format_number(orth) + ")");
  }
}

// One field, read with its current value as the default (an absent key keeps it).
void read_field(MapReader& reader, const std::string& leaf, const Field& f) {
  struct Visitor {
    MapReader& r;
    const std::string& leaf;
    const Field& f;
    void operator()(double* p) const { *p = r.number(leaf, f.min, f.max, *p); }
    void operator()(int* p) const {
      *p = static_cast<int>(r.integer(leaf, integer_bound(f.min), integer_bound(f.max), *p));
    }
    void operator()(bool* p) const { *p = r.boolean(leaf, *p); }
    void operator()(Eigen::Vector3d* p) const {
      const auto v = r.numbers<3>(leaf, f.min, f.max, std::array<double, 3>{(*p)(0), (*p)(1), (*p)(2)});
      *p = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    void operator()(Eigen::Matrix3d* p) const {
      std::array<double, 9> current{};
      for (int i = 0; i < 9; ++i) current[static_cast<std::size_t>(i)] = (*p)(i / 3, i % 3);
      const bool present = r.has(leaf);
      const auto v = r.numbers<9>(leaf, f.min, f.max, current);
      for (int i = 0; i < 9; ++i) (*p)(i / 3, i % 3) = v[static_cast<std::size_t>(i)];
      if (present) check_rotation(r, leaf, *p);
    }
    void operator()(TimeOffsetModel* p) const {
      const std::string current = *p == TimeOffsetModel::kFeatureVelocity ? "feature_velocity" : "clone_jacobian";
      const std::string s = r.choice(leaf, {"clone_jacobian", "feature_velocity"}, current);
      *p = s == "feature_velocity" ? TimeOffsetModel::kFeatureVelocity : TimeOffsetModel::kCloneJacobian;
    }
  };
  std::visit(Visitor{reader, leaf, f}, f.target);
}

// The fields and subsections directly under `section` ("" = the top level); the reader reports
// every key that is neither as unknown.
void read_section(MapReader& reader, const std::string& section, const std::vector<Field>& fields) {
  const std::string head = section.empty() ? "" : section + ".";
  std::set<std::string> subsections;
  for (const Field& f : fields) {
    if (f.key.rfind(head, 0) != 0) continue;
    const std::string rest = f.key.substr(head.size());
    const auto dot = rest.find('.');
    if (dot == std::string::npos) {
      read_field(reader, rest, f);
    } else {
      subsections.insert(rest.substr(0, dot));
    }
  }
  for (const std::string& name : subsections) {
    MapReader child = reader.child(name);
    read_section(child, head + name, fields);
  }
}

}  // namespace

void walk(const YAML::Node& node, const std::vector<Field>& fields) {
  config::Issues issues;
  {
    MapReader reader(node, "", issues);
    read_section(reader, "", fields);
  }  // the reader reports unknown keys as it goes out of scope
  if (!issues.empty()) throw config::ConfigError(std::move(issues));
}

std::string read_document(const std::string& yaml_text, const std::function<void(const YAML::Node&)>& read) {
  if (const auto problem = config::yaml_text_problem(yaml_text, config::kMaxConfigBytes)) return *problem;
  try {
    read(YAML::Load(yaml_text));
    return {};
  } catch (const config::ConfigError& e) {
    return e.what();
  } catch (const YAML::Exception& e) {
    return std::string("YAML syntax error: ") + e.what();
  }
}

}  // namespace licd::estimator::config_schema
