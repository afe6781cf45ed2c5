# The DDS Security keystore: a CA, the governance and per-identity permissions of Fast DDS's
# builtin plugins, S/MIME-signed (docs/security.md). OpenSSL's C API only; no DDS here.
find_package(OpenSSL REQUIRED)

add_library(amdtdc_security
  src/policy.cpp
  src/pki.cpp
  src/signing.cpp
  src/keystore.cpp)
add_library(amdtdc::security ALIAS amdtdc_security)
target_include_directories(amdtdc_security PUBLIC include)
target_link_libraries(amdtdc_security PUBLIC amdtdc::common PRIVATE OpenSSL::Crypto)

amdtdc_add_test(NAME security_test LABEL unit
  SOURCES tests/policy_test.cpp tests/keystore_test.cpp
  LIBS amdtdc::security OpenSSL::Crypto)

# Real Fast DDS participants with the keystore's identities (who matches, who is refused) are
# tested in libs/transport, the only library that knows DDS: secure_dds_test.
