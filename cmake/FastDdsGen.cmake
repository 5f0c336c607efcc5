# lunar_fastddsgen(TARGET name IDL_FILES a.idl b.idl ...)
# Runs fastddsgen at build time on each IDL file; the generated C++ lands in the build tree and is
# compiled into a static library TARGET. Generated files are never written to the source tree.
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

function(lunar_fastddsgen)
  cmake_parse_arguments(ARG "" "TARGET" "IDL_FILES" ${ARGN})
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/generated/lunar/msg)
  file(MAKE_DIRECTORY ${out_dir})
  set(sources)
  foreach(idl IN LISTS ARG_IDL_FILES)
    get_filename_component(base ${idl} NAME_WE)
    get_filename_component(idl_abs ${idl} ABSOLUTE)
    set(outs ${out_dir}/${base}.h ${out_dir}/${base}.cxx
             ${out_dir}/${base}PubSubTypes.h ${out_dir}/${base}PubSubTypes.cxx)
    add_custom_command(
      OUTPUT ${outs}
      COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -cs -I ${CMAKE_CURRENT_SOURCE_DIR} -d ${out_dir} ${idl_abs}
      DEPENDS ${idl_abs} ${ARG_IDL_FILES}
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
      COMMENT "fastddsgen ${base}.idl"
      VERBATIM)
    list(APPEND sources ${out_dir}/${base}.cxx ${out_dir}/${base}PubSubTypes.cxx)
  endforeach()
  add_library(${ARG_TARGET} STATIC ${sources})
  # Generated code is not ours to warn about: its headers come in as system headers.
  target_include_directories(${ARG_TARGET} SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated
                                                         ${CMAKE_CURRENT_BINARY_DIR}/generated/lunar/msg)
  target_link_libraries(${ARG_TARGET} PUBLIC fastrtps fastcdr)
  set_target_properties(${ARG_TARGET} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
