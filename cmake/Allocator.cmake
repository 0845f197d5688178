# The executables' allocator: jemalloc with transparent huge pages (cmake/jemalloc_config.cpp).
# The geometry allocates millions of small blocks (local maps, C(Delta) sets, planned moves)
# spread over a few hundred MB, and on this project's machines (virtual, 4 KB pages) glibc's
# malloc pays for it in page faults and TLB misses: with huge pages the same runs fault ~25x
# less and take 8-10 % less time (docs/engine.md). core/ stays allocator-neutral: the choice is
# the executables'. Off under the sanitizers, which bring their own allocator.
option(DYNREMESH_JEMALLOC "Link the executables with jemalloc, huge pages on" ON)

if(DYNREMESH_JEMALLOC AND DYNREMESH_SANITIZE)
  message(STATUS "DYNREMESH_SANITIZE: the executables keep the sanitizers' allocator")
  set(DYNREMESH_JEMALLOC OFF)
endif()

if(DYNREMESH_JEMALLOC)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(JEMALLOC REQUIRED IMPORTED_TARGET jemalloc)
  # An object library: its one symbol (malloc_conf) is read by jemalloc, never referenced by
  # our code, so from a static archive the linker would drop it.
  add_library(dynremesh_allocator OBJECT ${CMAKE_CURRENT_LIST_DIR}/jemalloc_config.cpp)
  target_link_libraries(dynremesh_allocator PUBLIC PkgConfig::JEMALLOC)
endif()

# Links `target` with the allocator chosen above (nothing when it is the system's).
function(dynremesh_link_allocator target)
  if(TARGET dynremesh_allocator)
    target_link_libraries(${target} PRIVATE dynremesh_allocator)
  endif()
endfunction()
