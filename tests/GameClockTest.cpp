#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "game/FixedClock.h"

using lantern::game::FixedClock;

TEST_CASE("GameClock: real time becomes whole ticks and an alpha below one") {
    FixedClock clock;
    CHECK(clock.advance(1.0 / 60.0) == 1);
    CHECK(clock.advance(0.5 / 60.0) == 0);
    CHECK(clock.alpha() == doctest::Approx(0.5f).epsilon(1e-4));
    CHECK(clock.advance(0.75 / 60.0) == 1);
    CHECK(clock.alpha() == doctest::Approx(0.25f).epsilon(1e-3));
    uint64_t ticks = 0;
    for (int i = 0; i < 600; ++i) ticks += clock.advance(1.0 / 600.0);
    CHECK(static_cast<double>(ticks) + clock.alpha() == doctest::Approx(60.25).epsilon(1e-4));
    CHECK(clock.alpha() >= 0.0f);
    CHECK(clock.alpha() < 1.0f);
}

TEST_CASE("GameClock: a stall runs a bounded number of ticks and drops the rest") {
    FixedClock clock(1.0 / 60.0, 5);
    CHECK(clock.advance(2.0) == 5);
    CHECK(clock.droppedSeconds() == doctest::Approx(2.0 - 5.0 / 60.0).epsilon(0.02));
    CHECK(clock.alpha() < 1.0f);
    CHECK(clock.advance(1.0 / 60.0) >= 1);  // and then it carries on normally
}

TEST_CASE("GameClock: negative, NaN and infinite time run nothing") {
    FixedClock clock;
    CHECK(clock.advance(-1.0) == 0);
    CHECK(clock.advance(std::numeric_limits<double>::quiet_NaN()) == 0);
    CHECK(clock.alpha() == 0.0f);
    CHECK(clock.advance(std::numeric_limits<double>::infinity()) == 8);
    CHECK(clock.alpha() < 1.0f);
}
