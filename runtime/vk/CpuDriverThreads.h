#pragma once
// The render threads of a CPU Vulkan driver (llvmpipe's "llvmpipe-N" rasterizer threads,
// which lavapipe starts with the device) run below the process's own threads.
//
// Why: on a CPU host the "GPU" is the same cores that encode, send and (on one machine)
// decode the thin peers' frames. Rendering is throughput work, a frame's streaming is
// latency work; at equal priority the scheduler shares the cores evenly, so every slice
// waits behind the next frame's rasterizer. A higher nice value on the driver's threads
// lets the streaming threads run first while rendering still takes every idle cycle.
// Raising a thread's nice value needs no privilege; it can't be undone unprivileged, so
// only the driver's threads are touched, never the caller's.
//
// Threads: any; reads /proc/self/task (Linux). Elsewhere it does nothing.
#include <cstddef>
#include <string>
#include <vector>

namespace lantern::vk {

struct CpuDriverThreads {
    size_t found = 0;    // threads whose name says they are the CPU driver's
    size_t lowered = 0;  // of them, those now at `nice` or above
    std::string error;   // the first failure, with the thread id; empty if none
};

// Every thread of this process whose name starts with `prefix` to at least `nice`
// (1..19). Threads already nicer are left as they are.
CpuDriverThreads lowerCpuDriverThreads(int nice, const std::string& prefix = "llvmpipe-");

// The nice value of each thread of this process named `prefix`*; tests and logs.
struct ThreadNice {
    int tid = 0;
    int nice = 0;
};
std::vector<ThreadNice> cpuDriverThreadNice(const std::string& prefix = "llvmpipe-");

}  // namespace lantern::vk
