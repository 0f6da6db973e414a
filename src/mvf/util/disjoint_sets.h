// Union-find over the integers [0, n): path halving, the smaller root becomes the parent, so the
// root of a set is its smallest element and the result does not depend on the order of unions.
#pragma once

#include <numeric>
#include <vector>

namespace mvf {

class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }

  int Find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }

  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a < b) {
      parent_[b] = a;
    } else if (b < a) {
      parent_[a] = b;
    }
  }

 private:
  std::vector<int> parent_;
};

}  // namespace mvf
