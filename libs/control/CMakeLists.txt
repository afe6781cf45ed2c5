add_library(amdtdc_control
  src/tdc.cpp)
add_library(amdtdc::control ALIAS amdtdc_control)
target_include_directories(amdtdc_control PUBLIC include)

amdtdc_add_test(NAME control_test LABEL unit
  SOURCES tests/tdc_test.cpp
  LIBS amdtdc::control)
