# libFuzzer build (ISORAY_BUILD_FUZZ, clang only). Included before the
# libraries, so that every isoray target is compiled with coverage
# instrumentation plus AddressSanitizer and UBSan (-fsanitize=fuzzer-no-link:
# instrumented, but without libFuzzer's main); only the fuzz_* executables
# link libFuzzer itself (tests/fuzz/CMakeLists.txt).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ISORAY_BUILD_FUZZ needs clang (libFuzzer), e.g. "
    "CC=clang-14 CXX=clang++-14; this is ${CMAKE_CXX_COMPILER_ID}")
endif()
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
  -fno-sanitize-recover=undefined -fno-omit-frame-pointer
  # engine/cell/configuration_table.cpp builds its 256-case table in a constexpr
  # evaluation longer than clang's default limit of 2^20 steps (GCC's limit
  # is larger).
  -fconstexpr-steps=16777216)
add_link_options(-fsanitize=address,undefined)
# engine/io/read_volume.cpp then tells LeakSanitizer of Teem's gzip leak.
add_compile_definitions(ISORAY_LSAN_TEEM_HOOK)
