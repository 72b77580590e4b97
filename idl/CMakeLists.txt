# Generates the DDS types from idl/*.idl at build time; generated code is never committed.
set(CDEMO_IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/cdemo.idl)
set(CDEMO_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated/cdemo/msg)
file(MAKE_DIRECTORY ${CDEMO_IDL_OUT})

set(generated_sources)
foreach(idl ${CDEMO_IDL_FILES})
  get_filename_component(stem ${idl} NAME_WE)
  set(outputs
    ${CDEMO_IDL_OUT}/${stem}.h ${CDEMO_IDL_OUT}/${stem}.cxx
    ${CDEMO_IDL_OUT}/${stem}PubSubTypes.h ${CDEMO_IDL_OUT}/${stem}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CDEMO_FASTDDSGEN} -replace -d ${CDEMO_IDL_OUT} ${idl}
    DEPENDS ${idl}
    COMMENT "fastddsgen ${stem}.idl"
    VERBATIM)
  list(APPEND generated_sources ${outputs})
endforeach()

add_library(cdemo_msgs STATIC ${generated_sources})
target_include_directories(cdemo_msgs SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(cdemo_msgs PUBLIC fastrtps fastcdr)
set_target_properties(cdemo_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Generated code is not ours to fix; keep it quiet but compiled.
target_compile_options(cdemo_msgs PRIVATE -w)
