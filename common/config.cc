#include "common/config.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace pomona {
namespace {

std::string FormatNumber(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

std::string RangeText(Range r) {
  return "[" + FormatNumber(r.min) + ", " + FormatNumber(r.max) + "]";
}

}  // namespace

ConfigReader::ConfigReader(std::string source, std::map<std::string, std::string> origins)
    : source_(std::move(source)), origins_(std::move(origins)) {}

std::string ConfigReader::Text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

std::string ConfigReader::PathOf(const std::string& key) const {
  const std::string& base = stack_.empty() ? std::string() : stack_.back().path;
  if (key.empty()) return base;
  return base.empty() ? key : base + "." + key;
}

void ConfigReader::Fail(const std::string& key, const std::string& what) const {
  const std::string path = PathOf(key);
  const auto origin = origins_.find(path);
  const std::string where = origin != origins_.end() ? origin->second : source_;
  throw ConfigError(where + ": " + (path.empty() ? "" : path + ": ") + what);
}

void ConfigReader::Enter(const std::string& key, const YAML::Node& node) {
  stack_.push_back(Frame{PathOf(key), node, {}});
}

void ConfigReader::Leave() {
  Frame& f = stack_.back();
  if (f.node && f.node.IsMap()) {
    for (const auto& kv : f.node) {
      const std::string key = kv.first.Scalar();
      if (f.seen.count(key) == 0) {
        std::string known;
        for (const auto& k : f.seen) known += (known.empty() ? "" : ", ") + k;
        Fail(key, "unknown key (known keys here: " + known + ")");
      }
    }
  }
  stack_.pop_back();
}

YAML::Node ConfigReader::Child(const char* key) {
  Frame& f = stack_.back();
  f.seen.insert(key);
  if (!f.node || !f.node.IsMap()) return YAML::Node();
  return f.node[key];
}

double ConfigReader::Number(const char* key, const YAML::Node& n, Range r) {
  double x = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, x) || !std::isfinite(x)) {
    Fail(key, "'" + Text(n) + "' is not a number");
  }
  if (x < r.min || x > r.max) {
    Fail(key, FormatNumber(x) + " is out of range " + RangeText(r));
  }
  return x;
}

void ConfigReader::Field(const char* key, double& v, Range r) {
  const YAML::Node n = Child(key);
  if (n && !n.IsNull()) v = Number(key, n, r);
}

void ConfigReader::Field(const char* key, int& v, Range r) {
  const YAML::Node n = Child(key);
  if (!n || n.IsNull()) return;
  long long x = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, x)) {
    Fail(key, "'" + Text(n) + "' is not an integer");
  }
  if (x < r.min || x > r.max) Fail(key, std::to_string(x) + " is out of range " + RangeText(r));
  v = static_cast<int>(x);
}

void ConfigReader::Field(const char* key, std::uint64_t& v) {
  const YAML::Node n = Child(key);
  if (!n || n.IsNull()) return;
  // yaml-cpp accepts "-1" for unsigned types by wrapping; reject signs explicitly.
  if (!n.IsScalar() || n.Scalar().empty() || n.Scalar()[0] == '-' ||
      !YAML::convert<std::uint64_t>::decode(n, v)) {
    Fail(key, "'" + Text(n) + "' is not a non-negative integer");
  }
}

void ConfigReader::Field(const char* key, bool& v) {
  const YAML::Node n = Child(key);
  if (!n || n.IsNull()) return;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
    Fail(key, "'" + Text(n) + "' is not true or false");
  }
}

void ConfigReader::Field(const char* key, std::string& v, const std::vector<std::string>& choices) {
  const YAML::Node n = Child(key);
  if (!n || n.IsNull()) return;
  if (!n.IsScalar()) Fail(key, "'" + Text(n) + "' is not a string");
  if (!choices.empty()) {
    bool ok = false;
    std::string list;
    for (const auto& c : choices) {
      ok = ok || c == n.Scalar();
      list += (list.empty() ? "" : ", ") + c;
    }
    if (!ok) Fail(key, "'" + n.Scalar() + "' is not one of: " + list);
  }
  v = n.Scalar();
}

void ConfigReader::Field(const char* key, Interval& v, Range r) {
  const YAML::Node n = Child(key);
  if (!n || n.IsNull()) return;
  if (!n.IsSequence() || n.size() != 2) Fail(key, "'" + Text(n) + "' is not a pair [lo, hi]");
  const double lo = Number(key, n[0], r);
  const double hi = Number(key, n[1], r);
  if (lo > hi) Fail(key, "'" + Text(n) + "' has lo > hi");
  v = Interval{lo, hi};
}

void ConfigReader::Field(const char* key, std::vector<double>& v, Range r) {
  const YAML::Node n = Child(key);
  if (!n || n.IsNull()) return;
  if (!n.IsSequence()) Fail(key, "'" + Text(n) + "' is not a list of numbers");
  std::vector<double> out;
  for (const auto& e : n) out.push_back(Number(key, e, r));
  v = std::move(out);
}

std::string ConfigWriter::Shortest(double v) {
  char buf[32];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

void ConfigWriter::Field(const char* key, const Interval& v, Range) {
  YAML::Node pair(YAML::NodeType::Sequence);
  pair.push_back(Shortest(v.lo));
  pair.push_back(Shortest(v.hi));
  pair.SetStyle(YAML::EmitterStyle::Flow);
  stack_.back()[key] = pair;
}

void ConfigWriter::Field(const char* key, const std::vector<double>& v, Range) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (double x : v) list.push_back(Shortest(x));
  list.SetStyle(YAML::EmitterStyle::Flow);
  stack_.back()[key] = list;
}

namespace {

void SetAt(YAML::Node node, const std::vector<std::string>& keys, size_t i,
           const YAML::Node& value) {
  if (i + 1 == keys.size()) {
    node[keys[i]] = value;
    return;
  }
  YAML::Node child = node[keys[i]];
  if (!child || child.IsNull() || !child.IsMap()) {
    node[keys[i]] = YAML::Node(YAML::NodeType::Map);
    child = node[keys[i]];
  }
  SetAt(child, keys, i + 1, value);
}

}  // namespace

void ApplyOverride(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set " + assignment + ": expected key.path=value");
  }
  const std::string path = assignment.substr(0, eq);
  std::vector<std::string> keys;
  std::stringstream ss(path);
  for (std::string k; std::getline(ss, k, '.');) {
    if (k.empty()) throw ConfigError("--set " + assignment + ": empty key in '" + path + "'");
    keys.push_back(k);
  }
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set " + assignment + ": cannot parse value: " + e.msg);
  }
  if (!value || value.IsNull()) throw ConfigError("--set " + assignment + ": empty value");
  if (!root || !root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  SetAt(root, keys, 0, value);
}

}  // namespace pomona
