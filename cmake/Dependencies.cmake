# Finds isoray's dependencies (all Debian 12 packages, see
# scripts/install-deps.sh). Shared by the build and by isorayConfig.cmake.
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.4 NO_MODULE)
find_dependency(OpenMesh)
if(NOT TARGET OpenMesh::Core)
  # Debian's OpenMesh config defines un-namespaced targets only.
  add_library(OpenMesh::Core ALIAS OpenMeshCore)
endif()
if(ISORAY_WITH_TBB OR NOT DEFINED ISORAY_WITH_TBB)
  find_dependency(TBB)
endif()

# Teem (NRRD) ships a config file with a non-relocatable layout on Debian;
# an imported target from the library and header is simpler and exact.
if(NOT TARGET isoray_teem)
  find_library(ISORAY_TEEM_LIBRARY NAMES teem REQUIRED)
  find_path(ISORAY_TEEM_INCLUDE_DIR NAMES teem/nrrd.h REQUIRED)
  add_library(isoray_teem UNKNOWN IMPORTED)
  set_target_properties(isoray_teem PROPERTIES
    IMPORTED_LOCATION "${ISORAY_TEEM_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${ISORAY_TEEM_INCLUDE_DIR}")
endif()

# CGAL (header-only on Debian 12, 5.5): exact predicates, AABB tree and box
# intersection for engine/score_quality.cpp.
find_dependency(CGAL)
# nlohmann-json for report files; PLplot (pngcairo device) for report plots.
# PLplot's own CMake config imports every binding Debian may not ship, so
# pkg-config is used instead.
find_dependency(nlohmann_json 3)
find_dependency(PkgConfig)
if(NOT TARGET PkgConfig::ISORAY_PLPLOT)
  pkg_check_modules(ISORAY_PLPLOT REQUIRED IMPORTED_TARGET plplot)
endif()
