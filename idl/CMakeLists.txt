# IDL topic types -> amdtdc::idl. fastddsgen runs at build time into the build tree; the
# generated code is never committed. Only libs/transport links this library.
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(AMDTDC_FASTDDSGEN fastddsgen REQUIRED)

set(AMDTDC_IDL_FILES loop wind plant_state supervision)
set(AMDTDC_IDL_GEN_DIR ${CMAKE_BINARY_DIR}/idl_gen)
file(MAKE_DIRECTORY ${AMDTDC_IDL_GEN_DIR})

set(amdtdc_idl_sources)
foreach(name IN LISTS AMDTDC_IDL_FILES)
  set(idl ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  set(outputs
    ${AMDTDC_IDL_GEN_DIR}/${name}.h
    ${AMDTDC_IDL_GEN_DIR}/${name}.cxx
    ${AMDTDC_IDL_GEN_DIR}/${name}PubSubTypes.h
    ${AMDTDC_IDL_GEN_DIR}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${AMDTDC_IDL_GEN_DIR}
    COMMAND ${AMDTDC_FASTDDSGEN} -replace -d ${AMDTDC_IDL_GEN_DIR} ${idl}
    DEPENDS ${idl}
    COMMENT "fastddsgen ${name}.idl"
    VERBATIM)
  list(APPEND amdtdc_idl_sources ${outputs})
endforeach()

add_library(amdtdc_idl STATIC ${amdtdc_idl_sources})
add_library(amdtdc::idl ALIAS amdtdc_idl)
target_include_directories(amdtdc_idl PUBLIC ${AMDTDC_IDL_GEN_DIR})
target_link_libraries(amdtdc_idl PUBLIC fastrtps fastcdr)
set_target_properties(amdtdc_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Generated code is not ours to fix: silence its warnings (and -Werror) on this target only.
target_compile_options(amdtdc_idl PRIVATE -w)
