// Scenario files: YAML, loaded in layers — the structs' defaults, then the file, then
// `--set path.to.field=value` overrides — and read strictly through the field lists.
#pragma once

#include <string>
#include <vector>

#include "sim/yaml_fields.h"

namespace roverloop::sim {

// Parses the text of one YAML file strictly: a syntax error, a second document ('---') and a
// key repeated in one mapping are ScenarioErrors naming `file` and the line. An empty text is
// an empty mapping.
YAML::Node parse_yaml_document(const std::string& text, const std::string& file);

// Throws ScenarioError at the second of two equal keys in any mapping of the tree, and for a
// tree of more than 200000 nodes (aliases that expand).
void check_unique_keys(const YAML::Node& node, const std::string& file);

// One file of a scenario's base chain, as parsed (its `base:` key removed).
struct ScenarioLayer {
  std::string file;
  YAML::Node root;
};

// The file and its bases (`base: other.yaml`, relative to the file's folder), the deepest base
// first. Throws ScenarioError naming the file and line for a missing base, a loop and a chain
// more than 8 deep, and for any file's YAML syntax.
std::vector<ScenarioLayer> load_layers(const std::string& path);

// The layers laid over each other as JSON merge patches (mappings merge key by key, a null
// removes what a base set, anything else replaces), then the overrides ("a.b.c=value") on top.
// Throws ScenarioError naming the override.
YAML::Node apply_overrides(const std::vector<ScenarioLayer>& layers,
                           const std::vector<std::string>& overrides);

// load_layers, then apply_overrides.
YAML::Node load_layered(const std::string& path, const std::vector<std::string>& overrides);

// Reads a whole scenario struct from the layered tree; unknown keys anywhere are errors.
template <class S>
S read_scenario(const YAML::Node& root, const std::string& file) {
  if (!root.IsMap()) throw ScenarioError(file + ": a scenario is a YAML mapping of sections");
  S s{};
  YamlReader reader(root, file, "");
  visit_fields(s, reader);
  reader.finish();
  return s;
}

// A scenario file and its bases read strictly: each base alone first, so that an error in a
// base names the base's file and line, then the layers merged with the overrides on top.
template <class S>
S read_layered(const std::string& path, const std::vector<std::string>& overrides) {
  const std::vector<ScenarioLayer> layers = load_layers(path);
  for (size_t i = 0; i + 1 < layers.size(); ++i) read_scenario<S>(layers[i].root, layers[i].file);
  return read_scenario<S>(apply_overrides(layers, overrides), path);
}

// The fully resolved scenario as YAML, every field with its doc as a comment.
template <class S>
std::string dump_scenario(S s) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  YamlWriter writer(out);
  visit_fields(s, writer);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace roverloop::sim
