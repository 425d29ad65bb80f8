#include "session/WarmHost.h"

#include <chrono>

#include "session/TierCalibration.h"

namespace lantern::session {

WarmHost::~WarmHost() {
    if (m_future.valid()) m_future.wait();
}

void WarmHost::start(const GameHostDesc& desc, bool calibrate) {
    if (started()) return;
    m_future = std::async(std::launch::async, [desc, calibrate] {
        auto created = GameHost::create(desc);
        Built b;
        if (!created) {
            b.error = created.error();
            return b;
        }
        b.host = std::move(created.value());
        if (calibrate) {
            TierCalibrationDesc cd;
            cd.progress = false;  // the main thread's progress line is the one shown
            // A failure is the HostSession's to report (it calibrates again and says why).
            if (auto c = calibrateTiers(b.host->session(), cd)) {
                b.calibration = std::move(*c);
                b.calibration->source = "warm " + b.calibration->source;
            }
        }
        return b;
    });
}

bool WarmHost::ready() const {
    if (m_host) return true;
    return m_future.valid() &&
           m_future.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
}

Result<std::unique_ptr<GameHost>> WarmHost::take() {
    std::unique_ptr<GameHost> host = std::move(m_host);
    if (!host) {
        if (!m_future.valid()) return makeError("no host was being built");
        Built b = m_future.get();
        if (!b.host) return makeError(b.error);
        host = std::move(b.host);
        m_calibration = std::move(b.calibration);
    }
    return host;
}

void WarmHost::keep(std::unique_ptr<GameHost> host) {
    if (m_future.valid()) {
        auto abandoned = m_future.get();  // a build still running: wait, then drop it
        (void)abandoned;
    }
    m_host = std::move(host);
}

}  // namespace lantern::session
