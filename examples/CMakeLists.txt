add_subdirectory(isoray)
