// telemetry/TelemetrySink: every record arrives once, in order per producer; a full
// queue drops and says so in the file; names and lines follow DESIGN §8; strings are cut
// on UTF-8 boundaries and invalid bytes replaced; a killed writer leaves whole lines.
#include <doctest/doctest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "telemetry/TelemetrySink.h"

using namespace lantern::telemetry;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string& name) {
    const fs::path dir = fs::path(LANTERN_BINARY_DIR) / "test-output" / "telemetry" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

std::vector<json> readLines(const fs::path& path) {
    std::ifstream in(path);
    std::vector<json> out;
    std::string line;
    while (std::getline(in, line)) {
        json j = json::parse(line, nullptr, false);
        REQUIRE_MESSAGE(!j.is_discarded(), line);
        REQUIRE(j.is_object());
        out.push_back(std::move(j));
    }
    return out;
}

}  // namespace

TEST_CASE("Telemetry: file name pattern and record schema") {
    const fs::path dir = freshDir("schema");
    SinkDesc desc;
    desc.directory = dir;
    desc.peer_id = 0xabcdef12u;
    desc.role = Role::Host;
    auto sink = TelemetrySink::create(desc);
    REQUIRE_MESSAGE(sink.ok(), (sink.ok() ? "" : sink.error()));
    const std::string name = (*sink)->path().filename().string();
    CHECK(std::regex_match(name, std::regex(R"(telemetry-00000000abcdef12-\d{8}T\d{6}Z\.jsonl)")));
    CHECK((*sink)->path().parent_path() == dir);

    (*sink)->record(42, "host_view_frame", {{"view", 1}, {"frame_ms", 16.5}, {"codec", "jpeg"}});
    (*sink)->setRole(Role::Peer);
    (*sink)->record("role", {{"to", "peer"}, {"quote\"key", "a\\b\n"}});
    (*sink)->flush();
    const auto lines = readLines((*sink)->path());
    REQUIRE(lines.size() == 2);
    CHECK(lines[0]["t_us"] == 42);
    CHECK(lines[0]["role"] == "host");
    CHECK(lines[0]["peer"] == "00000000abcdef12");
    CHECK(lines[0]["kind"] == "host_view_frame");
    CHECK(lines[0]["view"] == 1);
    CHECK(lines[0]["frame_ms"] == 16.5);
    CHECK(lines[0]["codec"] == "jpeg");
    CHECK(lines[1]["role"] == "peer");
    CHECK(lines[1]["quote\"key"] == "a\\b\n");
    CHECK(lines[1]["t_us"].get<uint64_t>() > 0);
}

TEST_CASE("Telemetry: 4 producers, every record exactly once, t_us monotonic per producer") {
    const fs::path dir = freshDir("producers");
    SinkDesc desc;
    desc.directory = dir;
    desc.peer_id = 7;
    desc.start_time = "test";
    desc.queue_capacity = 1 << 16;  // large enough that nothing is dropped
    std::atomic<uint64_t> clock{0};
    desc.clock = [&clock] { return clock.fetch_add(1) + 1; };
    constexpr int kProducers = 4;
    constexpr int kPerProducer = 5000;
    {
        auto sink = TelemetrySink::create(desc);
        REQUIRE(sink.ok());
        CHECK((*sink)->path().filename() == "telemetry-0000000000000007-test.jsonl");
        std::vector<std::thread> threads;
        for (int p = 0; p < kProducers; ++p) {
            threads.emplace_back([&, p] {
                for (int i = 0; i < kPerProducer; ++i) {
                    (*sink)->record("peer_frame", {{"producer", p}, {"seq", i}});
                }
            });
        }
        for (auto& t : threads) t.join();
        CHECK((*sink)->droppedTotal() == 0);
    }  // the destructor drains and closes
    const auto lines = readLines(dir / "telemetry-0000000000000007-test.jsonl");
    CHECK(lines.size() == kProducers * kPerProducer);
    std::map<int, std::vector<std::pair<int, uint64_t>>> seen;
    for (const json& j : lines) {
        seen[j["producer"].get<int>()].push_back({j["seq"].get<int>(), j["t_us"].get<uint64_t>()});
    }
    REQUIRE(seen.size() == kProducers);
    for (const auto& [producer, records] : seen) {
        REQUIRE(records.size() == kPerProducer);
        for (int i = 0; i < kPerProducer; ++i) {
            CHECK(records[i].first == i);  // once each, in the producer's order
            if (i > 0) CHECK(records[i].second > records[i - 1].second);
        }
    }
}

TEST_CASE("Telemetry: a full queue drops, counts and reports the count in the file") {
    const fs::path dir = freshDir("dropped");
    SinkDesc desc;
    desc.directory = dir;
    desc.start_time = "drop";
    desc.queue_capacity = 8;
    auto sink = TelemetrySink::create(desc);
    REQUIRE(sink.ok());
    constexpr int kRecords = 20000;
    // One burst far faster than the writer's 5 ms period fills the 8 slots.
    for (int i = 0; i < kRecords; ++i) (*sink)->record(i, "net", {{"rtt_ms", 1.0}});
    const uint64_t dropped = (*sink)->droppedTotal();
    CHECK(dropped > 0);
    (*sink)->flush();
    const auto lines = readLines((*sink)->path());
    uint64_t reported = 0;
    uint64_t kept = 0;
    for (const json& j : lines) {
        if (j["kind"] == "telemetry_dropped") {
            reported += j["count"].get<uint64_t>();
            CHECK(j["total"].get<uint64_t>() <= dropped);
        } else {
            ++kept;
        }
    }
    CHECK(reported == dropped);
    CHECK(kept + dropped == kRecords);
}

TEST_CASE("Telemetry: long keys, values and too many fields are truncated, not overflowed") {
    Record r;
    r.t_us = 1;
    std::string line;
    formatRecord(r, "00", line);
    CHECK(json::parse(line)["kind"] == "");

    const fs::path dir = freshDir("truncate");
    SinkDesc desc;
    desc.directory = dir;
    desc.start_time = "t";
    auto sink = TelemetrySink::create(desc);
    REQUIRE(sink.ok());
    const std::string long_text(200, 'x');
    (*sink)->record(5, long_text,
                    {{long_text, long_text},
                     {"second", long_text},
                     {"a", 1},
                     {"b", 2},
                     {"c", 3},
                     {"d", 4},
                     {"e", 5},
                     {"f", 6},
                     {"g", 7},
                     {"h", 8},
                     {"i", 9},
                     {"j", 10},
                     {"k", 11},
                     {"l", 12},
                     {"m", 13},
                     {"n", 14},
                     {"o", 15},
                     {"p", 16},
                     {"q", 17},
                     {"r", 18},
                     {"s", 19},
                     {"t", 20},
                     {"u", 21},
                     {"v", 22},
                     {"w", 23},
                     {"y", 24}});
    (*sink)->flush();
    const auto lines = readLines((*sink)->path());
    REQUIRE(lines.size() == 1);
    CHECK(lines[0]["kind"].get<std::string>().size() == kMaxKeyChars);
    // The record's first long text keeps up to kMaxLongTextChars, any other kMaxTextChars.
    CHECK(lines[0][std::string(kMaxKeyChars, 'x')].get<std::string>().size() == kMaxLongTextChars);
    CHECK(lines[0]["second"].get<std::string>().size() == kMaxTextChars);
    static_assert(kMaxFields == 24, "26 fields passed: the last two must be cut");
    CHECK(lines[0]["fields_truncated"] == 2);
    CHECK(lines[0]["v"] == 22);
    CHECK(!lines[0].contains("w"));
    CHECK(!lines[0].contains("y"));
}

TEST_CASE("Telemetry: an unwritable directory is an error naming the path") {
    SinkDesc desc;
    desc.directory = "/proc/lantern-no-such-dir";
    auto sink = TelemetrySink::create(desc);
    REQUIRE(!sink.ok());
    CHECK(sink.error().find("/proc/lantern-no-such-dir") != std::string::npos);
}

namespace {

// The value a sink wrote for `text` in a string field.
std::string roundTrip(const std::string& name, const std::string& text) {
    const fs::path dir = freshDir(name);
    SinkDesc desc;
    desc.directory = dir;
    desc.start_time = "t";
    auto sink = TelemetrySink::create(desc);
    REQUIRE(sink.ok());
    // The first long text of a record takes the long slot: this one tests the short cut.
    (*sink)->record(1, "k", {{"first", std::string(kMaxTextChars + 1, 'f')}, {"name", text}});
    (*sink)->flush();
    const auto lines = readLines((*sink)->path());  // json::parse refuses invalid UTF-8
    REQUIRE(lines.size() == 1);
    return lines[0]["name"].get<std::string>();
}

}  // namespace

TEST_CASE("Telemetry: a string cut at its limit never splits a UTF-8 character") {
    const std::string grin = "\xF0\x9F\x98\x80";  // U+1F600, 4 bytes
    static_assert(kMaxTextChars == 47);
    // The 4-byte character starts at every byte from 40 to 47: it fits whole up to 43,
    // and from 44 on it straddles the limit and must go entirely.
    for (size_t before = 40; before <= 47; ++before) {
        CAPTURE(before);
        const std::string text = std::string(before, 'a') + grin + "tail";
        const std::string kept = roundTrip("utf8-cut", text);
        if (before + grin.size() <= kMaxTextChars) {
            CHECK(kept == std::string(before, 'a') + grin +
                              std::string("tail").substr(0, kMaxTextChars - before - 4));
        } else {
            CHECK(kept == std::string(before, 'a'));
        }
    }
    // Two-byte characters all the way: the cut lands mid-character and backs up one byte.
    const std::string umlauts = [] {
        std::string s;
        for (int i = 0; i < 30; ++i) s += "\xC3\xBC";  // ü
        return s;
    }();
    CHECK(roundTrip("utf8-cut", umlauts) == umlauts.substr(0, 46));
}

TEST_CASE("Telemetry: bytes that are not UTF-8 are written as U+FFFD, the line stays valid") {
    const std::string replacement = "\xEF\xBF\xBD";
    const std::pair<std::string, std::string> cases[] = {
        {"a\xFF"
         "b",
         "a" + replacement + "b"},
        {"\xC0\xAF", replacement + replacement},                    // overlong '/'
        {"\xED\xA0\x80", replacement + replacement + replacement},  // a UTF-16 surrogate
        {"\xF4\x90\x80\x80",
         std::string() + replacement + replacement + replacement + replacement},  // above U+10FFFF
        {"x\x80", "x" + replacement},             // a lone continuation byte
        {"\xE2\x82", replacement + replacement},  // a cut-off sequence
        {"ok \xE2\x82\xAC", "ok \xE2\x82\xAC"},   // € is fine
    };
    for (const auto& c : cases) {
        CAPTURE(c.first);
        CHECK(roundTrip("utf8-invalid", c.first) == c.second);
    }
}

TEST_CASE("Telemetry: a process killed with SIGKILL leaves only whole lines") {
    const fs::path dir = freshDir("sigkill");
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        // Records of varied length (escapes, multi-byte text) as fast as the ring takes
        // them, until killed; 20 s at most, should the parent be gone.
        SinkDesc desc;
        desc.directory = dir;
        desc.start_time = "killed";
        auto sink = TelemetrySink::create(desc);
        if (!sink) _exit(2);
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        for (uint64_t i = 0; std::chrono::steady_clock::now() < until; ++i) {
            const std::string text = std::string(i % 40, 'x') + "\"\\\n\xC3\xBC";
            (*sink)->record("load", {{"i", i}, {"text", text}, {"ms", double(i) / 7.0}});
            if (i % 200 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        _exit(0);
    }
    const fs::path file = dir / "telemetry-0000000000000000-killed.jsonl";
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    std::error_code ec;
    while (std::chrono::steady_clock::now() < until &&
           (!fs::exists(file, ec) || fs::file_size(file, ec) < 512 * 1024))
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    kill(child, SIGKILL);
    int status = 0;
    REQUIRE(waitpid(child, &status, 0) == child);
    CHECK((WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL));
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    REQUIRE(bytes.size() >= 512 * 1024);
    CHECK(bytes.back() == '\n');
    size_t lines = 0;
    for (size_t start = 0; start < bytes.size();) {
        const size_t end = bytes.find('\n', start);
        REQUIRE(end != std::string::npos);
        const std::string line = bytes.substr(start, end - start);
        const json j = json::parse(line, nullptr, false);  // also refuses invalid UTF-8
        REQUIRE_MESSAGE(!j.is_discarded(), "line " << lines + 1 << ": " << line);
        ++lines;
        start = end + 1;
    }
    CHECK(lines > 1000);
}
