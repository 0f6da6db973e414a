#pragma once

namespace mvf {

// glibc gives a freed block above its mmap threshold (which adapts up to 32 MiB) back to the
// kernel at once, and trims the heap's top beyond twice that. A pipeline that allocates and
// frees the same large buffers frame after frame then has every page of them faulted in and
// zeroed again each time: OpenCV's SIFT builds a scale space of about 200 MiB for a 1280x720
// image (it doubles the image first), in blocks of up to 15 MiB. This keeps freed memory in the
// process for the next frame (the peak is unchanged; what the process holds stays at its peak).
// 120 SIFT passes at 1280x720 on two cores: 470k -> 137k page faults, 13.3 -> 12.2 s.
// One arena, tcmalloc and jemalloc were tried beside it
// (docs/decisions/2026-12-22-allocator-keeps-freed-memory-only.md).
// Call once at the start of a program, before it starts threads.
void KeepFreedMemory();

}  // namespace mvf
