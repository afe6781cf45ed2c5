add_library(amdtdc_service common/src/service.cpp)
add_library(amdtdc::service ALIAS amdtdc_service)
target_include_directories(amdtdc_service PUBLIC common/include)
target_link_libraries(amdtdc_service
  PUBLIC amdtdc::transport amdtdc::config amdtdc::safety amdtdc::common spdlog::spdlog
  PRIVATE CLI11::CLI11)

# amdtdc_add_service(NAME name SOURCES ...): one executable amdtdc-NAME per process.
function(amdtdc_add_service)
  cmake_parse_arguments(S "" "NAME" "SOURCES" ${ARGN})
  add_executable(amdtdc-${S_NAME} ${S_SOURCES})
  target_link_libraries(amdtdc-${S_NAME} PRIVATE amdtdc::service amdtdc::sim amdtdc::safety amdtdc::alloc_counter)
endfunction()

amdtdc_add_service(NAME plant SOURCES plant/main.cpp plant/plant_service.cpp plant/record.cpp)
target_link_libraries(amdtdc-plant PRIVATE amdtdc::loop)
amdtdc_add_service(NAME sensor SOURCES sensor/main.cpp)
amdtdc_add_service(NAME controller SOURCES controller/main.cpp)
target_link_libraries(amdtdc-controller PRIVATE amdtdc::loop)
amdtdc_add_service(NAME wind SOURCES wind/main.cpp)
amdtdc_add_service(NAME supervisor SOURCES supervisor/main.cpp)
amdtdc_add_service(NAME recorder SOURCES recorder/main.cpp recorder/recorder_service.cpp)
target_link_libraries(amdtdc-recorder PRIVATE amdtdc::record)

add_subdirectory(cli)

amdtdc_add_test(NAME service_test LABEL unit
  SOURCES common/tests/deadline_counter_test.cpp
  LIBS amdtdc::service)

