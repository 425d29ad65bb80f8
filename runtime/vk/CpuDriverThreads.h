#pragma once
// The render threads of a CPU Vulkan driver (llvmpipe's "llvmpipe-N" rasterizer threads,
// which lavapipe starts with the device) run below the process's own threads.
//
// Why: on a CPU host the "GPU" is the same cores that encode, send and (on one machine)
// decode the thin peers' frames. Rendering is throughput work, a frame's streaming is
// latency work; at equal priority the scheduler shares the cores evenly, so every slice
// waits behind the next frame's rasterizer. By default the driver's threads take Linux's
// SCHED_IDLE policy: a thread of normal policy that wakes takes the core at once, and the
// rasterizer keeps every cycle nobody else wants. A nice value (1..19) is the milder
// choice: the rasterizer then keeps a share of a busy machine (nice 10: ~1/10 of a nice-0
// thread's). Lowering a thread needs no privilege; raising it back would, so only the
// driver's threads are touched, never the caller's.
//
// Threads: any; reads /proc/self/task (Linux). Elsewhere it does nothing.
#include <cstddef>
#include <string>
#include <vector>

namespace lantern::vk {

// How the driver's render threads run: kCpuDriverIdle (SCHED_IDLE), a nice value 1..19, or
// 0 (left as they are).
inline constexpr int kCpuDriverIdle = 20;
std::string cpuDriverPriorityName(int priority);  // "SCHED_IDLE", "nice 10", "unchanged"

struct CpuDriverThreads {
    size_t found = 0;    // threads whose name says they are the CPU driver's
    size_t lowered = 0;  // of them, those now at `priority` or below
    std::string error;   // the first failure, with the thread id; empty if none
};

// Every thread of this process whose name starts with `prefix` to `priority` (above).
// A thread already lower is left as it is.
CpuDriverThreads lowerCpuDriverThreads(int priority, const std::string& prefix = "llvmpipe-");

// The scheduling of each thread of this process named `prefix`*; tests and logs.
struct ThreadPriority {
    int tid = 0;
    bool idle = false;  // SCHED_IDLE
    int nice = 0;
};
std::vector<ThreadPriority> cpuDriverThreadPriority(const std::string& prefix = "llvmpipe-");

}  // namespace lantern::vk
