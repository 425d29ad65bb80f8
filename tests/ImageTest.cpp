#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "image/Image.h"
#include "image/ImageCompare.h"

namespace fs = std::filesystem;
using lantern::Image8;

namespace {

// A fresh, empty directory per test so runs never see each other's files.
fs::path scratchDir(const std::string& name) {
    fs::path dir = fs::path(LANTERN_BINARY_DIR) / "test-output" / "image-tests" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

Image8 pattern(uint32_t w, uint32_t h) {
    Image8 image = Image8::make(w, h);
    for (uint32_t y = 0; y < h; ++y) {
        for (uint32_t x = 0; x < w; ++x) {
            uint8_t* p = &image.rgba[(size_t{y} * w + x) * 4];
            p[0] = uint8_t(x * 37 + y * 11);
            p[1] = uint8_t(x * 5 + y * 71);
            p[2] = uint8_t(255 - x * 13);
            p[3] = uint8_t(128 + y * 17);
        }
    }
    return image;
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

size_t fileCount(const fs::path& dir) {
    if (!fs::exists(dir)) return 0;
    return size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

}  // namespace

TEST_CASE("PNG round trip keeps every byte, alpha included") {
    fs::path dir = scratchDir("roundtrip");
    Image8 image = pattern(7, 5);
    REQUIRE(lantern::writePng(dir / "p.png", image).ok());
    auto back = lantern::readPng(dir / "p.png");
    REQUIRE(back.ok());
    CHECK(back->width == 7);
    CHECK(back->height == 5);
    CHECK(back->rgba == image.rgba);
}

TEST_CASE("PNG errors name the file and the reason") {
    fs::path dir = scratchDir("errors");
    auto missing = lantern::readPng(dir / "nope.png");
    REQUIRE_FALSE(missing.ok());
    CHECK(contains(missing.error(), "nope.png"));
    CHECK(contains(missing.error(), "does not exist"));

    std::ofstream(dir / "text.png") << "this is not an image";
    auto not_png = lantern::readPng(dir / "text.png");
    REQUIRE_FALSE(not_png.ok());
    CHECK(contains(not_png.error(), "text.png"));
    CHECK(contains(not_png.error(), "not a PNG"));

    auto no_dir = lantern::writePng(dir / "missing-dir" / "x.png", pattern(2, 2));
    REQUIRE_FALSE(no_dir.ok());
    CHECK(contains(no_dir.error(), "x.png"));

    Image8 broken = pattern(2, 2);
    broken.rgba.pop_back();
    auto bad_size = lantern::writePng(dir / "broken.png", broken);
    REQUIRE_FALSE(bad_size.ok());
    CHECK(contains(bad_size.error(), "broken.png"));
}

TEST_CASE("Comparing identical images gives zero everywhere") {
    Image8 image = pattern(16, 9);
    auto result = lantern::compareImages(image, image);
    CHECK(result.rmse == 0.0);
    CHECK(result.share_over == 0.0);
    CHECK(result.max_diff == 0);
    CHECK_FALSE(result.size_mismatch);
}

TEST_CASE("A single changed pixel gives the expected share, max and rmse") {
    Image8 a = pattern(10, 10);
    Image8 b = a;
    uint8_t& green = b.rgba[(3 * 10 + 4) * 4 + 1];
    green = uint8_t(green >= 128 ? green - 20 : green + 20);
    b.rgba[(5 * 10 + 5) * 4 + 3] ^= 0xff;  // alpha is ignored by design
    auto result = lantern::compareImages(a, b, 8);
    CHECK(result.max_diff == 20);
    CHECK(result.share_over == doctest::Approx(0.01));
    CHECK(result.rmse == doctest::Approx(std::sqrt(400.0 / 300.0)));
    // The threshold is exclusive: a pixel off by exactly the threshold is not counted.
    CHECK(lantern::compareImages(a, b, 20).share_over == 0.0);

    Image8 diff = lantern::diffImage(a, b);
    REQUIRE(diff.width == 10);
    const uint8_t* p = &diff.rgba[(3 * 10 + 4) * 4];
    CHECK(int(p[0]) == 0);
    CHECK(int(p[1]) == 80);
    CHECK(int(p[3]) == 255);
}

TEST_CASE("Size mismatch is reported and fails every bound") {
    auto result = lantern::compareImages(pattern(4, 4), pattern(4, 5));
    CHECK(result.size_mismatch);
    CHECK(result.share_over == 1.0);
    Image8 diff = lantern::diffImage(pattern(4, 4), pattern(4, 5));
    CHECK(diff.height == 5);
    CHECK(int(diff.rgba[(4 * 4 + 0) * 4 + 0]) == 255);  // outside one image: magenta
}

TEST_CASE("checkGolden writes nothing on success and actual/diff/golden on failure") {
    fs::path dir = scratchDir("golden");
    fs::path golden = dir / "goldens" / "thing.png";
    fs::path out = dir / "out";
    fs::create_directories(golden.parent_path());
    Image8 image = pattern(12, 8);
    REQUIRE(lantern::writePng(golden, image).ok());
    lantern::GoldenTolerance tolerance{0.5, 0.0, 8};

    CHECK(lantern::checkGolden(image, golden, out, tolerance).ok());
    CHECK(fileCount(out) == 0);

    Image8 changed = image;
    for (size_t i = 0; i < 4 * 12; i += 4) changed.rgba[i] ^= 0x80;  // first row, red
    auto failed = lantern::checkGolden(changed, golden, out, tolerance);
    REQUIRE_FALSE(failed.ok());
    CHECK(contains(failed.error(), golden.string()));
    CHECK(contains(failed.error(), "rmse"));
    CHECK(contains(failed.error(), "share_over 0.12500"));
    CHECK(contains(failed.error(), (out / "thing.actual.png").string()));
    CHECK(fs::exists(out / "thing.actual.png"));
    CHECK(fs::exists(out / "thing.diff.png"));
    CHECK(fs::exists(out / "thing.golden.png"));
    auto written = lantern::readPng(out / "thing.actual.png");
    REQUIRE(written.ok());
    CHECK(written->rgba == changed.rgba);

    // Passing again clears the stale outputs so nobody approves an old render.
    CHECK(lantern::checkGolden(image, golden, out, tolerance).ok());
    CHECK(fileCount(out) == 0);
}

TEST_CASE("checkGolden with a missing golden fails, names it and writes the actual") {
    fs::path dir = scratchDir("golden-missing");
    fs::path golden = dir / "never-approved.png";
    auto result = lantern::checkGolden(pattern(3, 3), golden, dir / "out", {});
    REQUIRE_FALSE(result.ok());
    CHECK(contains(result.error(), golden.string()));
    CHECK(contains(result.error(), "does not exist"));
    CHECK(fs::exists(dir / "out" / "never-approved.actual.png"));
    CHECK_FALSE(fs::exists(dir / "out" / "never-approved.diff.png"));
}

TEST_CASE("approve-goldens.sh copies actual renders onto the goldens") {
    fs::path dir = scratchDir("approve");
    fs::path golden = dir / "goldens" / "scene.png";
    fs::path out = dir / "out";
    Image8 image = pattern(5, 5);
    REQUIRE_FALSE(lantern::checkGolden(image, golden, out, {}).ok());
    std::string command = std::string(LANTERN_SOURCE_DIR) + "/tools/approve-goldens.sh '" +
                          out.string() + "' '" + golden.parent_path().string() + "' >/dev/null";
    REQUIRE(std::system(command.c_str()) == 0);
    CHECK(lantern::checkGolden(image, golden, out, {}).ok());
    CHECK(fileCount(out) == 0);
}
