# Separate projects that use an installed isoray the way a user would,
# built by the ctest `InstallConsumer.FindPackageAndLink` (see
# tests/CMakeLists.txt and run_consumer.cmake):
#   -DISORAY_CONSUMER=core    find_package(isoray COMPONENTS core), link
#                             isoray::core only (consumer.cpp);
#   -DISORAY_CONSUMER=engine  find_package(isoray), link isoray::engine
#                             (consumer_engine.cpp: also writes and scores).
cmake_minimum_required(VERSION 3.25)
project(isoray_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
if(ISORAY_CONSUMER STREQUAL "core")
  find_package(isoray REQUIRED COMPONENTS core)
  add_executable(consumer consumer.cpp)
  target_link_libraries(consumer PRIVATE isoray::core)
else()
  find_package(isoray REQUIRED)
  add_executable(consumer consumer_engine.cpp)
  target_link_libraries(consumer PRIVATE isoray::engine)
endif()
