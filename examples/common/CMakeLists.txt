# What the example apps share (common.cpp, render_meshes.cpp): progress on
# a terminal, percentiles, atomic text files, and OSMesa pictures.
find_package(PkgConfig REQUIRED)
# Off-screen OpenGL (Debian libosmesa6-dev) and PNG writing (libstb-dev).
pkg_check_modules(EXAMPLES_OSMESA REQUIRED IMPORTED_TARGET GLOBAL osmesa)
pkg_check_modules(EXAMPLES_STB REQUIRED IMPORTED_TARGET GLOBAL stb)  # the tests read PNGs with it
add_library(isoray_examples_common STATIC common.cpp render_meshes.cpp)
target_include_directories(isoray_examples_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(isoray_examples_common PUBLIC isoray::engine
  PRIVATE PkgConfig::EXAMPLES_OSMESA PkgConfig::EXAMPLES_STB isoray_warnings)
