# libFuzzer targets. The project builds with g++; a fuzzer needs clang's -fsanitize=fuzzer, so
# clang++-14 compiles each fuzz source with the sources it tests itself (deploy/setup.sh installs
# clang-14 and libclang-rt-14-dev). Without clang++-14 their tests fail.
find_program(LUNAR_CLANGXX_FUZZ clang++-14)

# lunar_add_fuzz(NAME n SOURCES ... INCLUDES ... DEFINES ... DEPENDS ... LIBS ... SECONDS s): builds n from
# n.cpp and SOURCES, and the test fuzz.<n without _fuzz> runs it for s seconds from corpus/<that>.
function(lunar_add_fuzz)
  cmake_parse_arguments(ARG "" "NAME;SECONDS" "SOURCES;INCLUDES;DEFINES;DEPENDS;LIBS" ${ARGN})
  string(REGEX REPLACE "_fuzz$" "" short ${ARG_NAME})
  set(bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/${ARG_NAME})
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/${ARG_NAME}.cpp ${ARG_SOURCES})
  if(LUNAR_CLANGXX_FUZZ)
    list(TRANSFORM ARG_INCLUDES PREPEND "-I")
    list(TRANSFORM ARG_DEFINES PREPEND "-D")
    add_custom_command(OUTPUT ${bin}
      COMMAND ${LUNAR_CLANGXX_FUZZ} -std=c++20 -O1 -g -fno-omit-frame-pointer
              -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
              ${ARG_DEFINES} ${ARG_INCLUDES} ${inputs} ${ARG_LIBS} -o ${bin}
      DEPENDS ${inputs} ${ARG_DEPENDS}
      COMMENT "clang++-14 -fsanitize=fuzzer,address,undefined: ${ARG_NAME}"
      VERBATIM)
    add_custom_target(${ARG_NAME} ALL DEPENDS ${bin})
    add_test(NAME fuzz.${short}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${bin} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${short}
              ${CMAKE_CURRENT_BINARY_DIR}/${short}_work ${ARG_SECONDS})
  else()
    add_test(NAME fuzz.${short} COMMAND sh -c "echo 'fuzz.${short}: FAIL: clang++-14 not found (deploy/setup.sh installs clang-14 libclang-rt-14-dev)'; exit 1")
  endif()
  set_tests_properties(fuzz.${short} PROPERTIES LABELS unit TIMEOUT 120
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endfunction()

# The CAN decoder and E2E receiver.
set(codec_dir ${CMAKE_SOURCE_DIR}/hil/can)
file(GLOB codec_headers ${codec_dir}/include/lunar/hil/*.hpp)
lunar_add_fuzz(NAME can_decode_fuzz SECONDS 15
  SOURCES ${codec_dir}/src/signals.cpp ${codec_dir}/src/codec.cpp ${codec_dir}/src/e2e.cpp
  INCLUDES ${codec_dir}/include ${CMAKE_SOURCE_DIR}/tests/hil
  DEPENDS ${codec_headers} ${CMAKE_SOURCE_DIR}/tests/hil/message_fields.hpp)

# The MCAP reader and the IDL decoder of lunar-monitor info / export / replay; the seeds are small
# recordings (real schemas and messages of three topics, zstd and stored chunks).
lunar_add_fuzz(NAME mcap_read_fuzz SECONDS 20
  SOURCES ${CMAKE_SOURCE_DIR}/common/src/mcap_reader.cpp ${CMAKE_SOURCE_DIR}/services/monitor/core/omgidl.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/common/include ${CMAKE_SOURCE_DIR}/services/monitor/core/include
  DEPENDS ${CMAKE_SOURCE_DIR}/common/include/lunar/common/mcap_reader.hpp ${CMAKE_SOURCE_DIR}/common/src/mcap_records.hpp
          ${CMAKE_SOURCE_DIR}/services/monitor/core/include/lunar/monitor/omgidl.hpp
  LIBS -lz -lzstd)

# The parsers of the bench's input files: scenario, flight configuration (with its base files from
# deploy/flight), campaign (with its base scenarios, every run planned) and hosts file, the first
# byte choosing which; the seeds are the shipped files of deploy/.
file(GLOB parse_headers ${CMAKE_SOURCE_DIR}/common/include/lunar/common/*.hpp
     ${CMAKE_SOURCE_DIR}/services/guidance/core/include/lunar/guidance/*.hpp
     ${CMAKE_SOURCE_DIR}/services/guidance/config/include/lunar/guidance/*.hpp
     ${CMAKE_SOURCE_DIR}/services/bench/core/include/lunar/bench/campaign.hpp
     ${CMAKE_SOURCE_DIR}/services/bench/core/include/lunar/bench/hosts.hpp)
# (Of the guidance core only the flight configuration's checks, core/config.cpp.)
lunar_add_fuzz(NAME config_parse_fuzz SECONDS 25
  SOURCES ${CMAKE_SOURCE_DIR}/common/src/scenario.cpp ${CMAKE_SOURCE_DIR}/services/guidance/config/flight_config.cpp
          ${CMAKE_SOURCE_DIR}/services/bench/core/campaign.cpp ${CMAKE_SOURCE_DIR}/services/guidance/core/config.cpp
          ${CMAKE_SOURCE_DIR}/services/bench/core/hosts.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/common/include ${CMAKE_SOURCE_DIR}/common/core/include
           ${CMAKE_SOURCE_DIR}/common/descent/include ${CMAKE_SOURCE_DIR}/services/guidance/core/include
           ${CMAKE_SOURCE_DIR}/services/guidance/config/include ${CMAKE_SOURCE_DIR}/services/bench/core/include
           ${EIGEN3_INCLUDE_DIR}
  DEFINES LUNAR_FUZZ_CAMPAIGN_DIR="${CMAKE_SOURCE_DIR}/deploy/campaigns"
          LUNAR_FUZZ_FLIGHT_DIR="${CMAKE_SOURCE_DIR}/deploy/flight"
  DEPENDS ${parse_headers}
  LIBS -lyaml-cpp)
