add_library(amdtdc_report
  src/outputs.cpp
  src/figures.cpp)
add_library(amdtdc::report ALIAS amdtdc_report)
target_include_directories(amdtdc_report PUBLIC include)
target_link_libraries(amdtdc_report PUBLIC amdtdc::sim amdtdc::common)
