#pragma once
// Real-time set-up of a control process, the way real-time robot controllers do it (Linux):
//
//   cpu            pin the calling thread (and what it starts later) to one core
//   fifo_priority  SCHED_FIFO at this priority (1..99): the kernel's ordinary tasks no longer take
//                  the core from it; only higher real-time priorities and interrupts do
//   lock_memory    mlockall(MCL_CURRENT | MCL_FUTURE): no page of the process is ever swapped out or
//                  faulted in from disk during a step; malloc is told never to give memory back
//                  (M_TRIM_THRESHOLD) and never to map fresh pages (M_MMAP_MAX = 0), so an
//                  allocation after start-up, if one happened, would still not fault
//   prefault       the stack (prefault_stack_bytes) and a heap reserve (prefault_heap_bytes) touched
//                  once at start-up, so the first steps do not take page faults either
//
// apply_realtime() is called once, before the loop; it changes nothing it was not asked to, and
// returns what failed, naming the option and the system's reason (no privilege: SCHED_FIFO and
// mlockall need root or CAP_SYS_NICE / CAP_IPC_LOCK). A caller decides whether that is fatal;
// mcbf-controller refuses to start, because a daemon asked for real-time guarantees must not run
// silently without them.

#include <malloc.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>

namespace mcbf {

struct RealtimeOptions {
  int cpu = -1;              ///< core to pin to; -1: any
  int fifo_priority = 0;     ///< SCHED_FIFO priority 1..99; 0: the ordinary scheduler
  bool lock_memory = false;  ///< mlockall, malloc kept from returning or mapping memory, prefaulting
  std::size_t prefault_stack_bytes = 512 * 1024;       ///< touched at start-up (with lock_memory)
  std::size_t prefault_heap_bytes = 16 * 1024 * 1024;  ///< malloc'ed, touched and freed (with lock_memory)

  bool any() const { return cpu >= 0 || fifo_priority > 0 || lock_memory; }
};

/// What apply_realtime() did: ok, or the first failure (option and reason).
struct RealtimeOutcome {
  bool ok = true;
  std::string error;  ///< e.g. "--rt-priority = 80: sched_setscheduler(SCHED_FIFO): Operation not permitted"
};

namespace detail {
// Touches `bytes` of fresh stack below this frame. noinline, and the buffer is written through a
// volatile pointer, so that the compiler neither inlines the frame away nor drops the writes.
__attribute__((noinline)) inline void prefault_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 64 * 1024;
  volatile unsigned char buffer[kChunk];
  const long page = sysconf(_SC_PAGESIZE) > 0 ? sysconf(_SC_PAGESIZE) : 4096;
  for (std::size_t i = 0; i < kChunk; i += static_cast<std::size_t>(page)) buffer[i] = 0;
  if (bytes > kChunk) prefault_stack(bytes - kChunk);
  buffer[0] = buffer[0];
}
}  // namespace detail

/// The system's range of SCHED_FIFO priorities is 1..99 on Linux; a value outside is refused by name.
inline RealtimeOutcome apply_realtime(const RealtimeOptions& o) {
  RealtimeOutcome out;
  auto fail = [&](const std::string& what) {
    out.ok = false;
    out.error = what + ": " + std::strerror(errno);
    return out;
  };
  if (o.cpu >= 0) {
    const long cores = sysconf(_SC_NPROCESSORS_CONF);
    if (o.cpu >= CPU_SETSIZE || (cores > 0 && o.cpu >= cores)) {
      errno = EINVAL;
      return fail("--cpu = " + std::to_string(o.cpu) + ": this machine has cores 0.." + std::to_string(cores - 1));
    }
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(o.cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0)
      return fail("--cpu = " + std::to_string(o.cpu) + ": sched_setaffinity");
  }
  if (o.lock_memory) {
    // Before mlockall: malloc's settings decide whether later frees unmap locked pages.
    mallopt(M_TRIM_THRESHOLD, -1);
    mallopt(M_MMAP_MAX, 0);
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) return fail("--lock-memory: mlockall");
    detail::prefault_stack(o.prefault_stack_bytes);
    if (o.prefault_heap_bytes > 0) {
      // Grown once and kept (no trimming): later allocations, if any, reuse these locked pages.
      auto* p = static_cast<unsigned char*>(std::malloc(o.prefault_heap_bytes));
      if (p == nullptr) {
        errno = ENOMEM;
        return fail("--lock-memory: prefaulting " + std::to_string(o.prefault_heap_bytes) + " bytes of heap");
      }
      const long page = sysconf(_SC_PAGESIZE) > 0 ? sysconf(_SC_PAGESIZE) : 4096;
      for (std::size_t i = 0; i < o.prefault_heap_bytes; i += static_cast<std::size_t>(page))
        reinterpret_cast<volatile unsigned char*>(p)[i] = 0;
      std::free(p);
    }
  }
  if (o.fifo_priority != 0) {
    const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
    if (o.fifo_priority < lo || o.fifo_priority > hi) {
      errno = EINVAL;
      return fail("--rt-priority = " + std::to_string(o.fifo_priority) + ": expected " + std::to_string(lo) + ".." +
                  std::to_string(hi));
    }
    sched_param p{};
    p.sched_priority = o.fifo_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0)
      return fail("--rt-priority = " + std::to_string(o.fifo_priority) + ": sched_setscheduler(SCHED_FIFO)");
  }
  return out;
}

/// The calling thread's scheduling as the kernel reports it, e.g. "SCHED_FIFO 80, cpu 1, memory locked".
inline std::string describe_realtime(const RealtimeOptions& o) {
  std::string s;
  const int policy = sched_getscheduler(0);
  if (policy == SCHED_FIFO) {
    sched_param p{};
    sched_getparam(0, &p);
    s = "SCHED_FIFO " + std::to_string(p.sched_priority);
  } else {
    s = "SCHED_OTHER";
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) == 1) {
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &set)) s += ", cpu " + std::to_string(c);
  } else {
    s += ", any cpu";
  }
  s += o.lock_memory ? ", memory locked" : ", memory not locked";
  return s;
}

}  // namespace mcbf
