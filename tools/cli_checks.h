// CLI11 validators for the numeric options. A value that is not a finite number within the
// option's documented range is a command-line error (exit status 2) naming the option, the
// value and the range. (CLI::Range lets "nan" through: every comparison with NaN is false.)
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <sstream>
#include <string>

#include "config/fields.h"

namespace roverloop {

inline CLI::Validator finite_in(double min, double max) {
  std::ostringstream range;
  range << config::number_text(min) << " .. " << config::number_text(max);
  return CLI::Validator(
      [min, max, text = range.str()](std::string& in) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(in, v) || !std::isfinite(v) || v < min || v > max)
          return "'" + in + "' is not a number in " + text;
        return {};
      },
      "in " + range.str());
}

// A finite number greater than zero.
inline CLI::Validator finite_positive() {
  return CLI::Validator(
      [](std::string& in) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(in, v) || !std::isfinite(v) || v <= 0)
          return "'" + in + "' is not a number greater than 0";
        return {};
      },
      "> 0");
}

}  // namespace roverloop
