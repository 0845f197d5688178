# The `dynremesh` command-line tool: a thin layer of subcommands over dynremesh_core.
file(GLOB DYNREMESH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dynremesh ${DYNREMESH_CLI_SOURCES})
dynremesh_link_allocator(dynremesh)
target_link_libraries(dynremesh PRIVATE dynremesh_core CLI11::CLI11)
