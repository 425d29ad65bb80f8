// WarmHost: a GameHost built ahead of need on a helper thread (DESIGN §6: the standby keeps
// a warm host, and the likely winner of an election starts building during its discovery
// window), so that taking over costs no scene load, no device and no shader compile.
// Contract: start() and take() from the owner's (main) thread. The helper thread alone
// touches the GameHost it builds, Vulkan objects included, until take() hands the whole
// object over (the future's get() orders everything it did before the main thread's first
// use); nothing is shared while it builds. The destructor waits for a build in progress.
#pragma once

#include <future>
#include <memory>

#include "session/GameHost.h"
#include "session/TierCalibration.h"

namespace lantern::session {

class WarmHost {
public:
    WarmHost() = default;
    ~WarmHost();
    WarmHost(const WarmHost&) = delete;
    WarmHost& operator=(const WarmHost&) = delete;

    // Builds `desc` on a helper thread (desc.telemetry must be null: the host is not ours
    // to record with until taken). A second start() while one is held is ignored.
    // `calibrate`: then the tier calibration (session/TierCalibration) on the built host, read
    // from the cache or measured and cached, so that the HostSession made at take-over reads
    // it back instead of rendering calibration frames mid-game (DESIGN §7).
    void start(const GameHostDesc& desc, bool calibrate = false);
    bool started() const { return m_future.valid() || m_host != nullptr; }
    bool ready() const;
    // The host, waiting for the build if it is still running; an error if it failed or
    // nothing was started.
    Result<std::unique_ptr<GameHost>> take();
    // Keeps an already built host for later (a host that stepped down keeps its device).
    void keep(std::unique_ptr<GameHost> host);
    // The calibration made with the last host taken (start(..., true)); its source is
    // "warm cache" or "warm measured". Kept with a host given back by keep().
    const std::optional<TierCalibrationOutcome>& calibration() const { return m_calibration; }

private:
    struct Built {
        std::unique_ptr<GameHost> host;
        std::string error;
        std::optional<TierCalibrationOutcome> calibration;
    };
    std::future<Built> m_future;
    std::unique_ptr<GameHost> m_host;
    std::optional<TierCalibrationOutcome> m_calibration;
};

}  // namespace lantern::session
