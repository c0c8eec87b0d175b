#pragma once
/// @file The one exception type polygmap throws for bad input and bad configuration.
/// Its message is a single line naming what is wrong and where (file, key, value, range), so a
/// command can print it as is and exit with code 2.

#include <cstdio>
#include <stdexcept>
#include <string>

namespace polygmap {

/// `text` with every control character (a newline, tab or NUL of a key or value quoted from a
/// bad file) written as \xNN: what a message quotes from a file stays on its one line.
inline std::string oneLineText(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      out += c;
      continue;
    }
    char buf[8];
    std::snprintf(buf, sizeof buf, "\\x%02x", u);
    out += buf;
  }
  return out;
}

/// Bad input or configuration: the message names what and where in one line.
class InputError : public std::runtime_error {
 public:
  /// `message`: the reason, naming what is wrong and where; control characters in it (quoted
  /// from a file) are written as \xNN (oneLineText), so the message is always one line.
  explicit InputError(const std::string& message) : std::runtime_error(oneLineText(message)) {}
};

}  // namespace polygmap
