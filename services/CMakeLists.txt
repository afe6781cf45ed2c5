add_library(amdtdc_service common/src/service.cpp common/src/site_participant.cpp)
add_library(amdtdc::service ALIAS amdtdc_service)
target_include_directories(amdtdc_service PUBLIC common/include)
target_link_libraries(amdtdc_service
  PUBLIC amdtdc::transport amdtdc::config amdtdc::safety amdtdc::site amdtdc::common spdlog::spdlog
  PRIVATE amdtdc::security CLI11::CLI11)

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

# The dashboard is no loop service: its own executable, its bridge tested on its own.
find_package(nlohmann_json 3 REQUIRED)
add_library(amdtdc_dashboard_bridge STATIC dashboard/bridge.cpp)
target_include_directories(amdtdc_dashboard_bridge PUBLIC dashboard)
target_link_libraries(amdtdc_dashboard_bridge
  PUBLIC amdtdc::dashboard amdtdc::transport amdtdc::safety
  PRIVATE nlohmann_json::nlohmann_json)
add_executable(amdtdc-dashboard dashboard/main.cpp dashboard/dashboard_service.cpp)
target_link_libraries(amdtdc-dashboard PRIVATE amdtdc_dashboard_bridge amdtdc::service
  nlohmann_json::nlohmann_json spdlog::spdlog CLI11::CLI11)
target_compile_definitions(amdtdc-dashboard PRIVATE
  AMDTDC_WEB_SOURCE_DIR="${PROJECT_SOURCE_DIR}/web")
amdtdc_add_test(NAME dashboard_bridge_test LABEL unit
  SOURCES dashboard/tests/bridge_test.cpp
  LIBS amdtdc_dashboard_bridge nlohmann_json::nlohmann_json)

add_subdirectory(cli)

amdtdc_add_test(NAME service_test LABEL unit
  SOURCES common/tests/deadline_counter_test.cpp
  LIBS amdtdc::service)

