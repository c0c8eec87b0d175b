#pragma once
/// @file The one exception type polygmap throws for bad input and bad configuration.
/// Its message is a single line naming what is wrong and where (file, key, value, range), so a
/// command can print it as is and exit with code 2.

#include <stdexcept>
#include <string>

namespace polygmap {

/// Bad input or configuration: the message names what and where in one line.
class InputError : public std::runtime_error {
 public:
  /// `message`: the one-line reason, naming what is wrong and where.
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace polygmap
