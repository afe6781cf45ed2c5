# The only DDS-aware library: QoS loading, entities, IDL <-> core conversion. Its public
# headers include no DDS or generated header (pimpl, explicit instantiations).
add_library(amdtdc_transport
  src/participant.cpp
  src/endpoints.cpp
  src/convert.cpp
  src/fault_layer.cpp)
add_library(amdtdc::transport ALIAS amdtdc_transport)
target_include_directories(amdtdc_transport PUBLIC include PRIVATE src)
target_link_libraries(amdtdc_transport PRIVATE amdtdc::common amdtdc::idl fastrtps fastcdr)
target_compile_definitions(amdtdc_transport PRIVATE
  AMDTDC_QOS_SOURCE_FILE="${PROJECT_SOURCE_DIR}/deploy/qos/amdtdc_qos.xml")

# rejected_test.cpp plays a malformed peer with a raw Fast DDS writer, hence idl and fastrtps.
amdtdc_add_test(NAME transport_test LABEL integration
  SOURCES tests/participant_test.cpp tests/rejected_test.cpp tests/fault_layer_test.cpp
  LIBS amdtdc::transport amdtdc::idl fastrtps fastcdr Threads::Threads)

# DDS Security with the keystore's identities (libs/security): real Fast DDS participants, who
# matches and who is refused.
find_package(OpenSSL REQUIRED)
amdtdc_add_test(NAME secure_dds_test LABEL integration SERIAL
  SOURCES tests/secure_dds_test.cpp
  LIBS amdtdc::security amdtdc::idl fastrtps fastcdr OpenSSL::Crypto)

# Measurement probe for the QoS and transport choices (README.md); not a test.
add_executable(amdtdc-transport-probe bench/transport_probe.cpp)
target_link_libraries(amdtdc-transport-probe PRIVATE amdtdc::transport)
