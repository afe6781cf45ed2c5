#include "amdtdc/common/error.hpp"

namespace amdtdc {

std::string Where(const std::string& file, int line) {
  if (file.empty()) return {};
  if (line <= 0) return file + ": ";
  return file + ":" + std::to_string(line) + ": ";
}

}  // namespace amdtdc
