#pragma once
// The latest value, handed from one thread to another without waiting: a triple buffer. One writer
// fills its own buffer and publishes it; one reader takes the latest published buffer when it wants.
// Neither ever waits for, locks against or allocates because of the other (one atomic exchange per
// publish and per take); a value published twice before the reader looks is simply superseded.
// The buffers are built once, at construction, so a T that holds storage (vectors sized up front)
// is copied into without allocating.

#include <atomic>
#include <cstdint>
#include <utility>

namespace mcbf {

template <class T>
class LatestSlot {
 public:
  /// Every buffer starts as a copy of `initial`.
  explicit LatestSlot(const T& initial = T{}) : buffers_{initial, initial, initial} {}
  LatestSlot(const LatestSlot&) = delete;
  LatestSlot& operator=(const LatestSlot&) = delete;

  // ---- the writer's side (one thread) ----
  /// The buffer to fill; its contents are whatever was published two values ago.
  T& writing() { return buffers_[write_]; }
  /// Publishes writing(): the reader's next take() gets it (or a later one).
  void publish() {
    const std::uint8_t previous =
        middle_.exchange(static_cast<std::uint8_t>(write_ | kFresh), std::memory_order_acq_rel);
    write_ = previous & kIndex;
  }

  // ---- the reader's side (one thread) ----
  /// Takes the latest published value if there is one it has not taken; returns whether it did.
  bool take() {
    if (!(middle_.load(std::memory_order_relaxed) & kFresh)) return false;
    const std::uint8_t previous = middle_.exchange(read_, std::memory_order_acq_rel);
    read_ = previous & kIndex;
    return true;
  }
  /// The value last taken (the initial value before the first take()); the reader's own until its
  /// next take(), so it may move from it (swap its storage out) as long as the storage is as large.
  T& taken() { return buffers_[read_]; }
  const T& taken() const { return buffers_[read_]; }

 private:
  static constexpr std::uint8_t kIndex = 0x3, kFresh = 0x4;
  T buffers_[3];
  // Which buffer each side holds; the third is in the middle, marked fresh when published and not taken.
  // The indices are each one side's own; only middle_ is shared.
  std::uint8_t write_ = 0, read_ = 1;
  alignas(64) std::atomic<std::uint8_t> middle_{2};
};

}  // namespace mcbf
