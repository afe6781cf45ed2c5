#pragma once

#include <charconv>
#include <cmath>
#include <string>
#include <string_view>

#include "amdtdc/common/error.hpp"

namespace amdtdc::wind::internal {

/// Shortest text that reads back as `v`: for values the user typed, shown as typed.
inline std::string Shortest(double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, ptr);
}

/// Ten significant digits: for computed values (k·dt, ratios), hiding last-bit noise.
inline std::string Sig(double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 10);
  return std::string(buf, ptr);
}

inline void RequirePositive(std::string_view key, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw InputError(std::string(key) + " = " + Shortest(value) + ": must be finite and > 0");
  }
}

inline void RequireNonNegative(std::string_view key, double value) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    throw InputError(std::string(key) + " = " + Shortest(value) + ": must be finite and >= 0");
  }
}

inline void RequireAtLeastOne(std::string_view key, long long value) {
  if (value < 1) {
    throw InputError(std::string(key) + " = " + std::to_string(value) + ": must be >= 1");
  }
}

}  // namespace amdtdc::wind::internal
