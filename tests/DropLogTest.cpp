// telemetry/DropLog: a flood of drops becomes at most one `drop` record per key per
// second, the counts add up to every drop, a quiet key's first drop is written at once,
// and fresh connection ids cannot grow the key table without bound.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>

#include "telemetry/DropLog.h"

using namespace lantern::telemetry;
namespace fs = std::filesystem;

namespace {

struct Written {
    std::vector<nlohmann::json> drops;
    uint64_t file_bytes = 0;
};

// Runs `fill` against a DropLog over a real sink, then reads the file back.
template <class Fill>
Written run(const std::string& name, Fill fill) {
    const fs::path dir = fs::path(LANTERN_BINARY_DIR) / "test-output" / "droplog" / name;
    fs::remove_all(dir);
    SinkDesc desc;
    desc.directory = dir;
    desc.peer_id = 0x42;
    desc.role = Role::Host;
    auto sink = TelemetrySink::create(desc);
    REQUIRE(sink);
    {
        DropLog log(sink->get());
        fill(log);
        log.flush();
    }
    (*sink)->flush();
    const fs::path path = (*sink)->path();
    sink->reset();
    Written w;
    w.file_bytes = fs::file_size(path);
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        auto j = nlohmann::json::parse(line, nullptr, false);
        REQUIRE_MESSAGE(!j.is_discarded(), line);
        if (j.value("kind", "") == "drop") w.drops.push_back(j);
    }
    return w;
}

}  // namespace

TEST_CASE("telemetry drop log: a 5 s flood writes one record per key per second") {
    constexpr uint64_t kDrops = 100'000;
    const Written w = run("flood", [&](DropLog& log) {
        // 100k bad packets from conn 7 over 5 s of the caller's clock, two reasons, and
        // the main loop's tick every millisecond.
        for (uint64_t i = 0; i < kDrops; ++i) {
            const uint64_t now = 1'000'000 + i * 50;
            log.add("receive", i % 3 == 0 ? "truncated" : "bad_magic", 7, 0, now);
            if (i % 20 == 0) log.tick(now);
        }
        CHECK(log.total() == kDrops);
    });
    std::map<std::string, uint64_t> sum;
    std::map<std::string, int> records;
    for (const auto& d : w.drops) {
        CHECK(d["stage"] == "receive");
        CHECK(d["conn"] == 7);
        sum[d["reason"]] += d["count"].get<uint64_t>();
        records[d["reason"]] += 1;
    }
    CHECK(sum["truncated"] + sum["bad_magic"] == kDrops);  // nothing lost in aggregation
    CHECK(sum["truncated"] == (kDrops + 2) / 3);
    for (const auto& [reason, n] : records) {
        CAPTURE(reason);
        CHECK(n >= 5);
        CHECK(n <= 7);  // 5 s: the first at once, one a second, the rest at flush
    }
    CHECK(w.file_bytes < 4096);  // one record per drop would have been ~10 MB
}

TEST_CASE("telemetry drop log: a quiet key is written at once and conn 0 is left out") {
    const Written w = run("quiet", [](DropLog& log) {
        log.add("decode", "corrupt_slice", 0, 41, 5'000'000);
        log.tick(5'000'100);
        log.add("decode", "corrupt_slice", 0, 42, 9'000'000);  // long quiet: written at once
        CHECK(log.recordsWritten() == 2);
    });
    REQUIRE(w.drops.size() == 2);
    CHECK(w.drops[0]["count"] == 1);
    CHECK(w.drops[0]["frame"] == 41);
    CHECK(!w.drops[0].contains("conn"));
    CHECK(w.drops[1]["frame"] == 42);
}

TEST_CASE("telemetry drop log: fresh connection ids past the key cap fold into conn 0") {
    const Written w = run("many-conns", [](DropLog& log) {
        for (uint64_t conn = 1; conn <= 10 * DropLog::kMaxKeys; ++conn)
            log.add("receive", "bad_magic", conn, 0, 1'000'000);
    });
    uint64_t total = 0;
    for (const auto& d : w.drops) total += d["count"].get<uint64_t>();
    CHECK(total == 10 * DropLog::kMaxKeys);
    CHECK(w.drops.size() <= DropLog::kMaxKeys + 2);
}
