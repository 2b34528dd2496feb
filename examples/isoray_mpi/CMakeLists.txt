# isoray-mpi: a volume meshed across MPI ranks (Open MPI from Debian's
# openmpi-bin and libopenmpi-dev; docs/mpi.md).
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(isoray_mpi main.cpp)
set_target_properties(isoray_mpi PROPERTIES OUTPUT_NAME isoray-mpi
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# The CLI's input flags (examples/isoray) and examples/common's header-only
# parts (progress, atomic text files).
target_include_directories(isoray_mpi PRIVATE ${PROJECT_SOURCE_DIR}/examples/isoray
  ${PROJECT_SOURCE_DIR}/examples/common)
target_link_libraries(isoray_mpi PRIVATE isoray::engine MPI::MPI_CXX CLI11::CLI11
  nlohmann_json::nlohmann_json isoray_warnings)
install(TARGETS isoray_mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
