#include "GameBench.h"

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "BotInput.h"
#include "Simulation.h"

namespace lantern::game {

GameBenchResult measureTicksPerSecond(uint32_t players, uint32_t ticks, uint32_t fireflies,
                                      uint32_t arena_scale) {
    using Clock = std::chrono::steady_clock;
    GameConfig config;
    config.seed = 2024;
    config.firefly_count = fireflies;
    config.arena_scale = arena_scale;
    Simulation sim(config);
    std::vector<PlayerId> ids;
    std::vector<BotInput> bots;
    for (uint32_t i = 0; i < players; ++i) {
        ids.push_back(sim.joinPlayer("bot" + std::to_string(i + 1)));
        bots.emplace_back(1000 + i);
    }
    const auto start = Clock::now();
    for (uint32_t t = 0; t < ticks; ++t) {
        for (size_t i = 0; i < ids.size(); ++i) {
            (void)sim.submitInput(ids[i], bots[i].next(sightFor(sim, ids[i])));
        }
        sim.tick();
    }
    const double tick_total = std::chrono::duration<double>(Clock::now() - start).count();
    FrameDescription frame;
    const uint32_t describes = std::max(ticks / 4, 1u);
    const auto describe_start = Clock::now();
    for (uint32_t d = 0; d < describes; ++d) sim.describe(0.5f, frame);
    const double describe_total =
        std::chrono::duration<double>(Clock::now() - describe_start).count();

    GameBenchResult r;
    r.players = players;
    r.fireflies = static_cast<uint32_t>(sim.state().fireflies.size());
    r.ticks = ticks;
    r.tick_seconds_total = tick_total;
    r.ticks_per_second = tick_total > 0.0 ? ticks / tick_total : 0.0;
    r.describes_per_second = describe_total > 0.0 ? describes / describe_total : 0.0;
    r.final_hash = sim.stateHash();
    for (const Player& p : sim.state().players) r.total_score += p.score;
    return r;
}

}  // namespace lantern::game
