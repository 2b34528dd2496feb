cmake_minimum_required(VERSION 3.25)
project(isoray VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Adaptive octree dual contouring by ray intersection")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ISORAY_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(ISORAY_BUILD_BENCH "Build the Google Benchmark binaries" ${PROJECT_IS_TOP_LEVEL})
# The sanitizer jobs run the unit label only: building the slow-labelled
# test programs there would cost build time for nothing.
option(ISORAY_BUILD_SLOW_TESTS "Build the tests labelled slow" ON)
option(ISORAY_BUILD_EXAMPLES "Build the isoray CLI and examples" ${PROJECT_IS_TOP_LEVEL})
option(ISORAY_WERROR "Treat warnings as errors" OFF)
option(ISORAY_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
option(ISORAY_WITH_TBB "Parallel stages through oneTBB" ON)
option(ISORAY_WITH_MPI "Build isoray-mpi and its tests (Open MPI)" ON)
option(ISORAY_BUILD_FUZZ "Build the libFuzzer targets (clang; tests/fuzz)" OFF)

include(GNUInstallDirs)
include(cmake/Warnings.cmake)
include(cmake/Codegen.cmake)
include(cmake/Dependencies.cmake)
if(ISORAY_BUILD_FUZZ)
  include(cmake/Fuzz.cmake)  # flags for every target: before the libraries
endif()

add_subdirectory(octree)
add_subdirectory(engine)
if(ISORAY_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(ISORAY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ISORAY_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(ISORAY_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Install + export: `find_package(isoray)` gives isoray::engine (all
# layers); `find_package(isoray COMPONENTS core)` only isoray::core and
# what it needs (cmake/isorayConfig.cmake.in).
include(CMakePackageConfigHelpers)
foreach(layer Core Io Quality)
  install(EXPORT isoray${layer}Targets NAMESPACE isoray::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/isoray)
endforeach()
configure_package_config_file(cmake/isorayConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/isorayConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/isoray)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/isorayConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/isorayConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/isorayConfigVersion.cmake
              cmake/DependenciesCore.cmake
              cmake/DependenciesIo.cmake
              cmake/DependenciesQuality.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/isoray)
