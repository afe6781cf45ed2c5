# The dashboard's pure core: decimation of fast topics, per-client bounded send queues and the
# Foxglove WebSocket protocol's messages. No networking and no DDS: the server layer adapts.
find_package(nlohmann_json 3 REQUIRED)

add_library(amdtdc_dashboard
  src/decimator.cpp
  src/send_queue.cpp
  src/foxglove.cpp
  src/foxglove_parse.cpp
  src/auth.cpp
  src/http_api.cpp
  src/http.cpp
  src/server.cpp)
add_library(amdtdc::dashboard ALIAS amdtdc_dashboard)
target_include_directories(amdtdc_dashboard PUBLIC include)
target_link_libraries(amdtdc_dashboard
  PUBLIC amdtdc::common
  PRIVATE nlohmann_json::nlohmann_json)
# Operators' password hashes, session tokens (auth.cpp): libsodium (Debian libsodium-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
target_link_libraries(amdtdc_dashboard PRIVATE PkgConfig::SODIUM)
# HTTP + WebSocket (+ TLS) server (server.cpp only): Boost.Beast 1.74, OpenSSL.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)
target_link_libraries(amdtdc_dashboard
  PRIVATE Boost::headers OpenSSL::SSL OpenSSL::Crypto Threads::Threads spdlog::spdlog)

amdtdc_add_test(NAME dashboard_test LABEL unit
  SOURCES tests/decimator_test.cpp tests/send_queue_test.cpp tests/foxglove_encode_test.cpp
    tests/foxglove_parse_test.cpp
  LIBS amdtdc::dashboard amdtdc::alloc_counter nlohmann_json::nlohmann_json)

# Operators (users file, sessions, rate limit) and the HTTP request logic, in simulated time.
amdtdc_add_test(NAME dashboard_api_test LABEL unit
  SOURCES tests/auth_test.cpp tests/http_api_test.cpp
  LIBS amdtdc::dashboard nlohmann_json::nlohmann_json)

# The Beast server on real loopback sockets: HTTP, upgrades, Foxglove streaming, slow clients, TLS.
amdtdc_add_test(NAME dashboard_server_test LABEL unit
  SOURCES tests/server_test.cpp
  LIBS amdtdc::dashboard nlohmann_json::nlohmann_json Boost::headers OpenSSL::SSL OpenSSL::Crypto
    Threads::Threads)
