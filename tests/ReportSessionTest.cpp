// telemetry/ReportSession: host and peer files joined by frame id, on one clock, with
// known answers (ReportTestUtil.h says how the synthetic session is built).
#include <doctest/doctest.h>

#include <algorithm>
#include <sstream>

#include "ReportTestUtil.h"
#include "telemetry/ReportSession.h"

using namespace lantern::telemetry;
namespace fs = std::filesystem;

namespace {

fs::path sessionDir(const char* name) {
    return fs::path(LANTERN_BINARY_DIR) / "test-output" / "report-session" / name;
}

Session load(const std::vector<fs::path>& files) {
    auto report = loadReport(files);
    REQUIRE_MESSAGE(report.ok(), (report.ok() ? "" : report.error()));
    REQUIRE(report->skipped.empty());
    return joinSession(*report);
}

const PeerStream& peerNamed(const Session& s, const std::string& name) {
    const auto it = std::find_if(s.peers.begin(), s.peers.end(),
                                 [&](const PeerStream& p) { return p.name == name; });
    REQUIRE_MESSAGE(it != s.peers.end(), "no peer " << name);
    return *it;
}

const JoinedFrame& frameOf(const PeerStream& p, uint64_t id) {
    const auto it = std::find_if(p.frames.begin(), p.frames.end(),
                                 [&](const JoinedFrame& f) { return f.frame == id; });
    REQUIRE(it != p.frames.end());
    return *it;
}

double stage(const JoinedFrame& f, Stage s) {
    return f.stage_ms[size_t(s)];
}

}  // namespace

TEST_CASE("report session: peers join their host connection by name, player and frame id") {
    const auto files = report_test::writeSession(sessionDir("join"));
    const Session s = load(files.all());
    REQUIRE(s.peers.size() == 2);  // both connections claimed: no host-side-only stream
    const PeerStream& alpha = peerNamed(s, "alpha");
    CHECK(alpha.conns == std::vector<uint64_t>{1});
    CHECK(alpha.peer_id == "00000000000000a1");
    CHECK(peerNamed(s, "beta").conns == std::vector<uint64_t>{2});
    // The host wrote its frames in reverse; only the id can pair frame 42 with 1.42 ms.
    const JoinedFrame& f42 = frameOf(alpha, 42);
    CHECK(f42.from_host);
    CHECK(stage(f42, Stage::Encode) == doctest::Approx(1.42));
    CHECK(stage(f42, Stage::SimRecord) == doctest::Approx(1.5));  // 1 sim + 0.5 record
    CHECK(stage(f42, Stage::GpuRender) == doctest::Approx(3.5));  // 4 less 0.5 readback
    CHECK(stage(f42, Stage::Readback) == doctest::Approx(0.75));  // 0.5 GPU + 0.25 copy
    CHECK(stage(f42, Stage::QueueWait) == doctest::Approx(0.5));
    CHECK(stage(f42, Stage::Send) == doctest::Approx(0.75));  // the header's stamp
    CHECK(stage(f42, Stage::Network) == doctest::Approx(1.0));
    CHECK(stage(f42, Stage::Reassembly) == doctest::Approx(0.5));
    CHECK(stage(f42, Stage::Decode) == doctest::Approx(3.0));
    CHECK(stage(f42, Stage::Present) == doctest::Approx(12.5));  // 20 age less 7.5
    CHECK(f42.gpu_time_ms == doctest::Approx(4.0));
    CHECK(f42.scale == doctest::Approx(1.0));
    CHECK(stage(frameOf(peerNamed(s, "beta"), 42), Stage::Encode) == doctest::Approx(1.5));
}

TEST_CASE("report session: a peer clock is put on the host's through net.offset_us") {
    const auto files = report_test::writeSession(sessionDir("clock"));
    const Session s = load(files.all());
    CHECK(frameOf(peerNamed(s, "alpha"), 0).t_s == doctest::Approx(2.0));
    CHECK(frameOf(peerNamed(s, "beta"), 0).t_s == doctest::Approx(2.0));
    CHECK(frameOf(peerNamed(s, "beta"), 99).t_s == doctest::Approx(3.98));
    REQUIRE(!s.events.empty());
    const auto quality = std::find_if(s.events.begin(), s.events.end(),
                                      [](const SessionEvent& e) { return e.kind == "quality"; });
    REQUIRE(quality != s.events.end());
    CHECK(quality->t_s == doctest::Approx(3.0));
    CHECK(quality->who == "alpha");
    CHECK(quality->text.find("q70") != std::string::npos);
    CHECK(quality->scale == doctest::Approx(0.75));
}

TEST_CASE("report session: fps, 1 % low, percentiles and frame counts of a peer") {
    const auto files = report_test::writeSession(sessionDir("numbers"));
    const Session s = load(files.all());
    const PeerReport r = summarize(peerNamed(s, "alpha"));
    CHECK(r.frames == 100);
    CHECK(r.shown == 98);
    CHECK(r.never_shown == 2);
    CHECK(r.complete == 96);
    CHECK(r.partial == 4);
    // 97 intervals between shown frames: 96 of 10 ms and one of 100 ms.
    CHECK(r.frame_time_ms.n == 97);
    CHECK(r.frame_time_ms.p50 == doctest::Approx(10.0));
    CHECK(r.frame_time_ms.p99 == doctest::Approx(13.6));  // rank 95.04 between 10 and 100
    CHECK(r.fps == doctest::Approx(1000.0 * 97 / 1060));
    CHECK(r.low_1pct_fps == doctest::Approx(10.0));  // the worst ceil(97/100) = 1: 100 ms
    // input_to_photon_ms 1..98 over the shown frames.
    CHECK(r.input_to_photon_ms.n == 98);
    CHECK(r.input_to_photon_ms.p50 == doctest::Approx(49.5));
    CHECK(r.input_to_photon_ms.p95 == doctest::Approx(93.15));
    CHECK(r.input_to_photon_ms.p99 == doctest::Approx(97.03));
    CHECK(r.age_ms.p99 == doctest::Approx(20.0));
    CHECK(r.bytes.mean == doctest::Approx(10240));
    CHECK(r.stages[size_t(Stage::Present)].mean == doctest::Approx(12.5));
    const PeerReport beta = summarize(peerNamed(s, "beta"));
    CHECK(beta.fps == doctest::Approx(50.0));
    CHECK(beta.low_1pct_fps == doctest::Approx(50.0));
    CHECK(beta.input_to_photon_ms.p99 == doctest::Approx(30.0));
}

TEST_CASE("report session: drops are the sum of count, by side, stage and reason") {
    const auto files = report_test::writeSession(sessionDir("drops"));
    const Session s = load(files.all());
    const PeerStream& alpha = peerNamed(s, "alpha");
    CHECK(alpha.peer_drops.at({"reassemble", "superseded"}) == 5);
    CHECK(alpha.peer_drops.at({"present", "never_shown"}) == 2);
    CHECK(alpha.host_drops.at({"encode", "rate_cap"}) == 10);
    CHECK(peerNamed(s, "beta").host_drops.empty());
    CHECK(s.other_drops.at({"receive", "before_welcome"}) == 2);
    CHECK(summarize(alpha).drops == 17);
}

TEST_CASE("report session: a tier decided again during play says its scale and views") {
    const auto files = report_test::writeSession(sessionDir("tier-in-play"));
    {
        std::ofstream out(files.host, std::ios::binary | std::ios::app);
        out << report_test::line(report_test::kHostStart + 30, "host", "00000000000000aa", "tier",
                                 "\"tier\":\"raster\",\"scale\":0.5,\"policy_scale\":0.5,"
                                 "\"workload\":\"2 views of 640x360\",\"reason\":\"fits\"");
    }
    const Session s = load(files.all());
    std::vector<std::string> texts;
    for (const SessionEvent& e : s.events)
        if (e.kind == "tier") texts.push_back(e.text);
    REQUIRE(texts.size() == 2);
    CHECK(texts[0] == "tier raster (only tier)");  // a record without a workload, as before
    CHECK(texts[1] == "tier raster at scale 0.5 for 2 views of 640x360 (fits)");
}

TEST_CASE("report session: tier, role and migration records become changes when present") {
    const auto files = report_test::writeSession(sessionDir("changes"));
    const Session s = load(files.all());
    std::vector<std::string> kinds;
    for (const SessionEvent& e : s.events) kinds.push_back(e.kind + "@" + e.who);
    INFO(kinds.size());
    CHECK(std::count(kinds.begin(), kinds.end(), "tier@host") == 1);
    CHECK(std::count(kinds.begin(), kinds.end(), "quality@alpha") == 1);
    CHECK(std::count(kinds.begin(), kinds.end(), "migration@beta") == 1);
    CHECK(std::count(kinds.begin(), kinds.end(), "role@beta") == 1);
    const PeerStream& beta = peerNamed(s, "beta");
    const auto migration =
        std::find_if(beta.events.begin(), beta.events.end(),
                     [](const SessionEvent& e) { return e.kind == "migration"; });
    REQUIRE(migration != beta.events.end());
    CHECK(migration->t_s == doctest::Approx(2.5));
    CHECK(migration->text == "from=00000000000000aa, to=00000000000000b2");
    // Without such records (an older file) there are simply fewer changes.
    const Session peer_only = load({files.alpha});
    CHECK(peer_only.events.empty());
}

TEST_CASE("report session: one side only still reports, with what that side measured") {
    const auto files = report_test::writeSession(sessionDir("one-side"));
    const Session peer_only = load({files.alpha});
    REQUIRE(peer_only.peers.size() == 1);
    const JoinedFrame& f = frameOf(peer_only.peers[0], 42);
    CHECK(!f.from_host);
    CHECK(!measured(stage(f, Stage::SimRecord)));
    CHECK(!measured(stage(f, Stage::QueueWait)));
    CHECK(stage(f, Stage::Encode) == doctest::Approx(2.0));  // header: queue wait included
    CHECK(frameOf(peer_only.peers[0], 0).t_s == doctest::Approx(2.0));  // its own first record
    const Session host_only = load({files.host});
    REQUIRE(host_only.peers.size() == 2);
    CHECK(host_only.peers[0].name == "alpha (host side)");
    CHECK(host_only.peers[0].frames.size() == 100);
    CHECK(summarize(host_only.peers[0]).shown == 0);
    CHECK(host_only.peers[0].host_drops.at({"encode", "rate_cap"}) == 10);
}

TEST_CASE("report session: the CSV has PresentMon's column names and a row per frame") {
    const auto files = report_test::writeSession(sessionDir("csv"));
    const std::string csv = renderCsv(load(files.all()));
    std::istringstream in(csv);
    std::string header;
    std::getline(in, header);
    CHECK(header.rfind("Application,TimeInSeconds,MsBetweenPresents,MsBetweenDisplayChange,"
                       "DisplayedTime,Dropped,MsAllInputToPhotonLatency,MsCPUBusy,MsGPUTime,",
                       0) == 0);
    std::vector<std::string> names;
    std::stringstream hs(header);
    for (std::string n; std::getline(hs, n, ',');) names.push_back(n);
    const auto column = [&](const std::string& n) {
        const auto it = std::find(names.begin(), names.end(), n);
        REQUIRE_MESSAGE(it != names.end(), "no column " << n);
        return size_t(it - names.begin());
    };
    std::map<std::string, std::vector<std::string>> alpha;  // Frame → cells
    size_t rows = 0;
    for (std::string row; std::getline(in, row);) {
        std::vector<std::string> cells;
        std::stringstream rs(row);
        for (std::string c; std::getline(rs, c, ',');) cells.push_back(c);
        REQUIRE(cells.size() == names.size());
        ++rows;
        if (cells[column("Peer")] == "alpha") alpha[cells[column("Frame")]] = cells;
    }
    CHECK(rows == 200);
    const auto& f51 = alpha.at("51");
    CHECK(f51[column("Application")] == "lantern");
    CHECK(f51[column("MsBetweenPresents")] == "100.000");
    CHECK(f51[column("MsAllInputToPhotonLatency")] == "52.000");
    CHECK(f51[column("TimeInSeconds")] == "2.600000");  // 2 s + 50 × 10 ms + 100 ms
    CHECK(f51[column("MsGPUTime")] == "4.000");
    CHECK(f51[column("MsEncode")] == "1.510");
    CHECK(f51[column("Dropped")] == "0");
    CHECK(alpha.at("50")[column("DisplayedTime")] == "100.000");
    CHECK(alpha.at("99")[column("Dropped")] == "1");
    CHECK(alpha.at("99")[column("MsAllInputToPhotonLatency")] == "NA");
    CHECK(alpha.at("99")[column("Complete")] == "0");
}

TEST_CASE("report session: decoded_ms makes the peer's parts add up to age, complete from slices") {
    // A peer file as PeerSession writes it since decoded_ms: no `complete` field.
    const fs::path dir = sessionDir("decoded");
    fs::create_directories(dir);
    const fs::path file = dir / "peer.jsonl";
    {
        std::ofstream out(file, std::ios::binary);
        const char* id = "00000000000000c3";
        out << report_test::line(1'000, "peer", id, "role", "\"name\":\"gamma\"");
        const auto frame = [](int f, int slices, const char* decoded) {
            return "\"frame\":" + std::to_string(f) +
                   ",\"shown\":1,\"slices\":" + std::to_string(slices) +
                   ",\"slice_count\":4,\"host_copy_ms\":0.25,\"host_encode_ms\":2,"
                   "\"host_send_ms\":0.75,\"network_ms\":1,\"reassembly_ms\":0.5,"
                   "\"decode_ms\":3,\"decoded_ms\":" +
                   decoded + ",\"age_ms\":20,\"presented_us\":" + std::to_string(2'000 + f);
        };
        out << report_test::line(2'000, "peer", id, "peer_frame", frame(1, 4, "1.5"));
        out << report_test::line(2'001, "peer", id, "peer_frame", frame(2, 3, "-1"));
    }
    const Session s = load({file});
    REQUIRE(s.peers.size() == 1);
    const JoinedFrame& whole = frameOf(s.peers[0], 1);
    CHECK(whole.complete);
    CHECK(stage(whole, Stage::Decode) == doctest::Approx(3.0));    // CPU time, as written
    CHECK(stage(whole, Stage::Present) == doctest::Approx(14.0));  // 20 less 4.5 + 1.5
    const JoinedFrame& partial = frameOf(s.peers[0], 2);
    CHECK(!partial.complete);
    CHECK(stage(partial, Stage::Present) == doctest::Approx(12.5));  // no decoded: decode_ms
}
