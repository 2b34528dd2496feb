# isoray::octree — cells, keys, neighbours and traversal; never isosurfaces.
add_library(isoray_octree INTERFACE)
add_library(isoray::octree ALIAS isoray_octree)
set_target_properties(isoray_octree PROPERTIES EXPORT_NAME octree)
target_include_directories(isoray_octree INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/isoray>)
target_compile_features(isoray_octree INTERFACE cxx_std_20)
if(ISORAY_WITH_TBB)
  target_link_libraries(isoray_octree INTERFACE TBB::tbb)
  target_compile_definitions(isoray_octree INTERFACE ISORAY_WITH_TBB)
endif()
install(TARGETS isoray_octree EXPORT isorayTargets)
install(FILES parallel.h morton.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/isoray/octree)
