#pragma once

#include <cmath>
#include <string>
#include <string_view>

#include "amdtdc/common/error.hpp"
#include "amdtdc/common/format.hpp"

namespace amdtdc::wind::internal {

/// Shortest text that reads back as `v`: for values the user typed, shown as typed.
inline std::string Shortest(double v) { return FormatNumber(v); }

/// Ten significant digits: for computed values (k·dt, ratios), hiding last-bit noise.
inline std::string Sig(double v) { return FormatSignificant(v, 10); }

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
