# Tests across processes: the amdtdc executable run as a user runs it.
amdtdc_add_test(NAME cli_test LABEL integration
  SOURCES cli_test.cpp preset_test.cpp
  LIBS amdtdc::sim amdtdc::common)
add_dependencies(cli_test amdtdc)
