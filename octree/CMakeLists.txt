# isoray::octree — cells, keys, neighbours and traversal; never isosurfaces.
add_library(isoray_octree
  octree.cpp
  validate.cpp
  subdivide.cpp
  dual_traversal.cpp
  neighbours.cpp
  coarsen.cpp
)
add_library(isoray::octree ALIAS isoray_octree)
set_target_properties(isoray_octree PROPERTIES EXPORT_NAME octree
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(isoray_octree PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/isoray>)
target_compile_features(isoray_octree PUBLIC cxx_std_20)
target_link_libraries(isoray_octree PRIVATE $<BUILD_INTERFACE:isoray_warnings>
  $<BUILD_INTERFACE:isoray_codegen>)
if(ISORAY_WITH_TBB)
  target_link_libraries(isoray_octree PUBLIC TBB::tbb)
  target_compile_definitions(isoray_octree PUBLIC ISORAY_WITH_TBB)
endif()
install(TARGETS isoray_octree EXPORT isorayCoreTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/isoray/octree
  FILES_MATCHING PATTERN "*.h")
