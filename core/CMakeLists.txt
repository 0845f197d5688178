# dynremesh_core: the geometry library. No gRPC, no threads it did not ask for (the one it asks
# for: the multi-band hierarchy factors its independent level systems concurrently).
# One concept per file; every .cpp in this folder belongs to the library.
file(GLOB DYNREMESH_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dynremesh_core STATIC ${DYNREMESH_CORE_SOURCES})
target_include_directories(dynremesh_core PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(dynremesh_core PUBLIC OpenMeshCore Eigen3::Eigen spdlog::spdlog nlohmann_json::nlohmann_json
                      Threads::Threads)
target_compile_definitions(dynremesh_core PUBLIC _USE_MATH_DEFINES)
if(CHOLMOD_FOUND)
  # Only core/sparse_cholesky.cpp includes CHOLMOD: private to the library.
  target_link_libraries(dynremesh_core PRIVATE CHOLMOD::CHOLMOD)
  target_compile_definitions(dynremesh_core PRIVATE DYNREMESH_HAVE_CHOLMOD)
else()
  message(STATUS "CHOLMOD not found (libsuitesparse-dev): fairing systems use SimplicialLDLT")
endif()
