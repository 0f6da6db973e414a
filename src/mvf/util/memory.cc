#include "mvf/util/memory.h"

#include <malloc.h>

namespace mvf {

void KeepFreedMemory() {
  // A fixed threshold also stops glibc's adaptation. 256 MiB holds the scale space's blocks up to
  // 1920x1080 (33 MiB); glibc builds that refuse more than 32 MiB get 32.
  if (mallopt(M_MMAP_THRESHOLD, 256 << 20) == 0) mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace mvf
