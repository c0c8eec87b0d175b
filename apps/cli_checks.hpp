#pragma once
/// @file Range checks of command-line numbers: every numeric flag is checked where it is parsed,
/// with a short message ("--every: 0 is not an integer in [1, 1000000]"), so no flag is clamped,
/// ignored or passed on as NaN/inf.

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

namespace polygmap::apps {

/// A number for a message: 6 significant digits ("1e+308", not 309 digits).
inline std::string fmtNumber(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

/// CLI11 check: a finite number in [lo, hi].
inline CLI::Validator finiteIn(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end == s.c_str() || *end != '\0') return "'" + s + "' is not a number";
        if (!std::isfinite(v) || errno == ERANGE || v < lo || v > hi) {
          return s + " is not a finite number in [" + fmtNumber(lo) + ", " + fmtNumber(hi) + "]";
        }
        return {};
      },
      "[" + fmtNumber(lo) + ", " + fmtNumber(hi) + "]");
}

/// CLI11 check: an integer in [lo, hi].
inline CLI::Validator integerIn(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(s.c_str(), &end, 10);
        if (s.empty() || end == s.c_str() || *end != '\0' || errno == ERANGE || v < lo || v > hi) {
          return "'" + s + "' is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        }
        return {};
      },
      "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

}  // namespace polygmap::apps
