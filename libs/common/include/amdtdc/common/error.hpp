#pragma once

#include <stdexcept>
#include <string>

namespace amdtdc {

/// An error in what the user gave us (scenario file, CSV file, command line).
/// The message is one line that names the file (and line where there is one), the field, the
/// value and what is expected, e.g. `paper.yaml:7: building.floor_mass_kg[2] = -3: must be > 0`.
/// Command-line tools print what() and exit non-zero.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// Formats `file:line: ` (or `file: ` when line <= 0, or nothing when file is empty).
std::string Where(const std::string& file, int line);

}  // namespace amdtdc
