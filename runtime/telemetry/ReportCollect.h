// ReportCollect: one parsed telemetry record → the typed records of its file
// (ReportRecords.h). Private to Report*.cpp, the only files that may see nlohmann-json.
// Contract: pure, caller's thread; `record` is a JSON object with string `kind` and
// unsigned `t_us` (Report.cpp checks both before calling).
#pragma once

#include <nlohmann/json_fwd.hpp>

#include "telemetry/ReportRecords.h"

namespace lantern::telemetry {

void collectRecord(FileRecords& file, const nlohmann::json& record);

}  // namespace lantern::telemetry
