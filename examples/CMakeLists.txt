add_subdirectory(common)
add_subdirectory(isoray)
add_subdirectory(terrain)
add_subdirectory(sculpt)
