// lantern_scenegen: writes the default scene. main() only parses the command
// line and wires the scene builder to the writer.
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string_view>

#include "GltfWriter.h"
#include "Scene.h"

namespace {

constexpr const char* kUsage =
    "usage: lantern_scenegen --out DIR [--seed N]\n"
    "  writes DIR/scene.gltf, DIR/scene.bin and DIR/*.png; the same seed always\n"
    "  gives the same bytes\n";

struct Options {
    std::filesystem::path out;
    std::uint64_t seed = lantern::scenegen::kDefaultSeed;
    bool help = false;
};

bool parseSeed(std::string_view text, std::uint64_t& seed) {
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, seed);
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
            if (!parseSeed(argv[++i], options.seed)) {
                std::fprintf(stderr, "lantern_scenegen: --seed wants a decimal number\n");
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
        lantern::scenegen::GltfWriter writer;
        lantern::scenegen::buildCourtyard(writer, options.seed);
        if (lantern::Result<void> written = writer.write(options.out); !written) {
            std::fprintf(stderr, "lantern_scenegen: %s\n", written.error().c_str());
            return 1;
        }
    } catch (const std::exception& e) {
        // Only generator bugs throw (see GltfWriter.h); report instead of aborting.
        std::fprintf(stderr, "lantern_scenegen: %s\n", e.what());
        return 1;
    }
    return 0;
}
