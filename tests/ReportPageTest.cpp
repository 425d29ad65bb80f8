// The report page as a person sees it: Debian's chromium renders `lantern report --html`
// of the synthetic session (ReportTestUtil.h) headless to a PNG, and each plot's box —
// found by its own background tint (ReportPlots.h) — must hold drawn pixels in the
// colours of its series. Chromium missing fails the case with the reason: `tools/lantern.sh
// setup` installs it (tests/README.md, "Report page").
#include <doctest/doctest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "ReportTestUtil.h"
#include "image/Image.h"
#include "telemetry/ReportPlots.h"

using namespace lantern::telemetry;
namespace fs = std::filesystem;

namespace {

struct Rgb {
    int r = 0, g = 0, b = 0;
};

Rgb parseHex(const char* hex) {
    const unsigned long v = std::strtoul(hex + 1, nullptr, 16);
    return {int(v >> 16) & 255, int(v >> 8) & 255, int(v) & 255};
}

Rgb pixel(const lantern::Image8& image, uint32_t x, uint32_t y) {
    const uint8_t* p = &image.rgba[(size_t(y) * image.width + x) * 4];
    return {p[0], p[1], p[2]};
}

int distance(Rgb a, Rgb b) {
    return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

struct Box {
    uint32_t x0 = UINT32_MAX, y0 = UINT32_MAX, x1 = 0, y1 = 0;
    size_t background = 0;  // pixels of exactly the tint
};

Box findBox(const lantern::Image8& image, Rgb tint) {
    Box box;
    for (uint32_t y = 0; y < image.height; ++y) {
        for (uint32_t x = 0; x < image.width; ++x) {
            if (distance(pixel(image, x, y), tint) != 0) continue;
            box.x0 = std::min(box.x0, x), box.y0 = std::min(box.y0, y);
            box.x1 = std::max(box.x1, x), box.y1 = std::max(box.y1, y);
            ++box.background;
        }
    }
    return box;
}

size_t countNear(const lantern::Image8& image, const Box& box, Rgb colour, int tolerance) {
    size_t n = 0;
    for (uint32_t y = box.y0; y <= box.y1; ++y)
        for (uint32_t x = box.x0; x <= box.x1; ++x)
            n += distance(pixel(image, x, y), colour) <= tolerance ? 1 : 0;
    return n;
}

int shell(const std::string& command) {
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string chromium() {
    const char* env = std::getenv("LANTERN_CHROMIUM");
    return env != nullptr ? env : "/usr/bin/chromium";
}

// The page → PNG; fails the case (not skips) with the reason when chromium cannot.
fs::path screenshot(const fs::path& html, const fs::path& dir) {
    const fs::path png = dir / "report.png";
    fs::remove(png);
    REQUIRE_MESSAGE(fs::exists(chromium()),
                    chromium() << " not found: Debian's chromium draws the report page in this "
                                  "test; run tools/lantern.sh setup (it installs chromium), or "
                                  "point LANTERN_CHROMIUM at one");
    const fs::path profile = dir / "chromium-profile";  // fresh: no state from a run before
    fs::remove_all(profile);
    fs::create_directories(profile);
    const fs::path log = dir / "chromium.log";
    const std::string command =
        "timeout 120 " + chromium() +
        " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
        " --disable-background-networking --disable-component-update --disable-sync"
        " --force-device-scale-factor=1 --force-color-profile=srgb --hide-scrollbars"
        " --user-data-dir=" +
        profile.string() + " --screenshot=" + png.string() + " --window-size=1400,4400 file://" +
        fs::absolute(html).string() + " > " + log.string() + " 2>&1";
    const int rc = shell(command);
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    REQUIRE_MESSAGE(rc == 0, "chromium exited " << rc << ":\n" << text.str());
    REQUIRE_MESSAGE(fs::exists(png), "chromium wrote no screenshot:\n" << text.str());
    fs::remove_all(profile);
    return png;
}

std::string readText(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

TEST_CASE("report page: chromium draws every plot with its series colours") {
    const fs::path dir = fs::path(LANTERN_BINARY_DIR) / "test-output" / "report-page";
    const auto files = report_test::writeSession(dir);
    const fs::path html = dir / "report.html";
    fs::remove(html);
    std::string command = std::string(LANTERN_BINARY_DIR) + "/lantern report";
    for (const fs::path& f : files.all()) command += " " + f.string();
    REQUIRE(shell(command + " --html " + html.string() + " > /dev/null 2>&1") == 0);
    auto image = lantern::readPng(screenshot(html, dir));
    REQUIRE_MESSAGE(image.ok(), (image.ok() ? "" : image.error()));
    const Rgb peers[] = {parseHex(kPeerColours[0]), parseHex(kPeerColours[1])};
    for (const PlotId& plot : kPlots) {
        INFO("plot " << std::string(plot.id) << " (background " << std::string(plot.background)
                     << ")");
        const Box box = findBox(*image, parseHex(plot.background));
        REQUIRE_MESSAGE(box.background > 20'000, "plot box not on the screenshot");
        const size_t area = size_t(box.x1 - box.x0 + 1) * (box.y1 - box.y0 + 1);
        CHECK(area - box.background > area / 200);  // something is drawn in the box
        if (plot.id == std::string(kBreakdownPlot.id)) {
            for (const char* colour : kStageColours) {
                INFO("stage colour " << std::string(colour));
                CHECK(countNear(*image, box, parseHex(colour), 4) > 100);  // a solid bar
            }
            continue;
        }
        for (const Rgb& colour : peers) CHECK(countNear(*image, box, colour, 40) > 30);
    }
}

TEST_CASE("report page: no label of any plot runs past its SVG's edges") {
    const fs::path dir = fs::path(LANTERN_BINARY_DIR) / "test-output" / "report-labels";
    const auto files = report_test::writeSession(dir);
    const fs::path html = dir / "report.html";
    std::string command = std::string(LANTERN_BINARY_DIR) + "/lantern report";
    for (const fs::path& f : files.all()) command += " " + f.string();
    REQUIRE(shell(command + " --html " + html.string() + " > /dev/null 2>&1") == 0);
    const std::string page = readText(html);
    const std::regex svg_re(R"re(<svg id="([^"]+)"[^>]* width="(\d+)" height="(\d+)")re");
    const std::regex text_re(R"re(<text x="([-\d.]+)" y="([-\d.]+)" font-size="(\d+)"[^>]*)re"
                             R"re(text-anchor="(\w+)"([^>]*)>([^<]*)</text>)re");
    size_t svgs = 0, labels = 0;
    for (auto s = std::sregex_iterator(page.begin(), page.end(), svg_re);
         s != std::sregex_iterator(); ++s) {
        ++svgs;
        const double width = std::stod((*s)[2]), height = std::stod((*s)[3]);
        const size_t end = page.find("</svg>", size_t(s->position()));
        const std::string body = page.substr(size_t(s->position()), end - size_t(s->position()));
        for (auto t = std::sregex_iterator(body.begin(), body.end(), text_re);
             t != std::sregex_iterator(); ++t, ++labels) {
            const double x = std::stod((*t)[1]), y = std::stod((*t)[2]);
            const double size = std::stod((*t)[3]);
            const std::string anchor = (*t)[4], label = (*t)[6];
            // DejaVu Sans averages ~0.6 em a character; 0.66 em errs on the long side.
            const double w = 0.66 * size * double(label.size());
            const bool rotated = std::string((*t)[5]).find("rotate") != std::string::npos;
            INFO((*s)[1] << ": \"" << label << "\" at " << x << "," << y << " " << anchor);
            const double lo = anchor == "start" ? 0 : anchor == "end" ? w : w / 2;
            const double hi = anchor == "start" ? w : anchor == "end" ? 0 : w / 2;
            if (rotated) {  // rotated -90° about (x, y): the text runs along y
                CHECK(y + lo <= height);
                CHECK(y - hi >= 0);
            } else {
                CHECK(x - lo >= 0);
                CHECK(x + hi <= width);
                CHECK(y - size >= 0);
                CHECK(y + 4 <= height);
            }
        }
    }
    CHECK(svgs == kPlots.size());
    CHECK(labels > 100);
}
