#pragma once

#include <string>

namespace amdtdc {

/// Shortest text that reads back as the same double (`-3`, `0.52`, `2e+07`, `nan`, `inf`): for
/// values the user typed, shown as typed.
std::string FormatNumber(double value);

/// `digits` significant digits (`%g` style): for computed values, hiding last-bit noise.
std::string FormatSignificant(double value, int digits);

/// As FormatNumber, but infinities as YAML writes them (`.inf`, `-.inf`).
std::string FormatYamlNumber(double value);

}  // namespace amdtdc
