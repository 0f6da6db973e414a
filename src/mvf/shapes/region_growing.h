// 4-connected region growing on a row-major pixel grid, shared by the virtual depth maps'
// connectivity denoising and the geometric segmenter. Written here because OpenCV's connected
// components take a binary image and its flood fill an absolute range, while both users need
// their own pairwise test (a relative depth step, creases).
#pragma once

#include <vector>

namespace mvf {

// The 4-neighbours of pixel i of a w x h grid (row-major); -1 where outside.
inline void FourNeighbours(int i, int w, int h, int out[4]) {
  const int x = i % w, y = i / w;
  out[0] = x > 0 ? i - 1 : -1;
  out[1] = x + 1 < w ? i + 1 : -1;
  out[2] = y > 0 ? i - w : -1;
  out[3] = y + 1 < h ? i + w : -1;
}

// Regions of the pixels i with member(i): each grows from its first pixel (in row-major order)
// over 4-neighbours j with member(j) and connected(i, j). Returns each region's pixels; `label`
// (resized to w * h) gets each pixel's region index, or -1.
template <typename Member, typename Connected>
std::vector<std::vector<int>> GrowRegions(int w, int h, const Member& member, const Connected& connected,
                                          std::vector<int>* label) {
  label->assign(static_cast<std::size_t>(w) * h, -1);
  std::vector<std::vector<int>> regions;
  std::vector<int> stack;
  int neighbours[4];
  for (int start = 0; start < w * h; ++start) {
    if ((*label)[start] >= 0 || !member(start)) continue;
    const int id = static_cast<int>(regions.size());
    regions.emplace_back();
    stack.assign(1, start);
    (*label)[start] = id;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      regions[id].push_back(i);
      FourNeighbours(i, w, h, neighbours);
      for (int j : neighbours) {
        if (j < 0 || (*label)[j] >= 0 || !member(j) || !connected(i, j)) continue;
        (*label)[j] = id;
        stack.push_back(j);
      }
    }
  }
  return regions;
}

}  // namespace mvf
