# INTERFACE target carrying the project's warning flags (and the sanitizer
# flags when ISORAY_SANITIZE is on). Every isoray target links it privately.
add_library(isoray_warnings INTERFACE)
target_compile_options(isoray_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${ISORAY_WERROR}>:-Werror>)
if(ISORAY_SANITIZE)
  target_compile_options(isoray_warnings INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(isoray_warnings INTERFACE -fsanitize=address,undefined)
endif()
install(TARGETS isoray_warnings EXPORT isorayTargets)
