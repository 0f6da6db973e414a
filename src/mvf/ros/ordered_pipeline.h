// Work on the records of a bag in parallel, handed on in file order: decompressing and checking
// the chunks is most of the time of reading a bag, and the visitor of its messages must see them
// one at a time, in order.
#pragma once

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

namespace mvf {

// Calls `prepare(i)` for i in [0, count) in parallel (a few ahead of the consumer per thread) and
// `consume(i, prepared)` in order of i on one thread at a time. An exception from either stops
// the pipeline and propagates.
template <class Prepare, class Consume>
void PrepareInParallelConsumeInOrder(std::size_t count, Prepare prepare, Consume consume) {
  using Prepared = decltype(prepare(std::size_t{0}));
  // The prepared items live here, not in the pipeline's tokens: when a stage throws, TBB cancels
  // the pipeline without destroying the items in flight, and these are destroyed with the vector.
  std::vector<std::optional<Prepared>> slots(count);
  std::size_t next = 0;
  const std::size_t tokens = 2 * static_cast<std::size_t>(tbb::this_task_arena::max_concurrency());
  tbb::parallel_pipeline(
      tokens,
      tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& control) {
                                            if (next == count) control.stop();
                                            return next++;
                                          }) &
          tbb::make_filter<std::size_t, std::size_t>(tbb::filter_mode::parallel,
                                                     [&](std::size_t i) {
                                                       slots[i].emplace(prepare(i));
                                                       return i;
                                                     }) &
          tbb::make_filter<std::size_t, void>(tbb::filter_mode::serial_in_order, [&](std::size_t i) {
            Prepared item = std::move(*slots[i]);
            slots[i].reset();
            consume(i, std::move(item));
          }));
}

}  // namespace mvf
