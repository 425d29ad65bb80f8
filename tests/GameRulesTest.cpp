#include <doctest/doctest.h>

#include "GameTestUtil.h"

using namespace lantern::game;
using namespace lantern::game::test;

namespace {

// Puts the player where firefly `index` is, so the next tick collects it (unless the
// round is over).
void standOnFirefly(Simulation& sim, PlayerId id, size_t index) {
    const glm::vec3 fly = sim.state().fireflies.at(index).body.position;
    REQUIRE(sim.placePlayer(id, {fly.x, std::max(0.0f, fly.y - 0.9f), fly.z}, 0.0f));
}

}  // namespace

TEST_CASE("GameRules: at least 200 fireflies drift smoothly inside their box") {
    Simulation sim;
    const auto& flies = sim.state().fireflies;
    REQUIRE(flies.size() >= 200);
    const ArenaLayout& a = sim.layout();
    std::vector<glm::vec3> before;
    for (const Firefly& f : flies) before.push_back(f.body.position);
    float moved = 0.0f;
    for (int t = 0; t < 300; ++t) {
        sim.tick();
        for (size_t i = 0; i < flies.size(); ++i) {
            const glm::vec3 p = flies[i].body.position;
            CHECK(glm::all(glm::greaterThanEqual(p, a.firefly_min)));
            CHECK(glm::all(glm::lessThanEqual(p, a.firefly_max)));
            CHECK(glm::length(p - flies[i].body.prev_position) < 0.1f);  // no jumps
        }
    }
    for (size_t i = 0; i < flies.size(); ++i)
        moved += glm::length(flies[i].body.position - before[i]);
    CHECK(moved / static_cast<float>(flies.size()) > 0.5f);  // they do drift
}

TEST_CASE("GameRules: touching a firefly scores one and it reappears elsewhere") {
    Simulation sim(testConfig(), testLayout());
    const PlayerId a = sim.joinPlayer("a");
    const PlayerId b = sim.joinPlayer("b");
    REQUIRE(sim.placePlayer(b, {-8, 0, -8}, 0.0f));
    standOnFirefly(sim, a, 0);
    const glm::vec3 where = sim.findPlayer(a)->avatar.position;
    sim.tick();
    CHECK(sim.findPlayer(a)->score >= 1);
    CHECK(sim.findPlayer(b)->score == 0);
    const Firefly& fly = sim.state().fireflies[0];
    CHECK(fly.just_respawned);
    CHECK(glm::length(glm::vec2(fly.body.position.x - where.x, fly.body.position.z - where.z)) >
          2.0f);
    CHECK(fly.body.prev_position == fly.body.position);  // no streak across the arena
}

TEST_CASE("GameRules: the round ends, scores freeze, a new round starts") {
    GameConfig config = testConfig();
    config.round_ticks = 120;
    config.intermission_ticks = 0;  // only startRound() begins the next one
    Simulation sim(config, testLayout());
    const PlayerId a = sim.joinPlayer("a");
    standOnFirefly(sim, a, 3);
    sim.tick();
    const uint32_t score = sim.findPlayer(a)->score;
    REQUIRE(score >= 1);
    for (int t = 0; t < 130; ++t) sim.tick();
    CHECK_FALSE(sim.state().round.running);
    const uint32_t final_score = sim.findPlayer(a)->score;
    CHECK(sim.describe(1.0f).hud.at(0).round_over);
    CHECK(sim.describe(1.0f).hud.at(0).text.find("round over") != std::string::npos);
    standOnFirefly(sim, a, 5);
    sim.tick();
    CHECK(sim.findPlayer(a)->score == final_score);  // frozen
    sim.startRound();
    CHECK(sim.state().round.running);
    CHECK(sim.state().round.number == 2);
    CHECK(sim.state().round.ticks_left == 120);
    CHECK(sim.findPlayer(a)->score == 0);
}

TEST_CASE("GameRules: after the intermission the next round starts by itself") {
    GameConfig config = testConfig(0);
    config.round_ticks = 60;
    config.intermission_ticks = 30;
    Simulation sim(config, testLayout());
    for (int t = 0; t < 60; ++t) sim.tick();
    CHECK_FALSE(sim.state().round.running);
    for (int t = 0; t < 30; ++t) sim.tick();
    CHECK(sim.state().round.running);
    CHECK(sim.state().round.number == 2);
}

TEST_CASE("GameRules: players join and leave mid-round without disturbing the others") {
    Simulation sim(testConfig(), testLayout());
    Driver a{sim, sim.joinPlayer("ann")};
    Driver b{sim, sim.joinPlayer("bob")};
    CHECK(a.id != b.id);
    a.hold(walk(1.0f), 30);
    standOnFirefly(sim, a.id, 7);
    sim.tick();
    const uint32_t a_score = a.player().score;
    REQUIRE(a_score >= 1);
    const glm::vec3 a_feet = a.feet();
    CHECK(sim.leavePlayer(b.id));
    CHECK_FALSE(sim.leavePlayer(b.id));
    CHECK_FALSE(sim.submitInput(b.id, PlayerInput{1}));
    sim.tick();
    CHECK(a.player().score == a_score);
    CHECK(glm::length(a.feet() - a_feet) < 0.2f);
    const PlayerId c = sim.joinPlayer("cat");
    CHECK(c != b.id);                     // ids are never reused
    CHECK(sim.findPlayer(c)->slot == 1);  // but bob's slot is
    CHECK(sim.findPlayer(c)->score == 0);
    const FrameDescription frame = sim.describe(1.0f);
    REQUIRE(frame.cameras.size() == 2);
    CHECK(frame.cameras[0].player == a.id);
    CHECK(frame.cameras[1].player == c);
    CHECK(frame.hud[1].text.rfind("P2  0 pts   ", 0) == 0);
    for (int i = 0; i < 20; ++i) (void)sim.joinPlayer("crowd");
    CHECK(sim.state().players.size() == kMaxPlayers);
    CHECK(sim.joinPlayer("one too many") == kNoPlayer);
}

TEST_CASE("GameRules: describe() gives instances, lanterns, firefly lights, cameras and HUD") {
    Simulation sim(testConfig(200), testLayout());
    const PlayerId a = sim.joinPlayer("a");
    (void)sim.joinPlayer("b");
    const FrameDescription frame = sim.describe(1.0f);
    CHECK(frame.instances.size() == 2 * 2 + 200);
    CHECK(frame.lights.size() == 2 + 200);
    CHECK(frame.cameras.size() == 2);
    CHECK(frame.hud.at(0).text == "P1  0 pts   3:00");
    CHECK(frame.instances[0].mesh == MeshKind::Avatar);
    CHECK(frame.instances[1].mesh == MeshKind::Lantern);
    CHECK(frame.instances[4].mesh == MeshKind::Firefly);
    // The lantern is a light in the avatar's hand.
    const glm::vec3 feet = sim.findPlayer(a)->avatar.position;
    CHECK(frame.lights[0].owner == a);
    CHECK(glm::length(frame.lights[0].position - (feet + glm::vec3(0, 1.05f, 0))) < 0.6f);
    CHECK(frame.lights[0].intensity_cd > 5.0f);
    for (size_t i = 2; i < frame.lights.size(); ++i) {
        CHECK(frame.lights[i].intensity_cd >= 0.3f - 1e-4f);
        CHECK(frame.lights[i].intensity_cd <= 1.0f + 1e-4f);
        CHECK(frame.lights[i].range >= 2.0f);
        CHECK(frame.lights[i].range <= 3.0f);
    }
    for (int t = 0; t < 61; ++t) sim.tick();
    const HudLine later = sim.describe(1.0f).hud.at(0);  // it may have caught one by now
    CHECK(later.text == "P1  " + std::to_string(later.score) + " pts   2:59");
    CHECK(later.seconds_left == 179);
}

TEST_CASE("GameRules: describe() interpolates between the last two ticks") {
    Simulation sim(testConfig(10), testLayout());
    Driver a{sim, sim.joinPlayer("a")};
    a.hold(walk(1.0f), 20);
    const Entity& body = a.player().avatar;
    const glm::vec3 at0 = sim.describe(0.0f).instances[0].transform[3];
    const glm::vec3 at1 = sim.describe(1.0f).instances[0].transform[3];
    const glm::vec3 half = sim.describe(0.5f).instances[0].transform[3];
    CHECK(glm::length(at0 - body.prev_position) < 1e-5f);
    CHECK(glm::length(at1 - body.position) < 1e-5f);
    CHECK(glm::length(half - 0.5f * (body.prev_position + body.position)) < 1e-5f);
    CHECK(glm::length(at1 - at0) > 0.01f);
}
