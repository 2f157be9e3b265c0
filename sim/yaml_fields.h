// Reading and writing parameter structs (their visit_fields lists, config/fields.h) as YAML.
// The reader is strict: a key that is not a field, a value of the wrong type and a value out of
// range are errors naming the file, line, key and the allowed range.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "config/fields.h"

namespace roverloop::sim {

// Bad scenario input: the message names file, line, key and the fix.
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(const std::string& what) : std::runtime_error(what) {}
};

// Where a node came from, for messages: "file.yaml:12" or "--set world.rocks.k".
std::string where(const std::string& file, const YAML::Node& node);

class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string file, std::string prefix)
      : node_(node), file_(std::move(file)), prefix_(std::move(prefix)) {}

  template <class T>
  void field(const config::FieldSpec& s, T& value) {
    const YAML::Node n = child(s.name);
    if (!n) return;  // keeps the struct's documented default
    if (!n.IsScalar()) fail(n, s.name, "must be a single value");
    if constexpr (std::is_same_v<T, std::string>) {
      value = n.Scalar();
    } else if constexpr (std::is_same_v<T, bool>) {
      const std::string v = n.Scalar();
      if (v == "true" || v == "yes" || v == "on")
        value = true;
      else if (v == "false" || v == "no" || v == "off")
        value = false;
      else
        fail(n, s.name, "must be true or false, got '" + v + "'");
    } else {
      double v = 0;
      try {
        v = n.as<double>();
      } catch (const YAML::Exception&) {
        fail(n, s.name, "must be a number, got '" + n.Scalar() + "'");
      }
      // the range first: a whole number too large for the type is out of range, and only a
      // value within it can be converted to test whether it is whole
      if (!config::in_range(s, v)) fail(n, s.name, "= " + n.Scalar() + " " + config::range_rule(s));
      if constexpr (std::is_integral_v<T>)
        if (v != static_cast<double>(static_cast<long long>(v)))
          fail(n, s.name, "must be a whole number, got " + n.Scalar());
      value = static_cast<T>(v);
    }
  }

  // A preset (config::preset_field): applied when read, before the fields after it.
  template <class Apply>
  void preset(const config::FieldSpec& s, std::string& name, Apply apply) {
    const YAML::Node n = child(s.name);
    if (!n) return;
    if (!n.IsScalar()) fail(n, s.name, "must be a single value");
    if (!apply(n.Scalar()))
      fail(n, s.name, "= '" + n.Scalar() + "' is not a preset; " + std::string(s.doc));
    name = n.Scalar();
  }

  template <class S>
  void group(const char* name, S& sub) {
    const YAML::Node n = child(name);
    if (!n) return;
    if (!n.IsMap()) fail(n, name, "must be a mapping of keys");
    YamlReader inner(n, file_, path(name));
    visit_fields(sub, inner);
    inner.finish();
  }

  template <class S>
  void list(const char* name, std::vector<S>& items) {
    const YAML::Node n = child(name);
    if (!n) return;
    if (!n.IsSequence()) fail(n, name, "must be a list");
    items.clear();
    for (size_t i = 0; i < n.size(); ++i) {
      if (!n[i].IsMap()) fail(n[i], name, "items must be mappings of keys");
      S item{};
      YamlReader inner(n[i], file_, path(name) + "[" + std::to_string(i) + "]");
      visit_fields(item, inner);
      inner.finish();
      items.push_back(item);
    }
  }

  // Every key of the mapping must have been a field: throws on the first that was not.
  void finish() const;

 private:
  YAML::Node child(const char* name) {
    seen_.insert(name);
    return node_[name];
  }
  std::string path(const std::string& name) const {
    return prefix_.empty() ? name : prefix_ + "." + name;
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key,
                         const std::string& what) const {
    throw ScenarioError(where(file_, n) + ": " + path(key) + " " + what);
  }

  YAML::Node node_;
  std::string file_, prefix_;
  std::set<std::string> seen_;
};

// Emits the fields as a YAML mapping (for --dump-config and meta files).
class YamlWriter {
 public:
  explicit YamlWriter(YAML::Emitter& out) : out_(out) {}
  template <class T>
  void field(const config::FieldSpec& s, const T& value) {
    out_ << YAML::Key << s.name << YAML::Value;
    if constexpr (std::is_same_v<T, bool>)
      out_ << (value ? "true" : "false");
    else
      out_ << value;
    if (*s.doc)
      out_ << YAML::Comment(std::string(s.doc) + (*s.unit ? std::string(", ") + s.unit : ""));
  }
  template <class S>
  void group(const char* name, S& sub) {
    out_ << YAML::Key << name << YAML::Value << YAML::BeginMap;
    visit_fields(sub, *this);
    out_ << YAML::EndMap;
  }
  template <class S>
  void list(const char* name, std::vector<S>& items) {
    out_ << YAML::Key << name << YAML::Value << YAML::BeginSeq;
    for (S& item : items) {
      out_ << YAML::BeginMap;
      visit_fields(item, *this);
      out_ << YAML::EndMap;
    }
    out_ << YAML::EndSeq;
  }

 private:
  YAML::Emitter& out_;
};

}  // namespace roverloop::sim
