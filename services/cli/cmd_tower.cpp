#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "amdtdc/common/error.hpp"
#include "amdtdc/model/tower.hpp"
#include "commands.hpp"

namespace amdtdc::cli {
namespace {

constexpr Eigen::Index kPrintedModes = 8;

void CheckOutPrefix(const std::string& prefix) {
  if (prefix.empty() || prefix.back() == '/') {
    throw InputError("--out-prefix '" + prefix +
                     "': expected a path prefix ending in a file name, e.g. out/tower-76");
  }
}

// Creates the folder the files go to, once every input is known to be good.
void PrepareOutFolder(const std::string& prefix) {
  const std::filesystem::path parent = std::filesystem::path(prefix).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec || !std::filesystem::is_directory(parent)) {
    throw InputError("--out-prefix " + prefix + ": cannot create folder " + parent.string() +
                     (ec ? ": " + ec.message() : ": exists and is not a folder"));
  }
}

}  // namespace

int GenerateTower(const TowerOptions& o) {
  model::TowerSpec spec = o.spec;
  if (!o.freqs_hz.empty()) spec.target_frequencies_hz = ParseNumberList("--freqs-hz", o.freqs_hz);
  const model::TowerFieldNames flags{"--floors", "--height-m", "--mass-kg", "--freqs-hz"};
  CheckOutPrefix(o.out_prefix);
  const model::Tower t = model::BuildTower(spec, flags);
  PrepareOutFolder(o.out_prefix);

  const std::string mass_csv = o.out_prefix + "-mass.csv";
  const std::string stiffness_csv = o.out_prefix + "-stiffness.csv";
  model::WriteMatrixCsv(mass_csv, t.mass_kg);
  model::WriteMatrixCsv(stiffness_csv, t.stiffness_n_per_m);

  std::printf("tower: %d floors, %.10g m, %.10g kg (%.10g kg per floor)\n", spec.floors,
              spec.height_m, spec.total_mass_kg, t.mass_kg(0, 0));
  std::printf("fitted uniform section: EI = %.10g N m^2, GA = %.10g N\n", t.bending_stiffness_n_m2,
              t.shear_stiffness_n);
  std::printf("mode  beam_hz        tower_hz\n");
  const Eigen::Index targets = static_cast<Eigen::Index>(spec.target_frequencies_hz.size());
  for (Eigen::Index j = 0; j < std::min(kPrintedModes, t.frequency_hz.size()); ++j) {
    std::printf("%4lld  %-13.10g  %.10g%s\n", static_cast<long long>(j + 1), t.beam_frequency_hz(j),
                t.frequency_hz(j), j < targets ? "  (target)" : "");
  }
  std::printf("wrote %s and %s\n", mass_csv.c_str(), stiffness_csv.c_str());
  return 0;
}

}  // namespace amdtdc::cli
