# Installs the isoray build tree at BINARY_DIR into WORK/prefix, then builds
# and runs two consumer projects against it (tests/install/CMakeLists.txt):
#  - core: links isoray::core only. Its configure must find none of CGAL,
#    OpenMesh, nlohmann-json, PLplot or Teem, and its link line must name
#    none of them (nor GMP or MPFR) while naming libisoray_core and oneTBB;
#  - engine: links isoray::engine, writes a mesh and scores the file.
foreach(var BINARY_DIR SOURCE_DIR WORK)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_consumer.cmake needs -D${var}=...")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK}")
function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGV}\n${out}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install "${BINARY_DIR}" --prefix "${WORK}/prefix")

foreach(consumer core engine)
  set(build "${WORK}/build-${consumer}")
  run(${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${build}" -G "Unix Makefiles"
      "-DCMAKE_PREFIX_PATH=${WORK}/prefix" -DCMAKE_BUILD_TYPE=Release
      -DISORAY_CONSUMER=${consumer})
  run(${CMAKE_COMMAND} --build "${build}")
  run("${build}/consumer" "${build}")
endforeach()

# What the core consumer's configure found, and what it linked.
file(READ "${WORK}/build-core/CMakeCache.txt" cache)
foreach(found CGAL_DIR OpenMesh_DIR nlohmann_json_DIR ISORAY_TEEM_LIBRARY
              ISORAY_PLPLOT_FOUND)
  if(cache MATCHES "(^|\n)${found}:")
    message(FATAL_ERROR "the core consumer's configure looked for ${found}")
  endif()
endforeach()
file(READ "${WORK}/build-core/CMakeFiles/consumer.dir/link.txt" link)
string(TOLOWER "${link}" link_lower)
foreach(lib cgal gmp mpfr openmesh nlohmann plplot teem isoray_io isoray_quality)
  if(link_lower MATCHES "${lib}")
    message(FATAL_ERROR "the core consumer links ${lib}:\n${link}")
  endif()
endforeach()
foreach(lib libisoray_core libisoray_octree tbb)
  if(NOT link_lower MATCHES "${lib}")
    message(FATAL_ERROR "the core consumer's link line lacks ${lib}:\n${link}")
  endif()
endforeach()
message(STATUS "core consumer links: ${link}")
message(STATUS "both consumers built against the installed isoray and ran")
