# dynremesh_client: the frame-applying replica and a blocking client; dynremesh-client: its CLI.
add_library(dynremesh_client STATIC replica.cpp client.cpp loadtest.cpp session_options.cpp
            edit_options.cpp)
target_include_directories(dynremesh_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynremesh_client PUBLIC dynremesh_core dynremesh_proto dynremesh_codec
                      gRPC::grpc++ CLI11::CLI11)

add_executable(dynremesh-client main.cpp)
dynremesh_link_allocator(dynremesh-client)
target_link_libraries(dynremesh-client PRIVATE dynremesh_client CLI11::CLI11)
