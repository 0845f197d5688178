# Benchmarks print figures side by side with the peers; they are programs, never timed tests.
get_filename_component(DYNREMESH_BENCH_MESH_DIR "${PROJECT_SOURCE_DIR}/../shared/meshes" ABSOLUTE)
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(dynremesh_bench bench_remesh.cpp)
  dynremesh_link_allocator(dynremesh_bench)
  target_link_libraries(dynremesh_bench PRIVATE dynremesh_core CGAL::CGAL CLI11::CLI11)
else()
  message(STATUS "CGAL not found: the side-by-side benchmark is not built")
endif()

# The service benchmark (scripts/bench-service): frame sizes, encode times, frames/s, edit latency.
if(TARGET dynremesh_service)
  add_executable(dynremesh_service_bench service/service_bench.cpp)
  dynremesh_link_allocator(dynremesh_service_bench)
  target_link_libraries(dynremesh_service_bench PRIVATE dynremesh_service dynremesh_client
                        CLI11::CLI11)
  target_compile_definitions(dynremesh_service_bench PRIVATE
    DYNREMESH_MESH_DIR="${DYNREMESH_BENCH_MESH_DIR}")
endif()

# Simplification against OpenMesh's quadric Decimater (OpenMeshTools, part of libopenmesh-dev).
if(TARGET OpenMeshTools)
  add_executable(dynremesh_bench_simplify bench_simplify.cpp)
  dynremesh_link_allocator(dynremesh_bench_simplify)
  target_link_libraries(dynremesh_bench_simplify PRIVATE dynremesh_core OpenMeshTools CLI11::CLI11)
  target_compile_definitions(dynremesh_bench_simplify PRIVATE
    DYNREMESH_BENCH_MESH_DIR="${DYNREMESH_BENCH_MESH_DIR}")
else()
  message(STATUS "OpenMeshTools not found: the simplification benchmark is not built")
endif()

# Modeling (thesis 4.4): hierarchy build, incremental remesh after an edit vs a rebuild, igea
# handle updates per second.
add_executable(dynremesh_bench_modeling bench_modeling.cpp)
dynremesh_link_allocator(dynremesh_bench_modeling)
target_link_libraries(dynremesh_bench_modeling PRIVATE dynremesh_core CLI11::CLI11)
target_compile_definitions(dynremesh_bench_modeling PRIVATE
  DYNREMESH_BENCH_MESH_DIR="${DYNREMESH_BENCH_MESH_DIR}")

# Semi-regular remeshing (thesis 4.3): time of the hierarchy and quality per level.
add_executable(dynremesh_bench_semiregular bench_semiregular.cpp)
dynremesh_link_allocator(dynremesh_bench_semiregular)
target_link_libraries(dynremesh_bench_semiregular PRIVATE dynremesh_core CLI11::CLI11)
target_compile_definitions(dynremesh_bench_semiregular PRIVATE
  DYNREMESH_BENCH_MESH_DIR="${DYNREMESH_BENCH_MESH_DIR}")

# The per-frame sampled Hausdorff estimate of the service: its cost next to an iteration's.
add_executable(dynremesh_bench_distance bench_distance_estimate.cpp)
dynremesh_link_allocator(dynremesh_bench_distance)
target_link_libraries(dynremesh_bench_distance PRIVATE dynremesh_core CLI11::CLI11)
target_compile_definitions(dynremesh_bench_distance PRIVATE
  DYNREMESH_BENCH_MESH_DIR="${DYNREMESH_BENCH_MESH_DIR}")

# Region-restricted remeshing (thesis 4.1): local maps against one map of the whole region.
add_executable(dynremesh_bench_region bench_region.cpp)
dynremesh_link_allocator(dynremesh_bench_region)
target_link_libraries(dynremesh_bench_region PRIVATE dynremesh_core CLI11::CLI11)
target_compile_definitions(dynremesh_bench_region PRIVATE
  DYNREMESH_BENCH_MESH_DIR="${DYNREMESH_BENCH_MESH_DIR}")
