# The dashboard's pure core: decimation of fast topics, per-client bounded send queues and the
# Foxglove WebSocket protocol's messages. No networking and no DDS: the server layer adapts.
find_package(nlohmann_json 3 REQUIRED)

add_library(amdtdc_dashboard
  src/decimator.cpp
  src/send_queue.cpp
  src/foxglove.cpp
  src/foxglove_parse.cpp)
add_library(amdtdc::dashboard ALIAS amdtdc_dashboard)
target_include_directories(amdtdc_dashboard PUBLIC include)
target_link_libraries(amdtdc_dashboard
  PUBLIC amdtdc::common
  PRIVATE nlohmann_json::nlohmann_json)

amdtdc_add_test(NAME dashboard_test LABEL unit
  SOURCES tests/decimator_test.cpp tests/send_queue_test.cpp tests/foxglove_encode_test.cpp
    tests/foxglove_parse_test.cpp
  LIBS amdtdc::dashboard amdtdc::alloc_counter nlohmann_json::nlohmann_json)
