// `lantern bench --game`: the game's host frame on this machine — bots playing the arena
// in 1, 2 and 4 local views — with the floors the CPU-host goals are judged against,
// measured side by side in the same process: every case runs its variants in turns
// (all point lights / none / every shadow caster redrawn each frame), a few frames each,
// so drift on a shared machine lands on all of them alike. Main thread; owns its
// GameHost for the run.
#pragma once

#include <cstdint>

#include <nlohmann/json.hpp>

#include "session/RenderSession.h"

namespace lantern::app {

struct GameFrameBenchOptions {
    session::RenderSessionDesc session;  // device, scene (its folder holds the arena and props)
    uint32_t frames = 30;                // measured frames per variant and case
    uint32_t width = 640, height = 360;  // per view
    // Where every variant builds its light clusters (`--clusters`); the JSON says which ran.
    render::ClusterBuild clusters = render::ClusterBuild::Auto;
};

// One JSON object per view count: host and GPU frame medians per variant and pass, the
// lights ratio (all / none) and the shadow pass cached vs redrawn. Empty "error" on
// success.
nlohmann::json benchGameFrames(const GameFrameBenchOptions& options, uint32_t views);

}  // namespace lantern::app
