# isoray-mpi run under mpirun against the single-process CLI. Labelled mpi,
# not unit: the sanitizer jobs (ctest -L unit) leave them out, as Open MPI is
# built with neither sanitizer; the README's test command runs them.
find_package(nlohmann_json 3 REQUIRED)
add_executable(mpi_test mpi_test.cpp)
target_link_libraries(mpi_test PRIVATE isoray::engine isoray_test_support
  isoray_test_main isoray_warnings nlohmann_json::nlohmann_json)
target_compile_definitions(mpi_test PRIVATE
  ISORAY_MPI="$<TARGET_FILE:isoray_mpi>" ISORAY_CLI="$<TARGET_FILE:isoray>"
  ISORAY_MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_dependencies(mpi_test isoray_mpi isoray)
isoray_discover_tests(mpi_test mpi)
