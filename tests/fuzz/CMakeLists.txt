# libFuzzer on the CAN decoder and E2E receiver. The project builds with g++; the fuzzer needs
# clang's -fsanitize=fuzzer, so clang++-14 compiles the fuzz source and the codec's sources itself
# (deploy/setup.sh installs clang-14 and libclang-rt-14-dev). Without clang++-14 the test fails.
find_program(LUNAR_CLANGXX_FUZZ clang++-14)
set(fuzz_src ${CMAKE_CURRENT_SOURCE_DIR}/can_decode_fuzz.cpp)
set(codec_dir ${CMAKE_SOURCE_DIR}/hil/can)
set(fuzz_inputs ${fuzz_src} ${codec_dir}/src/signals.cpp ${codec_dir}/src/codec.cpp ${codec_dir}/src/e2e.cpp)
file(GLOB fuzz_headers ${codec_dir}/include/lunar/hil/*.hpp)
set(fuzz_bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/can_decode_fuzz)
if(LUNAR_CLANGXX_FUZZ)
  add_custom_command(OUTPUT ${fuzz_bin}
    COMMAND ${LUNAR_CLANGXX_FUZZ} -std=c++20 -O1 -g -fno-omit-frame-pointer
            -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -I${codec_dir}/include -I${CMAKE_SOURCE_DIR}/tests/hil ${fuzz_inputs} -o ${fuzz_bin}
    DEPENDS ${fuzz_inputs} ${fuzz_headers} ${CMAKE_SOURCE_DIR}/tests/hil/message_fields.hpp
    COMMENT "clang++-14 -fsanitize=fuzzer,address,undefined: can_decode_fuzz"
    VERBATIM)
  add_custom_target(can_decode_fuzz ALL DEPENDS ${fuzz_bin})
  add_test(NAME fuzz.can_decode
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${fuzz_bin} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/can_decode
            ${CMAKE_CURRENT_BINARY_DIR}/can_decode_work 15)
else()
  add_test(NAME fuzz.can_decode COMMAND sh -c "echo 'fuzz.can_decode: FAIL: clang++-14 not found (deploy/setup.sh installs clang-14 libclang-rt-14-dev)'; exit 1")
endif()
set_tests_properties(fuzz.can_decode PROPERTIES LABELS unit TIMEOUT 120
                     ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")

# libFuzzer on the MCAP reader and the IDL decoder of lunar-monitor info / export / replay; the
# seeds are small recordings (real schemas and messages of three topics, zstd and stored chunks).
set(mcap_fuzz_src ${CMAKE_CURRENT_SOURCE_DIR}/mcap_read_fuzz.cpp)
set(mcap_fuzz_inputs ${mcap_fuzz_src} ${CMAKE_SOURCE_DIR}/common/src/mcap_reader.cpp
                     ${CMAKE_SOURCE_DIR}/services/monitor/core/omgidl.cpp)
set(mcap_fuzz_bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/mcap_read_fuzz)
if(LUNAR_CLANGXX_FUZZ)
  add_custom_command(OUTPUT ${mcap_fuzz_bin}
    COMMAND ${LUNAR_CLANGXX_FUZZ} -std=c++20 -O1 -g -fno-omit-frame-pointer
            -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -I${CMAKE_SOURCE_DIR}/common/include -I${CMAKE_SOURCE_DIR}/services/monitor/core/include
            ${mcap_fuzz_inputs} -lz -lzstd -o ${mcap_fuzz_bin}
    DEPENDS ${mcap_fuzz_inputs} ${CMAKE_SOURCE_DIR}/common/include/lunar/common/mcap_reader.hpp
            ${CMAKE_SOURCE_DIR}/common/src/mcap_records.hpp
            ${CMAKE_SOURCE_DIR}/services/monitor/core/include/lunar/monitor/omgidl.hpp
    COMMENT "clang++-14 -fsanitize=fuzzer,address,undefined: mcap_read_fuzz"
    VERBATIM)
  add_custom_target(mcap_read_fuzz ALL DEPENDS ${mcap_fuzz_bin})
  add_test(NAME fuzz.mcap_read
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${mcap_fuzz_bin} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/mcap_read
            ${CMAKE_CURRENT_BINARY_DIR}/mcap_read_work 20)
else()
  add_test(NAME fuzz.mcap_read COMMAND sh -c "echo 'fuzz.mcap_read: FAIL: clang++-14 not found (deploy/setup.sh installs clang-14 libclang-rt-14-dev)'; exit 1")
endif()
set_tests_properties(fuzz.mcap_read PROPERTIES LABELS unit TIMEOUT 120
                     ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
