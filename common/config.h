#pragma once

// Plain-struct configuration loaded from YAML with validation.
//
// A config struct lists its fields once, in a `template <class V> void Visit(V& v)` member:
//   v.Field("trees", trees, Range{1, 200});
//   v.Section("fruit", fruit);
// The same list drives loading (ConfigReader: unknown keys, wrong types and out-of-range values
// throw ConfigError naming the source, the key path and the value) and dumping (ConfigWriter).

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/enum_names.h"

namespace pomona {

// Bad configuration input; the message names the file (or --set), the key path and the value.
class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A closed interval of values, written [lo, hi] in YAML; lo <= hi is enforced.
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  double mid() const { return 0.5 * (lo + hi); }
};

// Accepted range of a numeric field (inclusive).
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

class ConfigReader {
 public:
  // `origins` maps key paths set from the command line to their "--set ..." text, so errors
  // name where a value came from.
  ConfigReader(std::string source, std::map<std::string, std::string> origins = {});

  // Loads `node` into `s` (a struct with a Visit member). Throws ConfigError.
  template <class S>
  void Read(const YAML::Node& node, S& s) {
    if (node && !node.IsNull() && !node.IsMap()) Fail("", "the file must hold a mapping of keys");
    Enter("", node);
    s.Visit(*this);
    Leave();
  }

  void Field(const char* key, double& v, Range r = {});
  void Field(const char* key, int& v, Range r = {});
  void Field(const char* key, std::uint64_t& v);
  void Field(const char* key, bool& v);
  void Field(const char* key, std::string& v, const std::vector<std::string>& choices = {});
  void Field(const char* key, Interval& v, Range r = {});
  void Field(const char* key, std::vector<double>& v, Range r = {});
  // An enum with EnumNames: one of its names.
  template <class E, std::enable_if_t<HasEnumNames<E>::value, int> = 0>
  void Field(const char* key, E& v) {
    std::string text = ToString(v);
    Field(key, text, EnumNameList<E>());
    ParseEnum(text, v);
  }

  template <class S>
  void Section(const char* key, S& s) {
    const YAML::Node child = Child(key);
    if (!child || child.IsNull()) return;
    if (!child.IsMap()) Fail(key, "'" + Text(child) + "' must be a mapping of keys");
    Enter(key, child);
    s.Visit(*this);
    Leave();
  }

 private:
  struct Frame {
    std::string path;
    YAML::Node node;
    std::set<std::string> seen;
  };
  YAML::Node Child(const char* key);
  void Enter(const std::string& key, const YAML::Node& node);
  void Leave();
  std::string PathOf(const std::string& key) const;
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;
  double Number(const char* key, const YAML::Node& n, Range r);
  static std::string Text(const YAML::Node& n);

  std::string source_;
  std::map<std::string, std::string> origins_;
  std::vector<Frame> stack_;
};

// Dumps a config struct to a YAML node (the effective configuration, for reports and --print).
class ConfigWriter {
 public:
  template <class S>
  YAML::Node Write(S& s) {
    stack_.assign(1, YAML::Node(YAML::NodeType::Map));
    s.Visit(*this);
    return stack_.front();
  }
  void Field(const char* key, double v, Range = {}) { stack_.back()[key] = Shortest(v); }
  void Field(const char* key, int v, Range = {}) { stack_.back()[key] = v; }
  void Field(const char* key, std::uint64_t v) { stack_.back()[key] = v; }
  void Field(const char* key, bool v) { stack_.back()[key] = v; }
  void Field(const char* key, const std::string& v, const std::vector<std::string>& = {}) {
    stack_.back()[key] = v;
  }
  void Field(const char* key, const Interval& v, Range = {});
  void Field(const char* key, const std::vector<double>& v, Range = {});
  template <class E, std::enable_if_t<HasEnumNames<E>::value, int> = 0>
  void Field(const char* key, E v) {
    stack_.back()[key] = ToString(v);
  }
  template <class S>
  void Section(const char* key, S& s) {
    stack_.emplace_back(YAML::NodeType::Map);
    s.Visit(*this);
    YAML::Node done = stack_.back();
    stack_.pop_back();
    stack_.back()[key] = done;
  }

 private:
  // The shortest decimal text that reads back as the same double.
  static std::string Shortest(double v);
  std::vector<YAML::Node> stack_;
};

// Parses "key.path=value" and stores value (parsed as YAML) at that path in `root`, creating
// mappings on the way. Throws ConfigError for a malformed override.
void ApplyOverride(YAML::Node& root, const std::string& assignment);

}  // namespace pomona
