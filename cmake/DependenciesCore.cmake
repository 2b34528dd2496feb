# What isoray::core (and isoray::octree) need of their users' builds:
# Eigen (public headers) and oneTBB (the parallel stages). Debian 12
# packages (scripts/install-deps.sh). Shared by the build and by
# isorayConfig.cmake.
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.4 NO_MODULE)
if(ISORAY_WITH_TBB OR NOT DEFINED ISORAY_WITH_TBB)
  find_dependency(TBB)
endif()
