// The CPU driver's render threads run below the host's streaming threads
// (vk/CpuDriverThreads.h): a real lavapipe device, its real llvmpipe threads.
#include <doctest/doctest.h>

#include <sys/resource.h>

#include <cstdlib>

#include "vk/CpuDriverThreads.h"
#include "vk/Device.h"

using namespace lantern;

namespace {

std::unique_ptr<vk::Device> cpuDevice() {
    vk::DeviceDesc desc;
    desc.quiet = true;
    auto device = vk::Device::create(desc);
    REQUIRE_MESSAGE(device.ok(), (device.ok() ? "" : device.error()));
    REQUIRE_MESSAGE(
        (*device)->info().type == VK_PHYSICAL_DEVICE_TYPE_CPU,
        "this machine's device is not a CPU device (lavapipe): ", (*device)->info().name);
    return std::move(*device);
}

}  // namespace

TEST_CASE(
    "vk device: a CPU device's render threads run at nice 10, the caller's thread at its own") {
    unsetenv("LANTERN_CPU_DRIVER_NICE");
    const int caller_before = getpriority(PRIO_PROCESS, 0);
    auto device = cpuDevice();
    const vk::CpuDriverThreads& t = device->cpuDriverThreads();
    CHECK(t.error.empty());
    REQUIRE(t.found >= 1);
    CHECK(t.lowered == t.found);
    CHECK(device->cpuDriverNice() == vk::kCpuDriverNice);
    const auto threads = vk::cpuDriverThreadNice();
    REQUIRE(threads.size() == t.found);
    for (const vk::ThreadNice& n : threads)
        CHECK_MESSAGE(n.nice == vk::kCpuDriverNice, "thread ", n.tid);
    CHECK(getpriority(PRIO_PROCESS, 0) == caller_before);
}

TEST_CASE(
    "vk device: LANTERN_CPU_DRIVER_NICE=0 leaves the render threads, a bad value is an error "
    "naming it") {
    {
        setenv("LANTERN_CPU_DRIVER_NICE", "0", 1);
        auto device = cpuDevice();
        CHECK(device->cpuDriverThreads().found == 0);  // not looked for
        const auto threads = vk::cpuDriverThreadNice();
        REQUIRE(!threads.empty());
        for (const vk::ThreadNice& n : threads) CHECK(n.nice == getpriority(PRIO_PROCESS, 0));
    }
    setenv("LANTERN_CPU_DRIVER_NICE", "25", 1);
    vk::DeviceDesc desc;
    desc.quiet = true;
    auto bad = vk::Device::create(desc);
    unsetenv("LANTERN_CPU_DRIVER_NICE");
    REQUIRE(!bad.ok());
    CHECK(bad.error().find("LANTERN_CPU_DRIVER_NICE=25") != std::string::npos);
    CHECK(bad.error().find("0") != std::string::npos);
}
