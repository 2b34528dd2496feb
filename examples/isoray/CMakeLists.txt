add_executable(isoray main.cpp)
target_link_libraries(isoray PRIVATE isoray::engine isoray_warnings)
