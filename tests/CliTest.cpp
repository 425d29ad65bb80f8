// The command line (runtime/app/Args on Debian's CLI11): every subcommand answers --help
// with its own usage and exits 0, listing every flag its usage names; bad values are
// refused with exit 2 and a message naming the flag and its range.
#include <doctest/doctest.h>

#include <regex>
#include <set>
#include <string>

#include "GpuTestUtil.h"

namespace {

using lantern::test::lanternProgram;
using lantern::test::runProgram;

// The commands the top-level usage lists: a new command is tested without editing here.
std::set<std::string> listedCommands() {
    const auto top = runProgram(lanternProgram() + " --help");
    REQUIRE(top.exit_code == 0);
    std::set<std::string> out;
    const std::regex command("\n  lantern ([a-z]+)");
    for (auto it = std::sregex_iterator(top.output.begin(), top.output.end(), command);
         it != std::sregex_iterator(); ++it)
        out.insert((*it)[1]);
    return out;
}

void checkMessage(const std::string& args, const std::string& message) {
    const auto r = runProgram(lanternProgram() + " " + args);
    INFO("lantern " << args << ":\n" << r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(message) != std::string::npos);
}

}  // namespace

TEST_CASE("cli: every subcommand answers --help with its own usage and exits 0") {
    const std::set<std::string> commands = listedCommands();
    for (const char* known : {"caps", "render", "bench", "demo", "play", "host", "join", "report"})
        CHECK_MESSAGE(commands.count(known) == 1, known << " missing from lantern --help");
    const std::regex flag("--[a-z][a-z-]*");
    for (const std::string& command : commands) {
        for (const char* help : {"--help", "-h"}) {
            const auto r = runProgram(lanternProgram() + " " + command + " " + help);
            INFO("lantern " << command << " " << help << ":\n" << r.output);
            CHECK(r.exit_code == 0);
            CHECK(r.output.rfind("usage: lantern " + command, 0) == 0);
            // Every flag the usage line and description name has its own line under
            // Options, with its value's type (ranges for numbers) and help.
            const size_t options = r.output.find("\nOptions:\n");
            REQUIRE(options != std::string::npos);
            const std::string head = r.output.substr(0, options);
            size_t named = 0;
            for (auto it = std::sregex_iterator(head.begin(), head.end(), flag);
                 it != std::sregex_iterator(); ++it, ++named) {
                const std::string line = "\n  " + it->str();
                CHECK_MESSAGE(r.output.find(line + " ", options) != std::string::npos, it->str());
            }
            CHECK(named > 0);
        }
    }
    // Numbers show their range and default.
    const auto host = runProgram(lanternProgram() + " host --help");
    CHECK(host.output.find("--port 0..65535") != std::string::npos);
    CHECK(host.output.find("--max-peers 1..8") != std::string::npos);
    CHECK(host.output.find("(default 60)") != std::string::npos);  // --fps
}

TEST_CASE("cli: bad values are refused naming the flag and its range") {
    checkMessage("host --port 70000", "lantern host: --port 70000: must be between 0 and 65535");
    checkMessage("host --port=70000", "--port 70000: must be between 0 and 65535");
    checkMessage("host --port 1 --port 70000", "--port 70000: must be between");  // the last
    checkMessage("demo --peers 0", "lantern demo: --peers 0: must be between 1 and 7");
    checkMessage("demo --tier fast", "lantern demo: --tier fast: not a tier (raster, rt-shadows");
    checkMessage("play --discovery-window-ms 100",
                 "lantern play: --discovery-window-ms 100: must be between 500 and 60000");
    checkMessage("join 127.0.0.1 --seconds x", "--seconds 'x': not a whole number");
    checkMessage("host --seconds -1", "--seconds '-1': not a whole number");
    checkMessage("bench --render --frames 2", "--frames 2: must be between 3 and 10000");
    checkMessage("report --html", "lantern report: --html needs a value");
    checkMessage("join 127.0.0.1 --name", "--name needs a value");
    checkMessage("caps --bogus", "lantern caps: unknown argument '--bogus'");
    checkMessage("join 127.0.0.1 extra", "lantern join: unknown argument 'extra'");
    checkMessage("join", "missing HOST[:PORT]");
    checkMessage("render --size 12xfoo", "--size '12xfoo': expected WIDTHxHEIGHT");
    checkMessage("bench", "which bench? --render, --game, --tiers, --stream or --election");
}
