# A separate project that uses an installed isoray the way a user would:
# find_package(isoray) and link isoray::engine. Built by the ctest
# `InstallConsumer.FindPackageAndLink` (see tests/CMakeLists.txt).
cmake_minimum_required(VERSION 3.25)
project(isoray_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(isoray REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE isoray::engine)
