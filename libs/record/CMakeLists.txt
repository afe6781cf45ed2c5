# The recording format (docs/recording.md): per-topic record files, their reader and writer, the
# CSV export. Knows the core message structs of transport/messages.hpp, never DDS: it takes
# transport's include folder only, not the library.
add_library(amdtdc_record
  src/codec.cpp
  src/record_file.cpp
  src/csv_export.cpp)
add_library(amdtdc::record ALIAS amdtdc_record)
target_include_directories(amdtdc_record
  PUBLIC include $<TARGET_PROPERTY:amdtdc_transport,INTERFACE_INCLUDE_DIRECTORIES>
  PRIVATE src)
target_link_libraries(amdtdc_record PUBLIC amdtdc::common)

amdtdc_add_test(NAME record_test LABEL unit
  SOURCES tests/codec_test.cpp tests/record_file_test.cpp tests/csv_export_test.cpp
  LIBS amdtdc::record)
