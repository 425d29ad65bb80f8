#include "telemetry/ReportCharts.h"

#include <algorithm>
#include <cstdio>

namespace lantern::telemetry {

namespace {

constexpr size_t kMaxMarkers = 400;  // beyond that a time axis is only dashes
constexpr const char* kHostColour = "#555555";

// Every change of the session, numbered as the page's "Changes" table numbers them.
std::vector<PlotMarker> markers(const Session& session) {
    std::vector<PlotMarker> out;
    for (size_t i = 0; i < session.events.size() && i < kMaxMarkers; ++i) {
        const SessionEvent& e = session.events[i];
        out.push_back({e.t_s, static_cast<int>(i + 1), whoColour(session, e.who)});
    }
    return out;
}

AxisSpec timeAxis(const Session& session) {
    return {"session time (s)", 0.0, std::max(session.duration_s, 1e-3)};
}

template <class Field>
std::vector<std::pair<double, double>> overTime(const PeerStream& peer, Field field) {
    std::vector<std::pair<double, double>> out;
    for (const JoinedFrame& f : peer.frames)
        if (measured(f.t_s) && measured(field(f))) out.push_back({f.t_s, field(f)});
    return out;
}

// A y maximum that a few outliers do not set: 1.5 × the largest p99, unless the data's
// maximum is lower. The renderer counts the points it draws on the edge.
double robustMax(const std::vector<PlotSeries>& series) {
    double p99 = 0, top = 0;
    for (const PlotSeries& s : series) {
        std::vector<double> v;
        for (const auto& [x, y] : s.points) v.push_back(y);
        if (v.empty()) continue;
        p99 = std::max(p99, percentile(v, 99));
        top = std::max(top, *std::max_element(v.begin(), v.end()));
    }
    return top <= 1.5 * p99 || p99 <= 0 ? kNotMeasured : 1.5 * p99;
}

std::string fixed(double v, const char* format = "%.1f") {
    if (!measured(v)) return "-";
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, format, v);
    return buffer;
}

}  // namespace

std::string whoColour(const Session& session, const std::string& who) {
    for (size_t i = 0; i < session.peers.size(); ++i)
        if (session.peers[i].name == who) return peerColour(i);
    return kHostColour;
}

namespace {

// One line per peer of `field` over session time, changes marked.
template <class Field>
std::string overTimeChart(const Session& session, const PlotId& id, const char* y_label,
                          Field field, bool robust) {
    LinePlot plot;
    plot.id = id;
    plot.x = timeAxis(session);
    plot.y = {y_label, 0.0, kNotMeasured};
    for (size_t i = 0; i < session.peers.size(); ++i) {
        const PeerStream& p = session.peers[i];
        plot.series.push_back({p.name, peerColour(i), false, false, false, overTime(p, field),
                               peerLineWidth(i, session.peers.size())});
    }
    if (robust) plot.y.max = robustMax(plot.series);
    plot.markers = markers(session);
    return renderLinePlot(plot);
}

}  // namespace

std::string frameTimeChart(const Session& session) {
    return overTimeChart(
        session, kFrameTimePlot, "frame time: present to present (ms)",
        [](const JoinedFrame& f) { return f.shown ? f.ms_between_presents : kNotMeasured; }, true);
}

std::string inputToPhotonChart(const Session& session) {
    return overTimeChart(
        session, kInputToPhotonPlot, "input-to-photon (ms)",
        [](const JoinedFrame& f) { return f.input_to_photon_ms; }, true);
}

std::string ageChart(const Session& session) {
    return overTimeChart(
        session, kAgePlot, "streaming latency, age (ms)",
        [](const JoinedFrame& f) { return f.age_ms; }, true);
}

std::string breakdownChart(const Session& session) {
    StackedBars bars;
    bars.value_label = "mean per shown frame, stacked in pipeline order (ms)";
    for (size_t s = 0; s < kStageCount; ++s)
        bars.segments.push_back({kStageNames[s], kStageColours[s]});
    for (const PeerStream& p : session.peers) {
        const PeerReport r = summarize(p);
        bars.categories.push_back(p.name);
        std::vector<double> row;
        double sum = 0;
        for (const Stats& s : r.stages) {
            row.push_back(s.mean);
            if (measured(s.mean)) sum += s.mean;
        }
        bars.values.push_back(row);
        bars.notes.push_back("sum " + fixed(sum) + " ms;  streaming (age) mean " +
                             fixed(r.age_ms.mean) + ", p50 " + fixed(r.age_ms.p50) +
                             " ms;  input-to-photon p50 " + fixed(r.input_to_photon_ms.p50) +
                             " ms");
    }
    return renderStackedBars(bars);
}

namespace {

std::vector<std::pair<double, double>> cdf(std::vector<double> v) {
    std::erase_if(v, [](double x) { return !measured(x); });
    std::sort(v.begin(), v.end());
    std::vector<std::pair<double, double>> out;
    for (size_t i = 0; i < v.size(); ++i)
        out.push_back({v[i], 100.0 * static_cast<double>(i + 1) / static_cast<double>(v.size())});
    return out;
}

}  // namespace

std::string percentileChart(const Session& session) {
    LinePlot plot;
    plot.id = kCdfPlot;
    plot.y = {"frames at or below (%)", 0.0, 100.0};
    plot.x = {"latency (ms, logarithmic)", 0.0, kNotMeasured, true};
    for (size_t i = 0; i < session.peers.size(); ++i) {
        const PeerStream& p = session.peers[i];
        std::vector<double> i2p, age;
        for (const JoinedFrame& f : p.frames) i2p.push_back(f.input_to_photon_ms);
        for (const JoinedFrame& f : p.frames) age.push_back(f.age_ms);
        const double width = peerLineWidth(i, session.peers.size());
        plot.series.push_back(
            {p.name + " input-to-photon", peerColour(i), false, false, false, cdf(i2p), width});
        plot.series.push_back(
            {p.name + " streaming (age)", peerColour(i), true, false, false, cdf(age), width});
    }
    plot.y_guides = {{50, "p50"}, {95, "p95"}, {99, "p99"}};
    return renderLinePlot(plot);
}

std::string qualityChart(const Session& session) {
    LinePlot plot;
    plot.id = kQualityPlot;
    plot.x = timeAxis(session);
    // 10 % above 100 and 1.0, so a peer at full quality and scale is not on the border;
    // the two axes share grid lines (100 ↔ 1.0).
    plot.y = {"JPEG quality (0-100)", 0.0, 110.0};
    plot.y2 = {"resolution scale", 0.0, 1.1};
    for (size_t i = 0; i < session.peers.size(); ++i) {
        const PeerStream& p = session.peers[i];
        const double width = peerLineWidth(i, session.peers.size());
        plot.series.push_back({p.name + " quality", peerColour(i), false, true, false,
                               overTime(p, [](const JoinedFrame& f) { return f.quality; }), width});
        auto scale = overTime(p, [](const JoinedFrame& f) { return f.scale; });
        if (!scale.empty())
            plot.series.push_back({p.name + " scale (right axis)", peerColour(i), true, true, true,
                                   std::move(scale), width});
    }
    plot.markers = markers(session);
    return renderLinePlot(plot);
}

std::string bytesChart(const Session& session) {
    return overTimeChart(
        session, kBytesPlot, "frame size (KB)",
        [](const JoinedFrame& f) { return f.bytes / 1024.0; }, false);
}

}  // namespace lantern::telemetry
