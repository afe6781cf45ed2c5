add_library(amdtdc_common
  src/error.cpp
  src/csv.cpp
  src/json.cpp
  src/progress.cpp
  src/format.cpp
  src/realtime.cpp
  src/fault_spec.cpp
  src/systemd.cpp)
add_library(amdtdc::common ALIAS amdtdc_common)
target_include_directories(amdtdc_common PUBLIC include)
target_link_libraries(amdtdc_common PUBLIC Threads::Threads)

# Replaces the global operator new to count allocations per thread: link only into
# executables that report their loop's allocations (the services).
add_library(amdtdc_alloc_counter OBJECT src/alloc_counter.cpp)
add_library(amdtdc::alloc_counter ALIAS amdtdc_alloc_counter)
target_include_directories(amdtdc_alloc_counter PUBLIC include)

amdtdc_add_test(NAME common_test LABEL unit
  SOURCES tests/csv_test.cpp tests/json_test.cpp tests/fault_spec_test.cpp tests/systemd_test.cpp
  LIBS amdtdc::common)
