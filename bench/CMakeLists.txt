add_executable(amdtdc-bench core_bench.cpp)
target_link_libraries(amdtdc-bench PRIVATE amdtdc::sim amdtdc::wind)
target_compile_definitions(amdtdc-bench PRIVATE AMDTDC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(amdtdc-bench-tall tall_bench.cpp)
target_link_libraries(amdtdc-bench-tall PRIVATE amdtdc::sim)
target_compile_definitions(amdtdc-bench-tall PRIVATE AMDTDC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
