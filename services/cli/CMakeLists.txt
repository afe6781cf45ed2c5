add_executable(amdtdc
  main.cpp
  common.cpp
  cmd_simulate.cpp
  cmd_reproduce.cpp
  cmd_wind.cpp
  cmd_fit.cpp
  cmd_launch.cpp
  launch_process.cpp)
target_link_libraries(amdtdc PRIVATE amdtdc::report amdtdc::sim amdtdc::transport spdlog::spdlog
  CLI11::CLI11)
target_compile_definitions(amdtdc PRIVATE AMDTDC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
