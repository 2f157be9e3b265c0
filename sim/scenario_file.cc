#include "sim/scenario_file.h"

#include <filesystem>

namespace roverloop::sim {

std::string where(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return file + " (a --set override)";
  return file + ":" + std::to_string(m.line + 1);
}

void YamlReader::finish() const {
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (seen_.count(key)) continue;
    std::string allowed;
    for (const std::string& k : seen_) allowed += (allowed.empty() ? "" : ", ") + k;
    throw ScenarioError(where(file_, it->first) + ": unknown key '" + path(key) +
                        "'; allowed here: " + allowed);
  }
}

YAML::Node load_layered(const std::string& path, const std::vector<std::string>& overrides) {
  if (!std::filesystem::exists(path))
    throw ScenarioError(path + ": no such scenario file (scenarios live in scenarios/*.yaml)");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(path + ":" + std::to_string(e.mark.line + 1) +
                        ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(path + ": cannot read: " + e.what());
  }
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  for (const std::string& o : overrides) {
    const size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ScenarioError("--set " + o + ": expected path.to.field=value");
    const std::string key = o.substr(0, eq), value = o.substr(eq + 1);
    // walk (and create) the mapping path; yaml-cpp nodes are handles, so assign via a chain
    std::vector<std::string> parts;
    for (size_t a = 0, b; a <= key.size(); a = b + 1) {
      b = key.find('.', a);
      if (b == std::string::npos) b = key.size();
      parts.push_back(key.substr(a, b - a));
    }
    YAML::Node node = root;
    for (size_t i = 0; i + 1 < parts.size(); ++i) {
      YAML::Node next = node[parts[i]];
      if (next && !next.IsMap())
        throw ScenarioError("--set " + o + ": '" + parts[i] + "' is a value, not a section");
      if (!next) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
      node.reset(node[parts[i]]);
    }
    YAML::Node v;
    try {
      v = YAML::Load(value);
    } catch (const YAML::Exception&) {
      v = YAML::Node(value);
    }
    if (!v || v.IsScalar() || v.IsNull()) v = YAML::Node(value);  // no file mark: "--set"
    node[parts.back()] = v;
  }
  return root;
}

}  // namespace roverloop::sim
