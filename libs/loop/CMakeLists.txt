# The loop processes' logic as pure library classes with an injected clock (the services are
# DDS adapters around them).
add_library(amdtdc_loop
  src/controller_core.cpp
  src/plant_loop.cpp
  src/plant_record.cpp)
add_library(amdtdc::loop ALIAS amdtdc_loop)
target_include_directories(amdtdc_loop PUBLIC include)
target_link_libraries(amdtdc_loop PUBLIC amdtdc::control amdtdc::safety amdtdc::sim amdtdc::config amdtdc::common)

amdtdc_add_test(NAME loop_test LABEL unit
  SOURCES tests/controller_core_test.cpp tests/plant_loop_test.cpp
    tests/plant_record_test.cpp
  LIBS amdtdc::loop amdtdc::alloc_counter)
