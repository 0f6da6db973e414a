#include "mvf/util/memory.h"

#include <malloc.h>

#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

namespace mvf {
namespace {

TEST(KeepFreedMemory, ABlockOfAScaleSpaceComesFromTheHeapAndStaysThereWhenFreed) {
#ifdef __SANITIZE_ADDRESS__
  GTEST_SKIP() << "AddressSanitizer replaces glibc's allocator";
#endif
  KeepFreedMemory();
  constexpr std::size_t kBytes = 33u << 20;  // a 1920x1080 image doubled, in floats
  const struct mallinfo2 before = mallinfo2();
  void* block = std::malloc(kBytes);
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBytes);
  EXPECT_EQ(mallinfo2().hblks, before.hblks);  // not a mapping of its own
  std::free(block);
  EXPECT_GE(mallinfo2().fordblks, kBytes);  // free, and still the process's
}

}  // namespace
}  // namespace mvf
