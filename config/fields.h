// One field list per parameter struct. It serves the scenario loader, the `--set` overrides,
// `--dump-config` and validation, so a parameter is declared once: name, range, unit, doc.
//
// Each parameter struct `P` comes with a free function
//   template <class V> void visit_fields(P& p, V& v);
// that calls `v.field(FieldSpec{...}, p.member)` for each scalar member,
// `v.group("name", p.sub)` for each nested struct and `v.list("name", p.items)` for a
// std::vector of structs. Visitors live with their users (the YAML
// loader is in sim/); this header depends on nothing, so that nav/ and sim/ both use it and nav/
// still links no sim code.
//
// Where ranges are checked: the YAML reader checks each value it reads (naming file and line);
// each struct's check() walks its whole field list once (nested groups included) and adds the
// cross-field rules; the navigator checks its parameters once, and its stages trust them.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace roverloop::config {

struct FieldSpec {
  const char* name;
  double min;  // inclusive range; for bool fields ignored
  double max;
  const char* unit;  // "" when dimensionless
  const char* doc;
};

// The range rule of a numeric field: finite and within [min, max].
inline bool in_range(const FieldSpec& s, double v) {
  return std::isfinite(v) && v >= s.min && v <= s.max;
}
// A number as people write it: the shortest %g of up to `max_digits` significant digits that
// reads back the same, so that a bound is "2147483647", not "2.14748e+09", and 0.1 is "0.1",
// not 0.10000000000000001; a measured value can ask for fewer digits (6 for times in messages).
inline std::string number_text(double v, int max_digits = 17) {
  constexpr int kFewest = 6;  // printf's default precision
  char buf[32];
  for (int digits = kFewest; digits <= std::max(max_digits, kFewest); ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// What an out-of-range value is told: "is out of range: allowed 0 .. 1 m".
inline std::string range_rule(const FieldSpec& s) {
  std::ostringstream os;
  os << "is out of range: allowed " << number_text(s.min) << " .. " << number_text(s.max);
  if (*s.unit) os << " " << s.unit;
  return os.str();
}

// Checks every field against its range; throws std::invalid_argument naming the dotted path,
// the value and the rule. `prefix` is the dotted path of `p` (e.g. "nav.corners").
class RangeChecker {
 public:
  explicit RangeChecker(std::string prefix) : prefix_(std::move(prefix)) {}

  template <class T>
  void field(const FieldSpec& s, const T& value) {
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) {
      return;
    } else {
      const double v = static_cast<double>(value);
      if (!in_range(s, v)) {
        std::ostringstream os;
        os << path(s.name) << " = " << v << " " << range_rule(s);
        throw std::invalid_argument(os.str());
      }
    }
  }

  template <class S>
  void group(const char* name, S& sub) {
    RangeChecker inner(path(name));
    visit_fields(sub, inner);
  }

  template <class S>
  void list(const char* name, std::vector<S>& items) {
    for (size_t i = 0; i < items.size(); ++i) {
      RangeChecker inner(path(name) + "[" + std::to_string(i) + "]");
      visit_fields(items[i], inner);
    }
  }

 private:
  std::string path(const char* name) const {
    return prefix_.empty() ? std::string(name) : prefix_ + "." + name;
  }
  std::string prefix_;
};

// A preset: a named set of values that the fields visited after it start from. A visitor with a
// `preset(spec, name, apply)` member (the YAML reader) calls apply(name) when it reads the key,
// before it reads the fields after it; apply returns false for a name it does not know. Other
// visitors see a plain string field.
template <class V, class Apply>
void preset_field(V& v, const FieldSpec& s, std::string& name, Apply apply) {
  if constexpr (requires { v.preset(s, name, apply); })
    v.preset(s, name, apply);
  else
    v.field(s, name);
}

// Validates `p` (a copy is visited, so const objects work).
template <class P>
void check_ranges(const P& p, const std::string& prefix) {
  P copy = p;
  RangeChecker checker(prefix);
  visit_fields(copy, checker);
}

}  // namespace roverloop::config
