# Benchmarks print figures side by side with the peers; they are programs, never timed tests.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  file(GLOB DYNREMESH_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(DYNREMESH_BENCH_SOURCES)
    add_executable(dynremesh_bench ${DYNREMESH_BENCH_SOURCES})
    target_link_libraries(dynremesh_bench PRIVATE dynremesh_core CGAL::CGAL CLI11::CLI11)
  endif()
else()
  message(STATUS "CGAL not found: the side-by-side benchmark is not built")
endif()

# The service benchmark (scripts/bench-service): frame sizes, encode times, frames/s, edit latency.
if(TARGET dynremesh_service)
  add_executable(dynremesh_service_bench service/service_bench.cpp)
  target_link_libraries(dynremesh_service_bench PRIVATE dynremesh_service dynremesh_client
                        CLI11::CLI11)
  get_filename_component(DYNREMESH_BENCH_MESH_DIR "${PROJECT_SOURCE_DIR}/../shared/meshes" ABSOLUTE)
  target_compile_definitions(dynremesh_service_bench PRIVATE
    DYNREMESH_MESH_DIR="${DYNREMESH_BENCH_MESH_DIR}")
endif()
