// The CPU driver's render threads run below the host's streaming threads
// (vk/CpuDriverThreads.h): a real lavapipe device, its real llvmpipe threads.
#include <doctest/doctest.h>
#include <sched.h>
#include <sys/resource.h>

#include <cstdlib>

#include "vk/CpuDriverThreads.h"
#include "vk/Device.h"

using namespace lantern;

namespace {

Result<std::unique_ptr<vk::Device>> makeDevice() {
    vk::DeviceDesc desc;
    desc.quiet = true;
    return vk::Device::create(desc);
}

std::unique_ptr<vk::Device> cpuDevice() {
    auto device = makeDevice();
    REQUIRE_MESSAGE(device.ok(), (device.ok() ? "" : device.error()));
    REQUIRE_MESSAGE(
        (*device)->info().type == VK_PHYSICAL_DEVICE_TYPE_CPU,
        "this machine's device is not a CPU device (lavapipe): ", (*device)->info().name);
    return std::move(*device);
}

}  // namespace

TEST_CASE(
    "vk device: a CPU device's render threads yield at SCHED_IDLE when asked, the caller's thread "
    "as it was") {
    unsetenv("LANTERN_CPU_DRIVER_PRIORITY");
    const int caller_policy = sched_getscheduler(0);
    const int caller_nice = getpriority(PRIO_PROCESS, 0);
    auto device = cpuDevice();
    const auto before = vk::cpuDriverThreadPriority();
    REQUIRE(!before.empty());
    for (const vk::ThreadPriority& p : before) CHECK(!p.idle);  // until the host streams
    const vk::CpuDriverThreads& t = device->yieldCpuRendering();
    CHECK(t.error.empty());
    REQUIRE(t.found >= 1);
    CHECK(t.lowered == t.found);
    CHECK(device->cpuDriverPriority() == vk::kCpuDriverIdle);
    const auto threads = vk::cpuDriverThreadPriority();
    REQUIRE(threads.size() == t.found);
    for (const vk::ThreadPriority& p : threads) CHECK_MESSAGE(p.idle, "thread ", p.tid);
    CHECK(sched_getscheduler(0) == caller_policy);
    CHECK(getpriority(PRIO_PROCESS, 0) == caller_nice);
}

TEST_CASE(
    "vk device: LANTERN_CPU_DRIVER_PRIORITY picks a nice value or none, a bad value is an error "
    "naming it") {
    {
        setenv("LANTERN_CPU_DRIVER_PRIORITY", "7", 1);
        auto device = cpuDevice();
        device->yieldCpuRendering();
        CHECK(device->cpuDriverThreads().lowered == device->cpuDriverThreads().found);
        const auto threads = vk::cpuDriverThreadPriority();
        REQUIRE(!threads.empty());
        for (const vk::ThreadPriority& p : threads) {
            CHECK(!p.idle);
            CHECK(p.nice == 7);
        }
    }
    {
        setenv("LANTERN_CPU_DRIVER_PRIORITY", "0", 1);
        auto device = cpuDevice();
        CHECK(device->yieldCpuRendering().found == 0);  // not looked for
        const auto threads = vk::cpuDriverThreadPriority();
        REQUIRE(!threads.empty());
        for (const vk::ThreadPriority& p : threads) {
            CHECK(!p.idle);
            CHECK(p.nice == getpriority(PRIO_PROCESS, 0));
        }
    }
    setenv("LANTERN_CPU_DRIVER_PRIORITY", "25", 1);
    auto bad = makeDevice();
    unsetenv("LANTERN_CPU_DRIVER_PRIORITY");
    REQUIRE(!bad.ok());
    CHECK(bad.error().find("LANTERN_CPU_DRIVER_PRIORITY=25") != std::string::npos);
    CHECK(bad.error().find("idle") != std::string::npos);
}
