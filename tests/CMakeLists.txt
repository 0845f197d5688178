# One GoogleTest binary; every tests/*.cpp file is part of it. Tests find the shared meshes
# through DYNREMESH_MESH_DIR (default: ../shared/meshes next to the repository).
file(GLOB DYNREMESH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dynremesh_tests ${DYNREMESH_TEST_SOURCES})
dynremesh_link_allocator(dynremesh_tests)
if(TARGET dynremesh_allocator)
  target_compile_definitions(dynremesh_tests PRIVATE DYNREMESH_EXPECT_JEMALLOC=1)
endif()
target_link_libraries(dynremesh_tests PRIVATE dynremesh_core GTest::gtest GTest::gtest_main)
get_filename_component(DYNREMESH_DEFAULT_MESH_DIR "${PROJECT_SOURCE_DIR}/../shared/meshes" ABSOLUTE)
set(DYNREMESH_MESH_DIR "${DYNREMESH_DEFAULT_MESH_DIR}" CACHE PATH "Folder of the shared test meshes")
target_compile_definitions(dynremesh_tests PRIVATE
  DYNREMESH_MESH_DIR="${DYNREMESH_MESH_DIR}"
  DYNREMESH_CLI="$<TARGET_FILE:dynremesh>")
add_dependencies(dynremesh_tests dynremesh)
include(GoogleTest)
gtest_discover_tests(dynremesh_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
if(TARGET dynremesh_service)
  target_link_libraries(dynremesh_tests PRIVATE dynremesh_service dynremesh_client)
  target_compile_definitions(dynremesh_tests PRIVATE DYNREMESH_HAVE_SERVICE=1
    DYNREMESH_CLIENT_CLI="$<TARGET_FILE:dynremesh-client>"
    DYNREMESH_SERVER_CLI="$<TARGET_FILE:dynremesh-server>")
  add_dependencies(dynremesh_tests dynremesh-client dynremesh-server)
endif()
