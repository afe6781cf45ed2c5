#include "amdtdc/loop/plant_record.hpp"

#include <gtest/gtest.h>

#include "amdtdc/common/error.hpp"

namespace amdtdc::loop {
namespace {

std::vector<std::string> Split(std::string line) {
  std::vector<std::string> out;
  line.pop_back();  // the newline
  std::size_t from = 0;
  for (std::size_t comma; (comma = line.find(',', from)) != std::string::npos; from = comma + 1) {
    out.push_back(line.substr(from, comma - from));
  }
  out.push_back(line.substr(from));
  return out;
}

TEST(PlantRecord, ColumnsAreFoundByNameInTheWritersHeader) {
  const PlantColumns c(Split(PlantCsvHeader()), "plant.csv");
  EXPECT_EQ(c[PlantColumn::kK], 0u);
  EXPECT_EQ(c[PlantColumn::kTopAccel], 2u);
  EXPECT_EQ(c[PlantColumn::kCommandSource], 13u);
}

TEST(PlantRecord, ColumnsInAnotherOrderAreStillFound) {
  std::vector<std::string> h = Split(PlantCsvHeader());
  std::reverse(h.begin(), h.end());
  const PlantColumns c(h, "plant.csv");
  EXPECT_EQ(h[c[PlantColumn::kActuatorMode]], "actuator_mode");
  EXPECT_EQ(h[c[PlantColumn::kT]], "t_s");
}

TEST(PlantRecord, AMissingColumnNamesTheFileAndTheColumn) {
  std::vector<std::string> h = Split(PlantCsvHeader());
  h.erase(h.begin() + 11);
  try {
    PlantColumns c(h, "out/plant/plant.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "out/plant/plant.csv: no column 'actuator_mode': not a plant record "
                           "of this version of amdtdc-plant");
  }
}

}  // namespace
}  // namespace amdtdc::loop
