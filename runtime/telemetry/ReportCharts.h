// ReportCharts: a joined session → the report page's plots (ReportPlots.h). Private to
// ReportHtml.cpp. Contract: pure, caller's thread.
#pragma once

#include <string>

#include "telemetry/ReportPlots.h"
#include "telemetry/ReportSession.h"

namespace lantern::telemetry {

// The colour a change marker or table row of `who` gets: its peer's, grey for the host.
std::string whoColour(const Session& session, const std::string& who);

std::string frameTimeChart(const Session& session);
std::string inputToPhotonChart(const Session& session);
std::string ageChart(const Session& session);
std::string breakdownChart(const Session& session);
std::string percentileChart(const Session& session);
std::string qualityChart(const Session& session);
std::string bytesChart(const Session& session);

}  // namespace lantern::telemetry
