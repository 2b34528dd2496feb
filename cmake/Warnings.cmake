# INTERFACE target carrying the project's warning flags (and the sanitizer
# flags when ISORAY_SANITIZE or ISORAY_SANITIZE_THREAD is on). Every isoray
# target links it privately.
add_library(isoray_warnings INTERFACE)
target_compile_options(isoray_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${ISORAY_WERROR}>:-Werror>)
# Sanitizer builds are Debug (assertions on) at -O1: AddressSanitizer's
# recommended level, and -O0's unoptimised Eigen made the unit tests the
# largest part of CI's time (scripts/tsan.sh builds at -O2 for the same
# reason). GCC 12 at -O1 with the sanitizers reports
# maybe-uninitialized inside OpenMesh's property vectors (its T() temporaries),
# which the release build (-O3, same -Werror) does not: off here only.
# -g1 (line tables, after CMAKE_CXX_FLAGS_DEBUG's -g on the command line, so
# it is the level used): enough for symbolised sanitizer stack traces, and
# full debug info (types, variables) costs compile time in the template-heavy
# CGAL and Eigen units.
if(ISORAY_SANITIZE)
  target_compile_options(isoray_warnings INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
    $<$<CONFIG:Debug>:-O1> $<$<CONFIG:Debug>:-g1> $<$<CONFIG:Debug>:-Wno-maybe-uninitialized>)
  target_link_options(isoray_warnings INTERFACE -fsanitize=address,undefined)
  # engine/io/read_volume.cpp then tells LeakSanitizer of Teem's gzip leak.
  target_compile_definitions(isoray_warnings INTERFACE ISORAY_LSAN_TEEM_HOOK)
endif()
install(TARGETS isoray_warnings EXPORT isorayCoreTargets)

# ThreadSanitizer only sees the synchronisation of code built with it: link a
# oneTBB built with -fsanitize=thread too (scripts/tsan.sh builds one), or
# TBB's own handoffs between workers show up as races.
option(ISORAY_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
if(ISORAY_SANITIZE AND ISORAY_SANITIZE_THREAD)
  message(FATAL_ERROR "ISORAY_SANITIZE and ISORAY_SANITIZE_THREAD cannot be "
    "combined: AddressSanitizer and ThreadSanitizer exclude each other")
endif()
if(ISORAY_SANITIZE_THREAD)
  # GCC 12 with TSan at -O2 flags subscripts past a 4-element array inside
  # std::sort's inlined insertion sort over it, where the Release and ASan
  # builds of the same code (the latter checking every access) do not.
  target_compile_options(isoray_warnings INTERFACE
    -fsanitize=thread -fno-omit-frame-pointer
    $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds>)
  target_link_options(isoray_warnings INTERFACE -fsanitize=thread)
endif()
