// Bad input from a user (a file, a flag, a scenario): one clear message naming the thing, the
// place and the fix. The CLI prints it and exits with status 2.
#pragma once

#include <stdexcept>
#include <string>

namespace roverloop {

// The process exit statuses for errors: bad input of any kind (a file, a flag, a value, an
// output that cannot be written), and a fault of roverloop itself.
constexpr int kBadInputStatus = 2;
constexpr int kInternalErrorStatus = 1;

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace roverloop
