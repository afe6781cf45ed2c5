# A deployment over several hosts: the site file (which service runs where), its validation,
# and this machine's addresses. No DDS: libs/transport takes the addresses it yields.
add_library(amdtdc_site src/site.cpp)
add_library(amdtdc::site ALIAS amdtdc_site)
target_include_directories(amdtdc_site PUBLIC include)
target_link_libraries(amdtdc_site PUBLIC amdtdc::common PRIVATE yaml-cpp)

amdtdc_add_test(NAME site_test LABEL unit
  SOURCES tests/site_test.cpp
  LIBS amdtdc::site)
