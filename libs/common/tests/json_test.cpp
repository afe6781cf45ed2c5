#include "amdtdc/common/json.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace amdtdc {
namespace {

TEST(JsonWriter, NestsAndWritesNonFiniteAsNull) {
  JsonWriter j;
  j.BeginObject().Bool("stable", false).BeginObject("controlled");
  j.Number("peak", std::numeric_limits<double>::infinity()).EndObject();
  j.BeginArray("list").Integer("", 3).String("", "a\"b").EndArray().EndObject();
  EXPECT_EQ(j.str(),
            "{\n  \"stable\": false,\n  \"controlled\": {\n    \"peak\": null\n  },\n"
            "  \"list\": [\n    3,\n    \"a\\\"b\"\n  ]\n}\n");
}

}  // namespace
}  // namespace amdtdc
