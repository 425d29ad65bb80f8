#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <vector>

#include "game/BotInput.h"
#include "game/Simulation.h"

using namespace lantern::game;

namespace {

struct Match {
    Simulation sim;
    std::vector<PlayerId> ids;
    std::vector<BotInput> bots;

    explicit Match(uint64_t seed) : sim(GameConfig{seed}) {
        for (uint32_t i = 0; i < 8; ++i) {
            ids.push_back(sim.joinPlayer(i == 0 ? "ann" : "bot"));
            bots.emplace_back(40 + i);
        }
    }
    void run(Simulation& target, std::vector<BotInput>& inputs, int ticks) {
        for (int t = 0; t < ticks; ++t) {
            for (size_t i = 0; i < ids.size(); ++i) {
                (void)target.submitInput(ids[i], inputs[i].next(sightFor(target, ids[i])));
            }
            target.tick();
        }
    }
};

// FNV-1a 64 as the snapshot header documents it, to forge snapshots whose checksum is
// right but whose content is not.
uint64_t fnv(const std::vector<uint8_t>& b) {
    uint64_t h = 0xCBF29CE484222325ull;
    for (size_t i = kSnapshotHeaderSize; i < b.size(); ++i) h = (h ^ b[i]) * 0x100000001B3ull;
    return h;
}

void reseal(std::vector<uint8_t>& b) {
    const auto size = static_cast<uint32_t>(b.size() - kSnapshotHeaderSize);
    for (int i = 0; i < 4; ++i) b[8 + i] = static_cast<uint8_t>(size >> (8 * i));
    const uint64_t sum = fnv(b);
    for (int i = 0; i < 8; ++i) b[12 + i] = static_cast<uint8_t>(sum >> (8 * i));
}

void putU32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(v >> (8 * i));
}

// Payload offsets of the version-1 layout: config (8+4*4), tick 8, rng 8, next id 4,
// round 4+4+1+4, then the player count; the first player's id, slot, name "ann",
// score, last sequence, move x/y, 7 one-byte fields, then its position.
constexpr size_t kPlayerCountAt = kSnapshotHeaderSize + 24 + 20 + 13;
constexpr size_t kFirstPositionAt = kPlayerCountAt + 4 + 8 + 1 + 3 + 16 + 7;

}  // namespace

TEST_CASE("GameSnapshot: restore gives the same hash, and the same future") {
    Match m(3);
    m.run(m.sim, m.bots, 300);
    const std::vector<uint8_t> bytes = m.sim.saveSnapshot();
    CHECK(bytes.size() < 8192);  // 8 players and 240 fireflies: compact

    Simulation copy(GameConfig{12345});  // another arena: the restore rebuilds it
    REQUIRE(copy.restoreSnapshot(bytes).ok());
    CHECK(copy.stateHash() == m.sim.stateHash());
    CHECK(copy.saveSnapshot() == bytes);
    const FrameDescription a = m.sim.describe(0.3f), b = copy.describe(0.3f);
    REQUIRE(a.instances.size() == b.instances.size());
    for (size_t i = 0; i < a.instances.size(); ++i) {
        CHECK(a.instances[i].transform == b.instances[i].transform);
    }
    for (size_t i = 0; i < a.cameras.size(); ++i) CHECK(a.cameras[i].eye == b.cameras[i].eye);

    std::vector<BotInput> bots_copy = m.bots;
    for (int t = 0; t < 300; ++t) {
        m.run(m.sim, m.bots, 1);
        m.run(copy, bots_copy, 1);
        REQUIRE(copy.stateHash() == m.sim.stateHash());
    }
    uint32_t scored = 0;
    for (const Player& p : copy.state().players) scored += p.score;
    CHECK(scored > 0);  // the future compared was an eventful one
}

TEST_CASE("GameSnapshot: truncated or corrupt snapshots are refused, nothing changes") {
    Match m(4);
    m.run(m.sim, m.bots, 60);
    const std::vector<uint8_t> good = m.sim.saveSnapshot();
    Simulation target(GameConfig{4});
    const uint64_t before = target.stateHash();
    for (size_t n = 0; n < good.size(); ++n) {
        const Status s = target.restoreSnapshot(std::span(good.data(), n));
        REQUIRE_FALSE(s.ok());
        CHECK_FALSE(s.error.empty());
    }
    for (size_t i = 0; i < good.size(); i += 3) {
        std::vector<uint8_t> bad = good;
        bad[i] ^= 0x10;
        CHECK_FALSE(target.restoreSnapshot(bad).ok());
    }
    CHECK(target.stateHash() == before);
    CHECK(target.restoreSnapshot(good).ok());
}

TEST_CASE("GameSnapshot: well-sealed snapshots with bad content are refused with a reason") {
    Match m(5);
    m.run(m.sim, m.bots, 10);
    const std::vector<uint8_t> good = m.sim.saveSnapshot();
    Simulation target(GameConfig{5});
    auto refuse = [&](std::vector<uint8_t> bytes, const char* reason) {
        const Status s = target.restoreSnapshot(bytes);
        CHECK_FALSE(s.ok());
        INFO(s.error);
        CHECK(s.error.find(reason) != std::string::npos);
    };
    std::vector<uint8_t> b = good;
    b[4] = 2;
    refuse(b, "version 2, this build reads 1");
    b = good;
    b[0] = 'X';
    refuse(b, "not a Lantern snapshot");
    b = good;
    putU32(b, kPlayerCountAt, 1000);
    reseal(b);
    refuse(b, "players: 1000 is more than 16");
    b = good;
    putU32(b, kFirstPositionAt, std::bit_cast<uint32_t>(std::numeric_limits<float>::quiet_NaN()));
    reseal(b);
    refuse(b, "player.position: not a finite number");
    // Finite but far outside any arena: it used to restore, and the next tick converted
    // 1e35 to a collision cell index (undefined behaviour; found by the snapshot fuzzer).
    b = good;
    putU32(b, kFirstPositionAt, std::bit_cast<uint32_t>(9.98e35f));
    reseal(b);
    refuse(b, "player position or velocity beyond 1e5");
    b = good;
    b.push_back(0);
    reseal(b);
    refuse(b, "1 bytes left over");
    b = good;
    putU32(b, kPlayerCountAt + 4, 0);  // the first player's id
    reseal(b);
    refuse(b, "player ids");
    CHECK(target.restoreSnapshot(good).ok());
    CHECK(target.stateHash() == m.sim.stateHash());
}

TEST_CASE("GameSnapshot: a body far outside the arena ticks without undefined behaviour") {
    // What the fuzzer's snapshot reached: the collision grid's cell of a far position.
    // The sanitizer build (tools/lantern.sh sanitize) runs this under UBSan.
    Simulation sim(GameConfig{6});
    const PlayerId id = sim.joinPlayer("far");
    REQUIRE(sim.placePlayer(id, {9.98e35f, 0.0f, -9.98e35f}, 0.0f));
    for (int t = 0; t < 3; ++t) sim.tick();
    const Player* p = sim.findPlayer(id);
    REQUIRE(p != nullptr);
    CHECK(std::isfinite(p->avatar.position.x));
    CHECK(std::isfinite(p->avatar.position.z));
}
