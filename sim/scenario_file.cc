#include "sim/scenario_file.h"

#include <yaml-cpp/eventhandler.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>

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

namespace {

// A scenario tree is small; a larger one is anchors and aliases that expand (each alias a copy
// of its anchor's tree, nested: exponential), which would take any walk over it out of memory.
constexpr size_t kMaxNodes = 200000;
// A base chain deeper than this is a mistake (or a loop through differently named paths).
constexpr size_t kMaxBaseDepth = 8;
// A scenario nests a few levels; deeper is an alias inside its own anchor (a mapping that holds
// itself), a tree without end that a walk would follow until the stack overflows.
constexpr size_t kMaxNesting = 64;

void check_unique_keys(const YAML::Node& node, const std::string& file, size_t& nodes,
                       size_t depth) {
  if (++nodes > kMaxNodes)
    throw ScenarioError(file + ": more than " + std::to_string(kMaxNodes) +
                        " YAML nodes once anchors and aliases (&name, *name) are expanded; a "
                        "scenario needs no aliases: write the values out");
  if (depth > kMaxNesting)
    throw ScenarioError(where(file, node) + ": nested more than " + std::to_string(kMaxNesting) +
                        " levels deep, which an alias inside its own anchor (&name ... *name) "
                        "does; a scenario needs no aliases: write the values out");
  if (node.IsMap()) {
    std::map<std::string, YAML::Mark> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : "";
      const auto [first, fresh] = seen.emplace(key, it->first.Mark());
      if (!fresh)
        throw ScenarioError(where(file, it->first) + ": key '" + key +
                            "' appears a second time in this mapping (first at line " +
                            std::to_string(first->second.line + 1) + "); keep one of them");
      check_unique_keys(it->second, file, nodes, depth + 1);
    }
  } else if (node.IsSequence()) {
    for (const YAML::Node& item : node) check_unique_keys(item, file, nodes, depth + 1);
  }
}

}  // namespace

void check_unique_keys(const YAML::Node& node, const std::string& file) {
  size_t nodes = 0;
  check_unique_keys(node, file, nodes, 0);
}

namespace {

// yaml-cpp 0.7 loops for ever on some ',' outside [ ] and { } where a value starts ("," alone,
// "- a\n,", "# c\n,", and after a node's tag or anchor: "!t,", "&a ,"). YAML never lets a plain
// value start with ',', so such a comma is refused here, by line, before the parser sees it.
// Quoted text and comments are skipped; a block scalar (| or >) whose line starts with ',' is
// refused too (scenario values are one line).
void refuse_stray_commas(const std::string& text, const std::string& file) {
  int depth = 0, line = 1;
  bool value_start = true;  // only white space or an indicator ("- ", "? ", ": ") since
  char quote = 0;           // the line's start, a '[', '{' or ','
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      if (!quote) value_start = true;
      continue;
    }
    if (quote) {  // inside '...' ('' is a quote, which toggles twice) or "..." (with \ escapes)
      if (quote == '"' && c == '\\')
        ++i;
      else if (c == quote)
        quote = 0;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r') continue;
    if (c == '#' && (i == 0 || std::isspace(static_cast<unsigned char>(text[i - 1])))) {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;  // a comment, to the line's end
      continue;
    }
    const bool next_blank =
        i + 1 >= text.size() || std::isspace(static_cast<unsigned char>(text[i + 1]));
    if (c == ',' && value_start && depth == 0)
      throw ScenarioError(file + ":" + std::to_string(line) +
                          ": a ',' outside [ ] or { } cannot start a value; quote the value "
                          "('...') or remove the comma");
    if (value_start && (c == '!' || c == '&')) {
      // a tag (!t, !!t, !<t>) or an anchor (&a) comes before the value it belongs to, which
      // still starts after it: skip to the name's last character. A name ends at white space
      // or a flow indicator (",[]{}"), a verbatim tag at its '>'.
      const bool verbatim = c == '!' && i + 1 < text.size() && text[i + 1] == '<';
      for (; i + 1 < text.size() && text[i + 1] != '\n'; ++i) {
        const char n = text[i + 1];
        if (verbatim ? text[i] == '>'
                     : std::isspace(static_cast<unsigned char>(n)) ||
                           std::string_view(",[]{}").find(n) != std::string_view::npos)
          break;
      }
      continue;
    }
    if (value_start && (c == '\'' || c == '"')) {
      quote = c;
      value_start = false;
    } else if (c == '[' || c == '{') {
      ++depth;
      value_start = true;
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
      value_start = false;
    } else if (c == ',' && depth > 0) {
      value_start = true;
    } else if ((c == '-' || c == '?' || c == ':') && next_blank) {
      value_start = true;
    } else {
      value_start = false;
    }
  }
}

// Parser events that build nothing: notes where the second document starts, if there is one.
class DocumentCounter : public YAML::EventHandler {
 public:
  int documents = 0;
  YAML::Mark second;

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents == 2) second = mark;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

}  // namespace

YAML::Node parse_yaml_document(const std::string& text, const std::string& file) {
  refuse_stray_commas(text, file);
  // The first document is built (YAML::Load reads one), and the rest of the text only parsed
  // far enough to see whether a second document follows. Not YAML::LoadAll: when yaml-cpp 0.7
  // stops at a token it cannot consume (a stray ',' that refuse_stray_commas does not know),
  // every further document it reports is an empty one at the same place, and LoadAll keeps one
  // node per document, so it never returns and takes memory without bound (about 50 MB a
  // second under AddressSanitizer) until the process runs out.
  YAML::Node root;
  DocumentCounter counter;
  try {
    root = YAML::Load(text);
    std::istringstream in(text);
    YAML::Parser parser(in);
    if (parser.HandleNextDocument(counter)) parser.HandleNextDocument(counter);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(file + ":" + std::to_string(e.mark.line + 1) +
                        ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(file + ": cannot read: " + e.what());
  }
  if (counter.documents > 1) {
    const int line = counter.second.line;
    throw ScenarioError(file + (line >= 0 ? ":" + std::to_string(line + 1) : std::string()) +
                        ": a second YAML document (after '---'); this file holds one: remove "
                        "the separator and what follows, or make it a file of its own");
  }
  if (!root || root.IsNull()) return YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap())
    throw ScenarioError(file + ":" + std::to_string(root.Mark().line + 1) +
                        ": the top level must be a mapping of sections (key: value); is a ':' "
                        "missing its following space?");
  check_unique_keys(root, file);
  return root;
}

namespace {

// A copy of a tree parsed from a --set value without the parser's marks (which would all say
// line 1, and so blame the scenario file's first line); `where` then names the override.
YAML::Node without_marks(const YAML::Node& n) {
  if (n.IsMap()) {
    YAML::Node out(YAML::NodeType::Map);
    for (auto it = n.begin(); it != n.end(); ++it)
      out[it->first.Scalar()] = without_marks(it->second);
    return out;
  }
  if (n.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (const YAML::Node& item : n) out.push_back(without_marks(item));
    return out;
  }
  if (n.IsScalar()) return YAML::Node(n.Scalar());
  return YAML::Node();
}

}  // namespace

namespace {

// What the file system says of `path`, without throwing: a name too long or a folder that
// cannot be searched is the scenario's error, with the system's reason, not the loader's.
std::filesystem::file_status status_of(const std::string& path, const std::string& what) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (ec && st.type() != std::filesystem::file_type::not_found)
    throw ScenarioError(what + ": cannot look at " + path + " (" + ec.message() +
                        "); give a readable file");
  return st;
}

YAML::Node read_yaml_file(const std::string& path) {
  const std::filesystem::file_status st = status_of(path, path);
  if (!std::filesystem::exists(st))
    throw ScenarioError(path + ": no such scenario file (scenarios live in scenarios/*.yaml)");
  if (std::filesystem::is_directory(st))
    throw ScenarioError(path + ": is a folder; give a scenario file in it (e.g. " + path +
                        "/default.yaml)");
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  if (!in.good() && !in.eof())
    throw ScenarioError(path + ": cannot read the scenario file (permissions?)");
  return parse_yaml_document(text, path);
}

// The base chain of `path`, the deepest base first, each tree without its `base:` key.
void collect_layers(const std::string& path, std::vector<ScenarioLayer>& layers,
                    std::vector<std::string>& chain) {
  std::error_code ec;
  std::string canonical = std::filesystem::weakly_canonical(path, ec).string();
  if (ec) canonical = path;  // the read below says what is wrong with it
  for (const std::string& c : chain)
    if (c == canonical)
      throw ScenarioError(path + ": is its own base (through " + chain.back() +
                          "); a base chain must end in a file without base:");
  if (chain.size() >= kMaxBaseDepth)
    throw ScenarioError(path + ": more than " + std::to_string(kMaxBaseDepth) +
                        " bases deep; flatten the chain");
  YAML::Node root = read_yaml_file(path);
  if (const YAML::Node b = root["base"]) {
    if (!b.IsScalar() || b.Scalar().empty())
      throw ScenarioError(where(path, b) +
                          ": base must be one file name, relative to this file's folder");
    std::filesystem::path base = b.Scalar();
    if (base.is_relative()) base = std::filesystem::path(path).parent_path() / base;
    if (!std::filesystem::is_regular_file(status_of(base.string(), where(path, b))))
      throw ScenarioError(where(path, b) + ": base " + b.Scalar() + ": no such file (" +
                          base.string() + "; a base is relative to this file's folder)");
    chain.push_back(canonical);
    collect_layers(base.string(), layers, chain);
    chain.pop_back();
    root.remove("base");
  }
  layers.push_back({path, root});
}

// `over` laid on `under` as a JSON merge patch (RFC 7386): mappings merge key by key, a null
// removes what the layers under it set (back to the default), anything else replaces. In a file
// without a base (`patch` false) a null stays, for the reader to refuse as an empty value.
YAML::Node merge(const YAML::Node& under, const YAML::Node& over, bool patch) {
  if (!under.IsMap() || !over.IsMap()) return over;
  // keys are the parsed key nodes (their marks name the line of an unknown key); yaml-cpp
  // looks node keys up by identity, so each key goes in once, from the layer that sets it
  YAML::Node out(YAML::NodeType::Map);
  for (auto it = under.begin(); it != under.end(); ++it) {
    const YAML::Node above = over[it->first.Scalar()];
    if (!above) out[it->first] = it->second;
  }
  for (auto it = over.begin(); it != over.end(); ++it) {
    const YAML::Node below = under[it->first.Scalar()];
    if (patch && it->second.IsNull()) continue;
    out[it->first] = below ? merge(below, it->second, patch) : it->second;
  }
  return out;
}

}  // namespace

std::vector<ScenarioLayer> load_layers(const std::string& path) {
  std::vector<ScenarioLayer> layers;
  std::vector<std::string> chain;
  collect_layers(path, layers, chain);
  return layers;
}

YAML::Node load_layered(const std::string& path, const std::vector<std::string>& overrides) {
  return apply_overrides(load_layers(path), overrides);
}

YAML::Node apply_overrides(const std::vector<ScenarioLayer>& layers,
                           const std::vector<std::string>& overrides) {
  YAML::Node root(YAML::NodeType::Map);
  for (size_t i = 0; i < layers.size(); ++i) root = merge(root, layers[i].root, i > 0);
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
      check_unique_keys(v, "--set " + o);
    } catch (const YAML::Exception&) {
      v = YAML::Node(value);
    }
    if (!v || v.IsScalar() || v.IsNull())
      v = YAML::Node(value);  // no file mark: "--set"
    else
      v = without_marks(v);
    node[parts.back()] = v;
  }
  return root;
}

}  // namespace roverloop::sim
