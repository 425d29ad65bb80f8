#include <doctest/doctest.h>

#include <vector>

#include "game/BotInput.h"
#include "game/GameBench.h"
#include "game/Simulation.h"

using namespace lantern::game;

namespace {

// An input log: per tick, per player, one sample.
using InputLog = std::vector<std::vector<PlayerInput>>;

InputLog recordBots(uint32_t players, uint32_t ticks, uint64_t seed) {
    std::vector<BotInput> bots;
    for (uint32_t i = 0; i < players; ++i) bots.emplace_back(seed + i);
    InputLog log(ticks);
    for (auto& row : log) {
        for (BotInput& bot : bots) row.push_back(bot.next());
    }
    return log;
}

std::vector<uint64_t> replay(const GameConfig& config, const InputLog& log, uint32_t players) {
    Simulation sim(config);
    std::vector<PlayerId> ids;
    for (uint32_t i = 0; i < players; ++i) ids.push_back(sim.joinPlayer("p"));
    std::vector<uint64_t> hashes{sim.stateHash()};
    for (const auto& row : log) {
        for (size_t i = 0; i < row.size(); ++i) (void)sim.submitInput(ids[i], row[i]);
        sim.tick();
        hashes.push_back(sim.stateHash());
    }
    return hashes;
}

}  // namespace

TEST_CASE("GameDeterminism: same seed and inputs give the same hash, any change differs") {
    GameConfig config;
    config.seed = 99;
    const InputLog log = recordBots(4, 600, 7);
    const auto first = replay(config, log, 4);
    const auto second = replay(config, log, 4);
    CHECK(first == second);

    InputLog nudged = log;
    nudged[300][2].move_x = 0.5f * nudged[300][2].move_x + 0.25f;
    const auto third = replay(config, nudged, 4);
    CHECK(third[300] == first[300]);
    CHECK(third.back() != first.back());

    GameConfig other = config;
    other.seed = 100;
    CHECK(replay(other, log, 4).front() != first.front());
}

TEST_CASE("GameDeterminism: bots are reproducible and number their samples") {
    BotInput a(5), b(5), c(6);
    bool differs = false;
    for (uint32_t i = 1; i <= 500; ++i) {
        const PlayerInput x = a.next(), y = b.next(), z = c.next();
        CHECK(x.sequence == i);
        CHECK(x.move_y == y.move_y);
        CHECK(x.look_x == y.look_x);
        CHECK(x.jump == y.jump);
        differs = differs || x.move_y != z.move_y || x.look_x != z.look_x;
    }
    CHECK(differs);
}

TEST_CASE("GameDeterminism: the bench runs 8 bots and 200+ fireflies") {
    const GameBenchResult r = measureTicksPerSecond(8, 300);
    CHECK(r.players == 8);
    CHECK(r.fireflies >= 200);
    CHECK(r.ticks_per_second > 60.0);
    CHECK(r.final_hash == measureTicksPerSecond(8, 300).final_hash);
}
