# The outcome of an injected fault, from a run's events and the plant's record: pure, so that
# the campaign's judgement is unit-tested on recorded runs.
add_library(amdtdc_faults
  src/outcome.cpp)
add_library(amdtdc::faults ALIAS amdtdc_faults)
target_include_directories(amdtdc_faults PUBLIC include)
target_link_libraries(amdtdc_faults PUBLIC amdtdc::common amdtdc::safety)

amdtdc_add_test(NAME faults_lib_test LABEL unit
  SOURCES tests/outcome_test.cpp
  LIBS amdtdc::faults)
