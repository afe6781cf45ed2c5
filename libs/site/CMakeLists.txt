# A deployment over several hosts: the site file (which service runs where), its validation,
# this machine's addresses, an installed site's coordinator logic and its systemd units. No DDS: libs/transport takes the addresses it yields.
add_library(amdtdc_site src/site.cpp src/coordinator.cpp src/install.cpp)
add_library(amdtdc::site ALIAS amdtdc_site)
target_include_directories(amdtdc_site PUBLIC include)
target_link_libraries(amdtdc_site PUBLIC amdtdc::common PRIVATE yaml-cpp)

amdtdc_add_test(NAME site_test LABEL unit
  SOURCES tests/site_test.cpp tests/coordinator_test.cpp tests/install_test.cpp
  LIBS amdtdc::site)
