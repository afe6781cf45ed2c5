#include "amdtdc/safety/modes.hpp"

#include <array>
#include <cctype>

namespace amdtdc::safety {

namespace {

constexpr std::array<Mode, 4> kModes = {Mode::kStandby, Mode::kActive, Mode::kDegraded,
                                        Mode::kSafe};

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto ca = static_cast<unsigned char>(a[i]);
    const auto cb = static_cast<unsigned char>(b[i]);
    if (std::toupper(ca) != std::toupper(cb)) return false;
  }
  return true;
}

}  // namespace

const char* ModeName(Mode m) {
  switch (m) {
    case Mode::kStandby:
      return "STANDBY";
    case Mode::kActive:
      return "ACTIVE";
    case Mode::kDegraded:
      return "DEGRADED";
    case Mode::kSafe:
      return "SAFE";
  }
  return "UNKNOWN";
}

bool ParseMode(std::string_view s, Mode& out) {
  for (const Mode m : kModes) {
    if (EqualsIgnoreCase(s, ModeName(m))) {
      out = m;
      return true;
    }
  }
  return false;
}

}  // namespace amdtdc::safety
