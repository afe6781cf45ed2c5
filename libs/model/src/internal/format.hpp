#pragma once

#include <string>

#include "amdtdc/common/format.hpp"

namespace amdtdc::model::internal {

using amdtdc::FormatNumber;

/// `field[index]`, the way a YAML list element is named in error messages (0-based).
inline std::string Indexed(const std::string& field, std::size_t index) {
  return field + "[" + std::to_string(index) + "]";
}

}  // namespace amdtdc::model::internal
