#pragma once
// A counting allocator for tests that prove a code path never touches the heap.
//
//   #include "allocation_counter.hpp"   // in exactly ONE translation unit of the executable
//   ...
//   mcbf::test::AllocationCounter counter;   // starts counting
//   do_the_control_step();
//   EXPECT_EQ(counter.count(), 0u);          // allocations since construction (or reset())
//
// It replaces the global operator new/delete (every form: array, nothrow, aligned). On glibc it
// also interposes malloc, calloc, realloc and the aligned C allocators, which is what catches
// Eigen's dynamic matrices (Eigen allocates with std::malloc, not operator new); operator new
// then forwards to that malloc, so one `new` counts once. Under AddressSanitizer or ThreadSanitizer,
// which own malloc, the sanitizer's allocation hook counts instead: every malloc and every `new`
// (which forwards to malloc) once, as without them. Define MCBF_ALLOCATION_COUNTER_NO_MALLOC before
// including it to count operator new only.
//
// The replacement functions are not inline (the standard forbids it), hence the one-TU rule;
// each tests/cpp/test_*.cpp is its own executable, so including it in one test file is fine.
// Counters are process-wide and nest: counting is on while any AllocationCounter is alive.

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define MCBF_ALLOCATION_COUNTER_SANITIZER_HOOK 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define MCBF_ALLOCATION_COUNTER_SANITIZER_HOOK 1
#endif
#endif
#if defined(MCBF_ALLOCATION_COUNTER_SANITIZER_HOOK) && !defined(MCBF_ALLOCATION_COUNTER_NO_MALLOC)
// The sanitizer runtimes' hook interface (declared here: GCC installs no header for it).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
#define MCBF_ALLOCATION_COUNTER_COUNTS_MALLOC 1
#elif defined(__GLIBC__) && !defined(MCBF_ALLOCATION_COUNTER_NO_MALLOC)
#define MCBF_ALLOCATION_COUNTER_INTERPOSES_MALLOC 1
#define MCBF_ALLOCATION_COUNTER_COUNTS_MALLOC 1
#endif

namespace mcbf::test {

namespace detail {
inline std::atomic<int> g_active{0};
inline std::atomic<std::size_t> g_allocations{0};
inline void note_allocation() {
  if (g_active.load(std::memory_order_relaxed) > 0) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace detail

/// Counts heap allocations (operator new, and malloc & co. on glibc) made while it is alive.
class AllocationCounter {
 public:
  AllocationCounter() : start_(detail::g_allocations.load()) { detail::g_active.fetch_add(1); }
  ~AllocationCounter() { detail::g_active.fetch_sub(1); }
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  /// Allocations since construction or the last reset().
  std::size_t count() const { return detail::g_allocations.load() - start_; }
  /// Starts the count again from zero.
  void reset() { start_ = detail::g_allocations.load(); }

 private:
  std::size_t start_;
};

/// True when malloc itself is counted (so Eigen's dynamic allocations are caught too).
constexpr bool counts_malloc() {
#if defined(MCBF_ALLOCATION_COUNTER_COUNTS_MALLOC)
  return true;
#else
  return false;
#endif
}

}  // namespace mcbf::test

#if defined(MCBF_ALLOCATION_COUNTER_COUNTS_MALLOC) && !defined(MCBF_ALLOCATION_COUNTER_INTERPOSES_MALLOC)
// The sanitizer calls this on every allocation it serves (malloc & co., and the malloc of operator
// new below); it must not allocate, and does not.
namespace mcbf::test::detail {
inline void sanitizer_malloc_hook(const volatile void*, std::size_t) { note_allocation(); }
inline void sanitizer_free_hook(const volatile void*) {}
inline const int g_sanitizer_hooks =
    __sanitizer_install_malloc_and_free_hooks(&sanitizer_malloc_hook, &sanitizer_free_hook);
}  // namespace mcbf::test::detail
#define MCBF_ALLOCATION_COUNTER_NOTE_NEW() ((void)0)
#elif defined(MCBF_ALLOCATION_COUNTER_INTERPOSES_MALLOC)
// clang's <mm_malloc.h> (which Eigen includes) declares posix_memalign without glibc's noexcept; a
// system header may, once it comes before the definition below, which then matches glibc's.
#if defined(__clang__) && __has_include(<mm_malloc.h>)
#include <mm_malloc.h>
#endif
// glibc exports its allocator under these names, so the interposed C functions can forward.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t n) noexcept {
  mcbf::test::detail::note_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t n) noexcept {
  mcbf::test::detail::note_allocation();
  return __libc_calloc(count, n);
}
void* realloc(void* p, std::size_t n) noexcept {
  mcbf::test::detail::note_allocation();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) noexcept {
  mcbf::test::detail::note_allocation();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  mcbf::test::detail::note_allocation();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) noexcept {
  mcbf::test::detail::note_allocation();
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"
#define MCBF_ALLOCATION_COUNTER_NOTE_NEW() ((void)0)
#else
#define MCBF_ALLOCATION_COUNTER_NOTE_NEW() ::mcbf::test::detail::note_allocation()
#endif

namespace mcbf::test::detail {
inline void* counted_new(std::size_t n) {
  MCBF_ALLOCATION_COUNTER_NOTE_NEW();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
inline void* counted_new_aligned(std::size_t n, std::size_t alignment) {
  MCBF_ALLOCATION_COUNTER_NOTE_NEW();
  void* p = nullptr;
  if (posix_memalign(&p, alignment < sizeof(void*) ? sizeof(void*) : alignment, n ? n : 1) == 0 && p) return p;
  throw std::bad_alloc();
}
}  // namespace mcbf::test::detail

void* operator new(std::size_t n) { return mcbf::test::detail::counted_new(n); }
void* operator new[](std::size_t n) { return mcbf::test::detail::counted_new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return mcbf::test::detail::counted_new(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return mcbf::test::detail::counted_new(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t n, std::align_val_t a) {
  return mcbf::test::detail::counted_new_aligned(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return mcbf::test::detail::counted_new_aligned(n, static_cast<std::size_t>(a));
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return mcbf::test::detail::counted_new_aligned(n, static_cast<std::size_t>(a));
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return mcbf::test::detail::counted_new_aligned(n, static_cast<std::size_t>(a));
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
