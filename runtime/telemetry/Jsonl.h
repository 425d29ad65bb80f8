// Jsonl: the one reader of telemetry files (DESIGN §8): `lantern report`, `demo`, the
// benches, the play session's tests and its helpers all read records through it, so a
// truncated last line or garbage is handled the same way everywhere.
// Contract: pure functions on the caller's thread; files are read whole, one record per
// line. A line that is not a JSON object with a string `kind` and an unsigned `t_us` is
// skipped and named ("FILE:LINE: skipped: why"), never thrown on.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/Result.h"

namespace lantern::telemetry {

struct JsonlRecord {
    uint64_t line = 0;  // 1-based line number in its file
    nlohmann::json value;
};

struct JsonlFile {
    std::filesystem::path path;
    std::vector<JsonlRecord> records;
    uint64_t lines = 0;                // non-empty lines read
    std::vector<std::string> skipped;  // "FILE:LINE: skipped: why"
};

// Why a line is not a record ("not JSON (garbage or a truncated line)"), or empty if it is
// one; `out` holds the parsed object then.
std::string parseRecordLine(const std::string& line, nlohmann::json& out);
// Every record of a file; an error only if it cannot be opened.
Result<JsonlFile> readJsonlFile(const std::filesystem::path& path);
// The records' values only; empty if the file cannot be opened (a process that has not
// written yet).
std::vector<nlohmann::json> readRecords(const std::filesystem::path& path);
// The records of one kind, in file order.
std::vector<nlohmann::json> recordsOfKind(const std::vector<nlohmann::json>& records,
                                          const std::string& kind);
// Every `telemetry-*.jsonl` in `dir` (sorted by name; empty if `dir` does not exist).
std::vector<std::filesystem::path> telemetryFilesIn(const std::filesystem::path& dir);

}  // namespace lantern::telemetry
