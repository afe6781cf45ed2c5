add_executable(amdtdc
  main.cpp
  common.cpp
  cmd_simulate.cpp
  cmd_reproduce.cpp
  cmd_wind.cpp
  cmd_fit.cpp
  cmd_tower.cpp
  cmd_modes.cpp
  cmd_launch.cpp
  cmd_record.cpp
  cmd_ctl.cpp
  cmd_dashboard_user.cpp
  cmd_campaign.cpp
  launch_process.cpp
  launch_faults.cpp
  launch_results.cpp
  launch_site.cpp
  cmd_site.cpp)
target_link_libraries(amdtdc PRIVATE amdtdc::report amdtdc::sim amdtdc::transport amdtdc::safety
  spdlog::spdlog
  CLI11::CLI11)
target_link_libraries(amdtdc PRIVATE amdtdc::record amdtdc::faults amdtdc::loop)
target_link_libraries(amdtdc PRIVATE amdtdc::dashboard amdtdc::service amdtdc::site)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(amdtdc PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(amdtdc PRIVATE AMDTDC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# amdtdc keys (cmd_keys.cpp): the DDS Security keystore.
target_sources(amdtdc PRIVATE cmd_keys.cpp)
target_link_libraries(amdtdc PRIVATE amdtdc::security amdtdc::site)

# ProcessGroup on programs from /bin: it starts processes, hence integration.
amdtdc_add_test(NAME launch_process_test LABEL integration
  SOURCES tests/launch_process_test.cpp launch_process.cpp
  LIBS amdtdc::common)
target_include_directories(launch_process_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# amdtdc dashboard-user run as a user runs it, on real files.
amdtdc_add_test(NAME dashboard_user_test LABEL integration
  SOURCES tests/dashboard_user_test.cpp
  LIBS amdtdc::dashboard amdtdc::common)
target_include_directories(dashboard_user_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(dashboard_user_test amdtdc)

# amdtdc keys run as a user runs it, on real files.
amdtdc_add_test(NAME keys_cli_test LABEL integration
  SOURCES tests/keys_test.cpp
  LIBS amdtdc::security amdtdc::common)
target_include_directories(keys_cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(keys_cli_test amdtdc)
