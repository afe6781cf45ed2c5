add_library(amdtdc_common
  src/error.cpp
  src/csv.cpp
  src/json.cpp
  src/progress.cpp
  src/format.cpp)
add_library(amdtdc::common ALIAS amdtdc_common)
target_include_directories(amdtdc_common PUBLIC include)

amdtdc_add_test(NAME common_test LABEL unit
  SOURCES tests/csv_test.cpp tests/json_test.cpp
  LIBS amdtdc::common)
