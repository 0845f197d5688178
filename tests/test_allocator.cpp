// The executables' allocator (cmake/Allocator.cmake): jemalloc, with the compiled-in options of
// cmake/jemalloc_config.cpp. The options live in a symbol that only jemalloc reads, so a build
// that dropped it would still link and run, only slower: this test is what notices.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdlib>

namespace {

using Mallctl = int (*)(const char*, void*, std::size_t*, void*, std::size_t);

Mallctl find_mallctl() { return reinterpret_cast<Mallctl>(dlsym(RTLD_DEFAULT, "mallctl")); }

TEST(Allocator, ExecutablesAllocateWithJemallocOnHugePages) {
#ifndef DYNREMESH_EXPECT_JEMALLOC
  GTEST_SKIP() << "built without jemalloc (DYNREMESH_JEMALLOC off, or a sanitizer build)";
#else
  const Mallctl mallctl = find_mallctl();
  ASSERT_NE(mallctl, nullptr) << "jemalloc is not this process's allocator";
  const char* thp = nullptr;
  std::size_t size = sizeof(thp);
  ASSERT_EQ(mallctl("opt.thp", &thp, &size, nullptr, 0), 0);
  ASSERT_NE(thp, nullptr);
  if (std::getenv("MALLOC_CONF") != nullptr) GTEST_SKIP() << "MALLOC_CONF overrides the options";
  EXPECT_STREQ(thp, "always");
#endif
}

}  // namespace
