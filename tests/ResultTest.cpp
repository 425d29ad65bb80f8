#include <doctest/doctest.h>

#include "core/Result.h"

using lantern::Result;

TEST_CASE("Result carries a value or a message") {
    Result<int> good = 7;
    CHECK(good.ok());
    CHECK(*good == 7);
    Result<int> bad = lantern::makeError("scene.gltf: accessors[2]: out of range");
    CHECK_FALSE(bad.ok());
    CHECK(bad.error() == "scene.gltf: accessors[2]: out of range");
    Result<void> fine;
    CHECK(fine.ok());
}
