# Finds isoray's dependencies for the build (all Debian 12 packages, see
# scripts/install-deps.sh): each layer's own list, which the installed
# package config also uses, and the header-only libraries no user of an
# installed isoray needs.
include(${CMAKE_CURRENT_LIST_DIR}/DependenciesCore.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/DependenciesIo.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/DependenciesQuality.cmake)

# CGAL 5.5 (header-only): exact predicates for the embedded meshers' and the
# scorer's crossing test (engine/mesh/triangles_intersect.cpp), the AABB
# tree and box intersection for scoring, stream I/O for OBJ/OFF. Without
# GMP its exact fallback is its own header-only Quotient<MP_Float> (exact
# all the same), so no isoray library or user links GMP or MPFR.
set(CGAL_DISABLE_GMP ON)
find_package(CGAL REQUIRED)
# nlohmann-json (header-only) for report files.
find_package(nlohmann_json 3 REQUIRED)
