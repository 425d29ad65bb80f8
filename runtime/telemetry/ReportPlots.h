// ReportPlots: the report page's charts as inline SVG that a person can read — axes with
// units and tick labels, a legend naming every series, numbered change markers on a time
// axis — and that a test can find in a screenshot.
//
// Contract: pure functions returning SVG text, any thread. Every label stays inside the
// SVG's box: margins hold the tick labels, an x tick label that would run past the right
// edge ends at its tick, guide labels closer than a line apart alternate above/below their
// lines, legends wrap onto more rows. A point beyond an axis maximum the
// caller set is drawn on the edge and counted in a note under the plot ("N points above
// ..."), so one 2 s shader-compile frame cannot flatten a plot of 30 ms frames.
// Each plot area is filled with its own near-white tint (PlotId::background): a test looks
// for that exact colour in a screenshot to find the box, then for the series colours in it.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "telemetry/ReportRecords.h"

namespace lantern::telemetry {

struct PlotId {
    const char* id;          // the SVG element's id
    const char* background;  // the plot area's fill, "#rrggbb"
};
inline constexpr PlotId kFrameTimePlot{"plot-frame-time", "#fcfcf2"};
inline constexpr PlotId kInputToPhotonPlot{"plot-input-to-photon", "#f2fcfc"};
inline constexpr PlotId kAgePlot{"plot-age", "#f6f2fc"};
inline constexpr PlotId kBreakdownPlot{"plot-breakdown", "#fcf2fc"};
inline constexpr PlotId kCdfPlot{"plot-cdf", "#f2f2fc"};
inline constexpr PlotId kQualityPlot{"plot-quality", "#fcf6f0"};
inline constexpr PlotId kBytesPlot{"plot-bytes", "#f0fcf2"};
inline constexpr std::array<PlotId, 7> kPlots = {kFrameTimePlot, kInputToPhotonPlot, kAgePlot,
                                                 kBreakdownPlot, kCdfPlot,           kQualityPlot,
                                                 kBytesPlot};

// Colours: one per peer (series of a peer share it, told apart by dash), one per stage.
inline constexpr std::array<const char*, 8> kPeerColours = {
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
inline constexpr std::array<const char*, 10> kStageColours = {
    "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
    "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#79706e"};
inline const char* peerColour(size_t i) {
    return kPeerColours[i % kPeerColours.size()];
}
// Line width of peer `i` of `peers`: the first peer's lines widest, so peers with the
// same values (every peer at quality 90) show as nested lines instead of the last one
// hiding the others; 3 px wider a peer (a clear 1.5 px edge each side), at most 14 px.
inline double peerLineWidth(size_t i, size_t peers) {
    if (peers < 2 || i + 1 >= peers) return 2.0;
    const double step = std::min(3.0, 12.0 / static_cast<double>(peers - 1));
    return 2.0 + step * static_cast<double>(peers - 1 - i);
}

struct PlotSeries {
    std::string name;  // the legend's text
    std::string colour;
    bool dashed = false;
    bool step = false;        // the value holds until the next point (quality, scale)
    bool right_axis = false;  // against LinePlot::y2
    std::vector<std::pair<double, double>> points;  // x, y
    double width = 2.0;                             // stroke width (peerLineWidth)
};

// A vertical grey line at `x` with `number`, in `colour`, in the lane above the plot (the
// page lists them). The line is grey so that inside the plot area only series use the
// peers' colours.
struct PlotMarker {
    double x = 0.0;
    int number = 0;
    std::string colour;
};

struct AxisSpec {
    std::string label;  // with its unit: "time (s)", "frame time (ms)"
    double min = 0.0;
    // NaN: the data's maximum plus 5 %, rounded up to a tick (a line at the maximum is
    // not drawn on the plot's border).
    double max = kNotMeasured;
    // x only: logarithmic, from the decade below the smallest positive value to the one
    // above the largest (latencies from 1 ms to 1 s on one axis); `min` is not used.
    bool log = false;
};

struct LinePlot {
    PlotId id = kFrameTimePlot;
    AxisSpec x, y, y2;  // y2 only if a series uses the right axis
    std::vector<PlotSeries> series;
    std::vector<PlotMarker> markers;
    std::vector<std::pair<double, std::string>> y_guides;  // dotted lines: y, label
};
std::string renderLinePlot(const LinePlot& plot);

// Horizontal bars, one per category (peer), segments stacked left to right (stages).
struct StackedBars {
    PlotId id = kBreakdownPlot;
    std::string value_label;                                    // "mean per frame (ms)"
    std::string unit = "ms";                                    // in segment tooltips
    std::vector<std::string> categories;                        // bar labels
    std::vector<std::pair<std::string, std::string>> segments;  // name, colour
    std::vector<std::vector<double>> values;  // [category][segment]; NaN drawn as nothing
    std::vector<std::string> notes;           // per bar, under it ("age p50 12.3 ms")
};
std::string renderStackedBars(const StackedBars& bars);

// "1, 2, 5 × 10^k" steps giving about `target` ticks over [lo, hi].
double niceStep(double lo, double hi, int target);
std::string tickLabel(double value, double step);
std::string escapeXml(const std::string& text);

}  // namespace lantern::telemetry
