# dynremesh_proto: C++ generated from proto/dynremesh/v1/*.proto with the system protoc and
# grpc_cpp_plugin (Debian: protobuf-compiler, protobuf-compiler-grpc).
find_program(DYNREMESH_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
find_program(DYNREMESH_PROTOC protoc REQUIRED)

set(_proto_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${_gen_dir})
set(_protos dynremesh/v1/remesh.proto grpc/health/v1/health.proto)
set(_gen_sources)
foreach(_p IN LISTS _protos)
  string(REGEX REPLACE "\\.proto$" "" _base ${_p})
  set(_outs ${_gen_dir}/${_base}.pb.cc ${_gen_dir}/${_base}.pb.h
            ${_gen_dir}/${_base}.grpc.pb.cc ${_gen_dir}/${_base}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${_outs}
    COMMAND ${DYNREMESH_PROTOC} --proto_path=${_proto_dir} --cpp_out=${_gen_dir}
            --grpc_out=${_gen_dir} --plugin=protoc-gen-grpc=${DYNREMESH_GRPC_CPP_PLUGIN}
            ${_proto_dir}/${_p}
    DEPENDS ${_proto_dir}/${_p}
    COMMENT "protoc ${_p}"
    VERBATIM)
  list(APPEND _gen_sources ${_outs})
endforeach()

add_library(dynremesh_proto STATIC ${_gen_sources})
target_include_directories(dynremesh_proto PUBLIC ${_gen_dir})
target_link_libraries(dynremesh_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
# Generated code is not ours to warn about.
target_compile_options(dynremesh_proto PRIVATE -w)

# The geometry wire codec (quantization, canonical face order, Draco), shared by server and
# client. No gRPC in it.
add_library(dynremesh_codec STATIC codec/codec.cpp)
target_include_directories(dynremesh_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dynremesh_codec PUBLIC draco::draco)
