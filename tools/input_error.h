// Bad input from a user (a file, a flag, a scenario): one clear message naming the thing, the
// place and the fix. The CLI prints it and exits with status 2.
#pragma once

#include <stdexcept>
#include <string>

namespace roverloop {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace roverloop
