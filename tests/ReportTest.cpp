// telemetry/Report and `lantern report`: known percentiles and drop rates of a synthetic
// file, bad lines skipped and named, the CLI's exit codes and its HTML page.
#include <doctest/doctest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "telemetry/Report.h"

using namespace lantern::telemetry;
namespace fs = std::filesystem;

namespace {

fs::path reportDir() {
    const fs::path dir = fs::path(LANTERN_BINARY_DIR) / "test-output" / "report";
    fs::create_directories(dir);
    return dir;
}

// 100 peer frames with frame_ms 1..100 and input_to_photon_ms 2..200, 5 late decodes,
// 2 host encode drops over 10 host frames; then garbage and a truncated last line.
fs::path writeSynthetic(bool with_bad_lines) {
    const fs::path path = reportDir() / (with_bad_lines ? "bad.jsonl" : "good.jsonl");
    std::ofstream out(path, std::ios::binary);
    const char* common = R"("peer":"0000000000000001")";
    for (int i = 1; i <= 100; ++i) {
        out << R"({"t_us":)" << 1000000 + i * 16000 << R"(,"role":"peer",)" << common
            << R"(,"kind":"peer_frame","frame_ms":)" << i << R"(,"input_to_photon_ms":)" << 2 * i
            << "}\n";
        if (with_bad_lines && i == 50) out << "this is not json\n";
    }
    for (int i = 0; i < 5; ++i) {
        out << R"({"t_us":2000000,"role":"peer",)" << common
            << R"(,"kind":"drop","stage":"decode","reason":"late"})"
            << "\n";
    }
    for (int i = 0; i < 10; ++i) {
        out << R"({"t_us":2000000,"role":"host",)" << common
            << R"(,"kind":"host_view_frame","encode_ms":1.5})"
            << "\n";
    }
    for (int i = 0; i < 2; ++i) {
        out << R"({"t_us":2000000,"role":"host",)" << common
            << R"(,"kind":"drop","stage":"encode","reason":"queue_full"})"
            << "\n";
    }
    if (with_bad_lines) out << R"({"t_us":2000001,"role":"peer","kind":"peer_fr)";
    return path;
}

struct ProcessResult {
    int exit_code = -1;
    std::string output;
};

ProcessResult run(const std::string& arguments) {
    const std::string command =
        std::string(LANTERN_BINARY_DIR) + "/lantern report " + arguments + " 2>&1";
    ProcessResult r;
    FILE* pipe = popen(command.c_str(), "r");
    REQUIRE(pipe != nullptr);
    char buffer[4096];
    size_t n = 0;
    while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) r.output.append(buffer, n);
    const int status = pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

}  // namespace

TEST_CASE("Report: percentile and 1 % low definitions") {
    std::vector<double> v;
    for (int i = 1; i <= 100; ++i) v.push_back(i);
    CHECK(percentile(v, 50) == doctest::Approx(50.5));
    CHECK(percentile(v, 95) == doctest::Approx(95.05));
    CHECK(percentile(v, 99) == doctest::Approx(99.01));
    CHECK(percentile(v, 0) == 1);
    CHECK(percentile(v, 100) == 100);
    CHECK(percentile({7.0}, 99) == 7);
    CHECK(lowOnePercent(v) == 100);
    v.push_back(101);  // 101 values: the worst 2 (ceil 1.01)
    CHECK(lowOnePercent(v) == doctest::Approx(100.5));
    CHECK(isFrameTimeLike("frame_ms"));
    CHECK(isFrameTimeLike("input_to_photon_ms"));
    CHECK(!isFrameTimeLike("bytes"));
}

TEST_CASE("Report: synthetic file gives known percentiles and drop rates") {
    auto report = loadReport({writeSynthetic(false)});
    REQUIRE_MESSAGE(report.ok(), (report.ok() ? "" : report.error()));
    CHECK(report->skipped.empty());
    const auto& frames = report->series.at("peer_frame").at("frame_ms");
    REQUIRE(frames.size() == 100);
    CHECK(frames.front().t_us == 0);  // rebased to the file's first record
    const FieldStats s = fieldStats(frames, true);
    CHECK(s.p50 == doctest::Approx(50.5));
    CHECK(s.p99 == doctest::Approx(99.01));
    CHECK(s.low_1pct == 100);
    const FieldStats latency =
        fieldStats(report->series.at("peer_frame").at("input_to_photon_ms"), true);
    CHECK(latency.p50 == doctest::Approx(101));
    REQUIRE(report->drops.size() == 2);
    for (const DropRate& d : report->drops) {
        if (d.reason == "late") {
            CHECK(d.stage == "decode");
            CHECK(d.frame_kind == "peer_frame");
            CHECK(d.drops == 5);
            CHECK(d.frames == 100);
            CHECK(d.rate == doctest::Approx(0.05));
        } else {
            CHECK(d.reason == "queue_full");
            CHECK(d.frame_kind == "host_view_frame");
            CHECK(d.rate == doctest::Approx(0.2));
        }
    }
    const std::string table = formatTable(*report);
    CHECK(table.find("frame_ms") != std::string::npos);
    CHECK(table.find("queue_full") != std::string::npos);
}

TEST_CASE("Report: garbage and truncated lines are skipped, counted and named") {
    const fs::path path = writeSynthetic(true);
    auto report = loadReport({path});
    REQUIRE(report.ok());
    REQUIRE(report->skipped.size() == 2);
    CHECK(report->skipped[0].find(path.string() + ":51:") == 0);
    CHECK(report->skipped[1].find(path.string() + ":119:") == 0);
    CHECK(report->series.at("peer_frame").at("frame_ms").size() == 100);
}

TEST_CASE("Report: lantern report writes a self-contained HTML page") {
    const fs::path html = reportDir() / "report.html";
    fs::remove(html);
    const auto r = run(writeSynthetic(true).string() + " --html " + html.string());
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(r.output.find("bad.jsonl:51: skipped") != std::string::npos);
    CHECK(r.output.find("p99") != std::string::npos);
    CHECK(r.output.find("1%low") != std::string::npos);
    std::ifstream in(html);
    REQUIRE(in);
    std::stringstream page;
    page << in.rdbuf();
    const std::string text = page.str();
    CHECK(text.find("<svg") != std::string::npos);
    CHECK(text.find("Frame time per peer") != std::string::npos);
    CHECK(text.find("input_to_photon_ms") != std::string::npos);  // the every-field table
    CHECK(text.find("<script") == std::string::npos);
    CHECK(text.find("http://www.w3.org/2000/svg") != std::string::npos);  // the only URL
    CHECK(text.find("https://") == std::string::npos);
}

TEST_CASE("Report: a missing file exits 1 naming it") {
    const auto r = run("/nonexistent/telemetry-x.jsonl");
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("/nonexistent/telemetry-x.jsonl") != std::string::npos);
}

TEST_CASE("Report: lantern report --help prints its own usage and exits 0") {
    const auto r = run("--help");
    CHECK(r.exit_code == 0);
    CHECK(r.output.find("usage: lantern report FILE.jsonl...") != std::string::npos);
    CHECK(r.output.find("--csv OUT") != std::string::npos);
    const auto bad = run("--bogus x.jsonl");
    CHECK(bad.exit_code == 2);
    CHECK(bad.output.find("unknown argument '--bogus'") != std::string::npos);
    const auto none = run("");
    CHECK(none.exit_code == 2);
    CHECK(none.output.find("no telemetry file given") != std::string::npos);
}

TEST_CASE("Report: lantern report writes the CSV and --fields adds every field") {
    const fs::path csv = reportDir() / "report.csv";
    fs::remove(csv);
    const auto r = run(writeSynthetic(false).string() + " --csv " + csv.string() + " --fields");
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(r.output.find("queue_full") != std::string::npos);  // formatTable's drop rates
    std::ifstream in(csv);
    REQUIRE(in);
    std::string header;
    std::getline(in, header);
    CHECK(header.rfind("Application,TimeInSeconds,", 0) == 0);
    const auto unwritable = run(writeSynthetic(false).string() + " --csv /nonexistent/x.csv");
    CHECK(unwritable.exit_code == 1);
    CHECK(unwritable.output.find("/nonexistent/x.csv: cannot write") != std::string::npos);
}
