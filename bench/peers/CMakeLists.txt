# isoray_peers: times isoray's extractors against VTK's vtkFlyingEdges3D and
# OpenVDB's volumeToMesh on the same volumes (see peers_bench.cpp). Optional:
# built only when both peers are installed (scripts/bench-peers.sh installs
# them), so the normal build never depends on VTK or OpenVDB.

find_package(VTK COMPONENTS FiltersCore CommonDataModel CommonCore QUIET)

# OpenVDB ships no CMake config, only a find module; Debian installs it under
# <libdir>/cmake/OpenVDB. CMAKE_MODULE_PATH set here stays in this directory.
find_path(ISORAY_OPENVDB_MODULE_DIR FindOpenVDB.cmake
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB
        /usr/lib/cmake/OpenVDB /usr/local/lib/cmake/OpenVDB
        /usr/local/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB
  NO_DEFAULT_PATH)
if(ISORAY_OPENVDB_MODULE_DIR)
  list(APPEND CMAKE_MODULE_PATH ${ISORAY_OPENVDB_MODULE_DIR})
endif()
# FindOpenVDB.cmake find_package()s Boost iostreams and TBB as REQUIRED,
# which would stop the whole configure; check Boost quietly first.
find_package(Boost QUIET COMPONENTS iostreams)
if(Boost_FOUND)
  find_package(OpenVDB QUIET)
endif()

# isoray_error_curves needs OpenVDB alone.
if(OpenVDB_FOUND)
  add_executable(isoray_error_curves EXCLUDE_FROM_ALL error_curves.cpp)
  target_compile_options(isoray_error_curves PRIVATE -Wall -Wextra)
  target_link_libraries(isoray_error_curves PRIVATE isoray::engine OpenVDB::openvdb)
endif()

if(NOT VTK_FOUND OR NOT OpenVDB_FOUND)
  message(STATUS "bench/peers: VTK or OpenVDB not found; isoray_peers not built")
  return()
endif()

# VTK 9.1's vtkSMPTools.h is not valid C++20 (see vtk_smp.h); the one file
# that needs it is built as C++17.
add_library(isoray_peers_vtk_smp OBJECT EXCLUDE_FROM_ALL vtk_smp.cpp)
set_target_properties(isoray_peers_vtk_smp PROPERTIES CXX_STANDARD 17)
target_compile_options(isoray_peers_vtk_smp PRIVATE -Wall -Wextra)
target_link_libraries(isoray_peers_vtk_smp PRIVATE VTK::CommonCore)

# EXCLUDE_FROM_ALL: a plain build does not compile the peers even where
# they are installed; build the target by name (scripts/bench-peers.sh).
add_executable(isoray_peers EXCLUDE_FROM_ALL peers_bench.cpp)
# Plain -Wall -Wextra (no isoray_warnings, no -Werror): the peers' headers are
# not -Wpedantic clean. Their include directories come from imported targets
# and are therefore already SYSTEM, so their warnings stay silent.
target_compile_options(isoray_peers PRIVATE -Wall -Wextra)
target_link_libraries(isoray_peers PRIVATE isoray::engine isoray_peers_vtk_smp
  VTK::FiltersCore VTK::CommonDataModel VTK::CommonCore OpenVDB::openvdb)
