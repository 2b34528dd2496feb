# What isoray::quality needs: PLplot (pngcairo device) for report plots.
# PLplot's own CMake config imports every binding Debian may not ship, so
# pkg-config is used instead. Shared by the build and by isorayConfig.cmake.
include(CMakeFindDependencyMacro)
find_dependency(PkgConfig)
if(NOT TARGET PkgConfig::ISORAY_PLPLOT)
  pkg_check_modules(ISORAY_PLPLOT REQUIRED IMPORTED_TARGET plplot)
endif()
