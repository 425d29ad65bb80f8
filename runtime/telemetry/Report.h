// Report: telemetry JSONL files -> percentiles, 1 % lows, drop rates, HTML (DESIGN §8).
//
// Contract: plain functions on values, any thread, no shared state. loadReport() owns
// nothing after it returns; a file that cannot be opened is an Error naming it, while a
// bad line inside a file (garbage, or the truncated last line of a process that died)
// is skipped and listed in Report::skipped as "file:line: reason".
//
// Definitions:
//  - percentile(p): linear interpolation between closest ranks on the sorted values
//    (numpy's default, "type 7"): rank = p/100 * (n - 1), so 1..100 gives p50 = 50.5,
//    p95 = 95.05, p99 = 99.01.
//  - 1 % low: for frame-time-like fields (isFrameTimeLike) where larger is worse, the
//    mean of the worst ceil(n / 100) values; 1..100 gives 100.
//  - drop rate: records of kind "drop" grouped by (stage, reason), divided by the number
//    of frame records of the frame kind they belong to: the drop's `frame_kind` string
//    field if present, else "peer_frame" for role peer and "host_view_frame" otherwise.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/Result.h"
#include "telemetry/ReportRecords.h"

namespace lantern::telemetry {

struct Sample {
    uint64_t t_us = 0;
    double value = 0.0;
};

struct FieldStats {
    size_t count = 0;
    double p50 = 0, p95 = 0, p99 = 0, min = 0, max = 0, mean = 0;
    bool frame_time_like = false;
    double low_1pct = 0;  // only when frame_time_like
};

struct DropRate {
    std::string stage, reason, frame_kind;
    uint64_t drops = 0;
    uint64_t frames = 0;
    double rate = 0.0;  // drops / frames; 0 when frames is 0
};

struct Report {
    // kind -> field -> samples in file order (t_us relative to the earliest record).
    std::map<std::string, std::map<std::string, std::vector<Sample>>> series;
    std::map<std::string, uint64_t> records_per_kind;
    std::vector<DropRate> drops;
    std::vector<std::string> skipped;  // "file:line: reason"
    uint64_t lines = 0;
    // Per file, the records the per-peer report joins (ReportRecords.h, ReportSession.h).
    std::vector<FileRecords> files;
};

double percentile(std::vector<double> values, double p);
double lowOnePercent(std::vector<double> values);
bool isFrameTimeLike(const std::string& field);
FieldStats fieldStats(const std::vector<Sample>& samples, bool frame_time_like);

Result<Report> loadReport(const std::vector<std::filesystem::path>& files);

// Writes `text` to `path`, replacing it; an error names the file and errno's reason.
Result<void> writeTextFile(const std::filesystem::path& path, const std::string& text);

// Every numeric field of every kind: n, p50/p95/p99, 1 % low, max (`report --fields`).
std::string formatTable(const Report& report);
// One self-contained page: the per-peer report (ReportSession.h) with inline SVG plots
// and tables; no scripts, fonts or links.
std::string renderHtml(const Report& report);

}  // namespace lantern::telemetry
