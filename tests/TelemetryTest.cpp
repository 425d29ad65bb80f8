// telemetry/TelemetrySink: every record arrives once, in order per producer; a full
// queue drops and says so in the file; names and lines follow DESIGN §8.
#include <doctest/doctest.h>

#include <atomic>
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
                     {"y", 24},
                     {"z", 25}});
    (*sink)->flush();
    const auto lines = readLines((*sink)->path());
    REQUIRE(lines.size() == 1);
    CHECK(lines[0]["kind"].get<std::string>().size() == kMaxKeyChars);
    CHECK(lines[0][std::string(kMaxKeyChars, 'x')].get<std::string>().size() == kMaxTextChars);
    static_assert(kMaxFields == 24, "26 fields passed: the last two must be cut");
    CHECK(lines[0]["fields_truncated"] == 2);
    CHECK(lines[0]["w"] == 23);
    CHECK(!lines[0].contains("y"));
}

TEST_CASE("Telemetry: an unwritable directory is an error naming the path") {
    SinkDesc desc;
    desc.directory = "/proc/lantern-no-such-dir";
    auto sink = TelemetrySink::create(desc);
    REQUIRE(!sink.ok());
    CHECK(sink.error().find("/proc/lantern-no-such-dir") != std::string::npos);
}
