// lantern_scenegen: writes the default arena and the props. main() only parses the
// command line and wires the builders to their writers.
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string_view>

#include "Arena.h"
#include "GltfWriter.h"
#include "Props.h"

namespace {

constexpr const char* kUsage =
    "usage: lantern_scenegen --out DIR [--seed N] [--scale N]\n"
    "  writes the arena (DIR/scene.gltf, scene.bin, *.png) and the game's dynamic\n"
    "  props (DIR/props.gltf, props.bin); the same seed and scale always give the\n"
    "  same bytes. --scale 1..64 multiplies the props (benchmark scenes; default 1)\n";

constexpr std::uint64_t kMaxScale = 64;

struct Options {
    std::filesystem::path out;
    std::uint64_t seed = lantern::scenegen::kDefaultSeed;
    std::uint64_t scale = 1;
    bool help = false;
};

bool parseNumber(std::string_view text, std::uint64_t& value) {
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value);
    return ec == std::errc() && ptr == end;
}

bool parseOptions(int argc, char** argv, Options& options) {
    for (int i = 1; i < argc; ++i) {
        const std::string_view arg = argv[i];
        const bool has_value = i + 1 < argc;
        if (arg == "--help" || arg == "-h") {
            options.help = true;
            return true;
        }
        if (arg == "--out" && has_value) {
            options.out = argv[++i];
        } else if (arg == "--seed" && has_value) {
            if (!parseNumber(argv[++i], options.seed)) {
                std::fprintf(stderr, "lantern_scenegen: --seed wants a decimal number\n");
                return false;
            }
        } else if (arg == "--scale" && has_value) {
            if (!parseNumber(argv[++i], options.scale) || options.scale < 1 ||
                options.scale > kMaxScale) {
                std::fprintf(stderr, "lantern_scenegen: --scale wants a number from 1 to %llu\n",
                             static_cast<unsigned long long>(kMaxScale));
                return false;
            }
        } else {
            std::fprintf(stderr, "lantern_scenegen: unexpected argument '%s'\n", argv[i]);
            return false;
        }
    }
    return !options.out.empty();
}

}  // namespace

int main(int argc, char** argv) {
    Options options;
    const bool parsed = parseOptions(argc, argv, options);
    if (options.help) {
        std::fputs(kUsage, stdout);
        return 0;
    }
    if (!parsed) {
        std::fputs(kUsage, stderr);
        return 2;
    }
    try {
        using lantern::scenegen::GltfWriter;
        GltfWriter scene("scene", "arena");
        lantern::scenegen::buildArena(scene, options.seed,
                                      static_cast<std::uint32_t>(options.scale));
        GltfWriter props("props", "props");
        lantern::scenegen::buildProps(props);
        for (const GltfWriter* writer : {&scene, &props}) {
            if (lantern::Result<void> written = writer->write(options.out); !written) {
                std::fprintf(stderr, "lantern_scenegen: %s\n", written.error().c_str());
                return 1;
            }
        }
    } catch (const std::exception& e) {
        // Only generator bugs throw (see GltfWriter.h); report instead of aborting.
        std::fprintf(stderr, "lantern_scenegen: %s\n", e.what());
        return 1;
    }
    return 0;
}
