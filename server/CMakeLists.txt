# dynremesh_service: sessions, delta encoding and the gRPC service; dynremesh-server: its binary.
add_library(dynremesh_service STATIC delta.cpp service.cpp server.cpp checkpoint.cpp
            session_checkpoint.cpp metrics.cpp engine_params.cpp session_edits.cpp
            frame_quality.cpp session_distance.cpp session_picture.cpp)
target_include_directories(dynremesh_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynremesh_service PUBLIC dynremesh_core dynremesh_proto dynremesh_codec
                      gRPC::grpc++ gRPC::grpc++_reflection prometheus-cpp::pull Threads::Threads)

add_executable(dynremesh-server main.cpp)
dynremesh_link_allocator(dynremesh-server)
target_link_libraries(dynremesh-server PRIVATE dynremesh_service CLI11::CLI11)
