#pragma once

#include <charconv>
#include <string>

namespace amdtdc::model::internal {

/// Shortest text that reads back as the same double (`-3`, `0.52`, `2e+07`, `nan`, `inf`).
inline std::string FormatNumber(double value) {
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value);
  return ec == std::errc() ? std::string(buf, ptr) : std::string("?");
}

/// `field[index]`, the way a YAML list element is named in error messages (0-based).
inline std::string Indexed(const std::string& field, std::size_t index) {
  return field + "[" + std::to_string(index) + "]";
}

}  // namespace amdtdc::model::internal
