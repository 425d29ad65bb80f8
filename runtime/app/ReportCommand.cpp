// `lantern report FILE.jsonl... [--html OUT.html] [--csv OUT.csv] [--fields]`: host and
// peer telemetry files joined by frame id → a summary per peer (+ page, + CSV).
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/Args.h"
#include "app/Commands.h"
#include "telemetry/ReportSession.h"

namespace lantern::app {

namespace {

constexpr const char* kSynopsis =
    "report FILE.jsonl... [--html OUT.html] [--csv OUT.csv] [--fields]";
constexpr const char* kAbout =
    "Joins host and peer telemetry files (telemetry-*.jsonl, any order) by frame id and\n"
    "prints a summary per peer: fps and 1 % low, input-to-photon and streaming latency\n"
    "p50/p95/p99, the latency of each stage (host sim/record, GPU render, readback, queue\n"
    "wait, encode, send, network, reassembly, decode, present), bytes per frame, complete\n"
    "and partial frames, drops by side, stage and reason, quality/scale/tier/role changes.";

int usageError(const std::string& why) {
    std::fprintf(stderr, "lantern report: %s\nusage: lantern %s (lantern report --help)\n",
                 why.c_str(), kSynopsis);
    return 2;
}

bool write(const std::string& path, const std::string& text) {
    if (auto ok = telemetry::writeTextFile(path, text); !ok) {
        std::fprintf(stderr, "lantern report: %s\n", ok.error().c_str());
        return false;
    }
    std::printf("wrote %s\n", path.c_str());
    return true;
}

}  // namespace

int reportCommand(int argc, char** argv) {
    Args args("report", kSynopsis, kAbout);
    std::optional<std::string> html_path, csv_path;
    bool fields = false;
    std::vector<std::string> operands;
    args.operands(operands, "FILE.jsonl...", "telemetry files of one session, host and peers");
    args.value("--html", html_path, "OUT",
               "also write a self-contained page with plots (no scripts, no network)");
    args.value("--csv", csv_path, "OUT",
               "also write one row per frame per peer (PresentMon's column names where a "
               "field means the same; runtime/telemetry/README.md lists them)");
    args.flag("--fields", fields, "also print p50/p95/p99 of every numeric field of every kind");
    args.footer("exit status: 0 done, 1 a file could not be read or written, 2 bad arguments");
    auto parsed = args.parse(argc, argv, 2);
    if (!parsed) return usageError(parsed.error());
    if (*parsed) return 0;
    if (operands.empty()) return usageError("no telemetry file given");
    const std::vector<std::filesystem::path> files(operands.begin(), operands.end());
    auto report = telemetry::loadReport(files);
    if (!report.ok()) {
        std::fprintf(stderr, "lantern report: %s\n", report.error().c_str());
        return 1;
    }
    // Skipped lines are expected (a process killed mid-line) but must not go unnoticed.
    for (const std::string& s : report->skipped) std::fprintf(stderr, "%s\n", s.c_str());
    if (!report->skipped.empty()) {
        std::fprintf(stderr, "lantern report: skipped %zu of %llu lines\n", report->skipped.size(),
                     static_cast<unsigned long long>(report->lines));
    }
    const telemetry::Session session = telemetry::joinSession(*report);
    if (session.peers.empty()) {
        // A `lantern play` file (role local) or a host that streamed to no one: no peer
        // to summarise, so what it does hold.
        std::printf("no streamed frames to a peer in %s; every numeric field instead:\n%s",
                    files.size() == 1 ? "this file" : "these files",
                    telemetry::formatTable(*report).c_str());
    } else {
        std::fputs(telemetry::formatSummary(session).c_str(), stdout);
        if (fields) std::printf("\n%s", telemetry::formatTable(*report).c_str());
    }
    bool ok = true;
    if (html_path) ok = write(*html_path, telemetry::renderSessionHtml(*report, session)) && ok;
    if (csv_path) ok = write(*csv_path, telemetry::renderCsv(session)) && ok;
    return ok ? 0 : 1;
}

}  // namespace lantern::app
