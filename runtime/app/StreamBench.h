// `lantern bench --stream`: the streaming floor (slice encode + decode of real arena
// frames, one core, no network) and the real pipeline's overhead (host readback → shown
// on a thin peer, over loopback, separate processes) measured in one run, and their
// ratio. Main thread; spawns `lantern host` and `lantern join` children (LocalSession).
#pragma once

#include <cstdint>
#include <filesystem>

#include "session/RenderSession.h"

namespace lantern::app {

struct StreamBenchOptions {
    session::RenderSessionDesc session;  // device and scene for the floor's frames
    uint32_t seconds = 8;                // of streaming per pipeline size
    std::filesystem::path out_dir;       // run folder for the children's telemetry and logs
    bool json = false;                   // stdout gets only the JSON document
};

int benchStream(const StreamBenchOptions& options);

}  // namespace lantern::app
