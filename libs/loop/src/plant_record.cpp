#include "amdtdc/loop/plant_record.hpp"

#include <algorithm>

#include "amdtdc/common/error.hpp"

namespace amdtdc::loop {

std::string PlantCsvHeader() {
  std::string h;
  for (const char* name : kPlantColumnNames) h += (h.empty() ? "" : ",") + std::string(name);
  return h + "\n";
}

PlantColumns::PlantColumns(const std::vector<std::string>& header, const std::string& file) {
  for (std::size_t c = 0; c < kPlantColumnNames.size(); ++c) {
    const auto it = std::find(header.begin(), header.end(), kPlantColumnNames[c]);
    if (it == header.end()) {
      throw InputError(file + ": no column '" + kPlantColumnNames[c] +
                       "': not a plant record of this version of amdtdc-plant");
    }
    index_[c] = static_cast<std::size_t>(it - header.begin());
  }
}

}  // namespace amdtdc::loop
