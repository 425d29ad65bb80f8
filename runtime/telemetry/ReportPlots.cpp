#include "telemetry/ReportPlots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace lantern::telemetry {

namespace {

constexpr double kWidth = 1200;
constexpr double kLeft = 84;       // y tick labels and the rotated y axis title
constexpr double kRight = 30;      // without a right axis
constexpr double kRightAxis = 84;  // with one
constexpr double kLane = 26;       // change markers' numbers, above the plot area
constexpr double kPlotHeight = 280;
constexpr double kBelowAxis = 46;  // x tick labels and the x axis title
constexpr double kLegendRow = 20;
constexpr double kCharWidth = 7.3;                // 12 px DejaVu Sans, a little wide to be safe
constexpr const char* kMarkerColour = "#777777";  // change lines; their numbers: who's colour
constexpr const char* kFont = "font-family=\"DejaVu Sans, Verdana, sans-serif\"";

std::string format(const char* pattern, auto... args) {
    char buffer[512];
    std::snprintf(buffer, sizeof buffer, pattern, args...);
    return buffer;
}

std::string text(double x, double y, const std::string& body, const char* anchor = "start",
                 int size = 12, const char* colour = "#222") {
    return format(
               "<text x=\"%.1f\" y=\"%.1f\" font-size=\"%d\" %s fill=\"%s\" "
               "text-anchor=\"%s\">",
               x, y, size, kFont, colour, anchor) +
           escapeXml(body) + "</text>\n";
}

struct Range {
    double lo = 0, hi = 1, step = 1;
    bool log = false;  // ticks at 1, 2, 5 × 10^k; lo and hi are powers of ten
};

// The axis from `spec` and the data's extent; the top is rounded up to a whole tick.
Range axisRange(const AxisSpec& spec, double data_min, double data_max) {
    Range r;
    if (spec.log) {
        r.log = true;
        const double top = measured(spec.max) ? spec.max : data_max;
        const double bottom = measured(data_min) && data_min > 0 ? data_min : 1.0;
        r.lo = std::pow(10.0, std::floor(std::log10(std::max(bottom, 1e-3))));
        r.hi = std::pow(10.0, std::ceil(std::log10(measured(top) && top > r.lo ? top : r.lo)));
        if (r.hi <= r.lo) r.hi = r.lo * 10;
        return r;
    }
    r.lo = spec.min;
    const double top = measured(spec.max) ? spec.max : data_max;
    r.hi = measured(top) && top > r.lo ? top : r.lo + 1.0;
    if (!measured(spec.max)) r.hi = r.lo + (r.hi - r.lo) * 1.05;  // headroom above the data
    r.step = niceStep(r.lo, r.hi, 6);
    if (!measured(spec.max)) r.hi = r.lo + std::ceil((r.hi - r.lo) / r.step - 1e-9) * r.step;
    return r;
}

std::vector<double> ticks(const Range& r) {
    std::vector<double> out;
    if (r.log) {
        for (double decade = r.lo; decade < r.hi * 1.0001; decade *= 10)
            for (const double m : {1.0, 2.0, 5.0})
                if (decade * m <= r.hi * 1.0001) out.push_back(decade * m);
        return out;
    }
    for (double v = r.lo; v <= r.hi + r.step * 1e-6; v += r.step) out.push_back(v);
    return out;
}

std::string label(const Range& r, double v) {
    return r.log ? format("%g", v) : tickLabel(v, r.step);
}

struct Frame {
    double left = kLeft, top = kLane, width = 0, height = kPlotHeight;
    Range x, y, y2;
    double px(double v) const {
        if (!x.log) return left + width * (v - x.lo) / (x.hi - x.lo);
        const double l = std::log10(std::clamp(v, x.lo, x.hi));
        return left + width * (l - std::log10(x.lo)) / (std::log10(x.hi) - std::log10(x.lo));
    }
    double py(double v, const Range& r) const {
        return top + height - height * (v - r.lo) / (r.hi - r.lo);
    }
    double bottom() const { return top + height; }
    double right() const { return left + width; }
};

std::string xAxis(const Frame& f, const std::string& title) {
    std::string out;
    const std::vector<double> at = ticks(f.x);
    for (size_t i = 0; i < at.size(); ++i) {
        const double x = f.px(at[i]);
        out +=
            format("<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#e2e2e2\"/>\n",
                   x, x, f.top, f.bottom());
        // A label that would run past the SVG's right edge ends at its tick instead.
        const std::string tick = label(f.x, at[i]);
        const bool overflows = x + kCharWidth * static_cast<double>(tick.size()) / 2 > kWidth - 2;
        out += text(x, f.bottom() + 16, tick, overflows ? "end" : "middle");
    }
    return out + text(f.left + f.width / 2, f.bottom() + 36, title, "middle", 13);
}

std::string yAxis(const Frame& f, const Range& r, const std::string& label, bool right) {
    std::string out;
    for (double v = r.lo; v <= r.hi + r.step * 1e-6; v += r.step) {
        const double y = f.py(v, r);
        if (!right)
            out += format(
                "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" "
                "stroke=\"#e2e2e2\"/>\n",
                f.left, f.right(), y, y);
        out += right ? text(f.right() + 6, y + 4, tickLabel(v, r.step), "start")
                     : text(f.left - 6, y + 4, tickLabel(v, r.step), "end");
    }
    const double x = right ? f.right() + kRightAxis - 14 : 18;
    const double y = f.top + f.height / 2;
    return out +
           format(
               "<text x=\"%.1f\" y=\"%.1f\" font-size=\"13\" %s fill=\"#222\" "
               "text-anchor=\"middle\" transform=\"rotate(-90 %.1f %.1f)\">",
               x, y, kFont, x, y) +
           escapeXml(label) + "</text>\n";
}

// At most two points (the smallest and largest y) per pixel column, in x order, so a
// 10^5-frame soak draws quickly and no spike disappears.
std::vector<std::pair<double, double>> thin(const std::vector<std::pair<double, double>>& points,
                                            const Frame& f) {
    if (points.size() <= 2 * static_cast<size_t>(f.width)) return points;
    std::vector<std::pair<double, double>> out;
    size_t i = 0;
    while (i < points.size()) {
        const long column = std::lround(f.px(points[i].first));
        size_t lo = i, hi = i, j = i;
        for (; j < points.size() && std::lround(f.px(points[j].first)) == column; ++j) {
            if (points[j].second < points[lo].second) lo = j;
            if (points[j].second > points[hi].second) hi = j;
        }
        out.push_back(points[std::min(lo, hi)]);
        if (lo != hi) out.push_back(points[std::max(lo, hi)]);
        i = j;
    }
    return out;
}

// The series as one path; returns the points it had to draw on the top edge.
size_t drawSeries(std::string& out, const PlotSeries& s, const Frame& f) {
    const Range& r = s.right_axis ? f.y2 : f.y;
    size_t clipped = 0;
    std::string d;
    double held = kNotMeasured, held_x = 0;  // a step's value, drawn when it changes
    for (const auto& [x, value] : s.step ? s.points : thin(s.points, f)) {
        if (!measured(x) || !measured(value)) continue;
        double v = value;
        if (v > r.hi) v = r.hi, ++clipped;
        v = std::max(v, r.lo);
        const double px = f.px(std::clamp(x, f.x.lo, f.x.hi)), py = f.py(v, r);
        held_x = px;
        if (d.empty())
            d = format("M%.1f %.1f", px, py);
        else if (!s.step)
            d += format(" L%.1f %.1f", px, py);
        else if (py != held)
            d += format(" H%.1f V%.1f", px, py);
        held = py;
    }
    if (s.step && !d.empty()) d += format(" H%.1f", held_x);  // held to the last point
    if (d.empty()) return 0;
    out += "<path fill=\"none\" stroke=\"" + s.colour + "\" stroke-width=\"" +
           format("%.1f", s.width) + "\" " + (s.dashed ? "stroke-dasharray=\"7 4\" " : "") +
           "stroke-linejoin=\"round\" d=\"" + d + "\"/>\n";
    return clipped;
}

std::string drawMarkers(const std::vector<PlotMarker>& markers, const Frame& f) {
    std::string out;
    double last_label = -1e9;
    for (const PlotMarker& m : markers) {
        if (!measured(m.x) || m.x < f.x.lo || m.x > f.x.hi) continue;
        const double x = f.px(m.x);
        out += format(
            "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
            "stroke-width=\"1\" stroke-dasharray=\"3 3\"/>\n",
            x, x, f.top - 6, f.bottom(), kMarkerColour);
        // Numbers closer than they are wide would overlap: the line is drawn, the number
        // is in the page's list.
        const std::string label = std::to_string(m.number);
        if (x - last_label < kCharWidth * (label.size() + 1)) continue;
        out += text(std::clamp(x, f.left + 8, f.right() - 8), f.top - 10, label, "middle", 11,
                    m.colour.c_str());
        last_label = x;
    }
    return out;
}

struct LegendItem {
    std::string name, colour;
    bool dashed = false, box = false;
    double width = 2.0;  // a line's, as the series draws it
};

// Rows of swatch + name, wrapped to the width; returns the SVG and sets `height`.
std::string legend(const std::vector<LegendItem>& items, double top, double& height) {
    std::string out;
    double x = kLeft, y = top + 14;
    for (const LegendItem& item : items) {
        const double w = 34 + kCharWidth * static_cast<double>(item.name.size()) + 18;
        if (x + w > kWidth - 10 && x > kLeft) x = kLeft, y += kLegendRow;
        if (item.box)
            out += format("<rect x=\"%.1f\" y=\"%.1f\" width=\"24\" height=\"10\" fill=\"%s\"/>\n",
                          x, y - 9, item.colour.c_str());
        else
            out += format(
                "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
                "stroke-width=\"%.1f\"%s/>\n",
                x, x + 24, y - 4, y - 4, item.colour.c_str(), std::min(item.width, 8.0),
                item.dashed ? " stroke-dasharray=\"7 4\"" : "");
        out += text(x + 30, y, item.name);
        x += w;
    }
    height = items.empty() ? 0 : y - top + 8;
    return out;
}

std::string svgOpen(const PlotId& id, double height) {
    return format(
        "<svg id=\"%s\" xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" "
        "height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\">\n"
        "<rect x=\"0\" y=\"0\" width=\"%.0f\" height=\"%.0f\" fill=\"#ffffff\"/>\n",
        id.id, kWidth, height, kWidth, height, kWidth, height);
}

// The data's extent on one axis (x, or y of the left or right axis); NaN when empty.
// `positive_min` is for a log axis: the smallest value above 0.
double extent(const LinePlot& plot, bool right, bool x, bool positive_min) {
    double m = kNotMeasured;
    for (const PlotSeries& s : plot.series) {
        if (!x && s.right_axis != right) continue;
        for (const auto& [px, py] : s.points) {
            const double v = x ? px : py;
            if (!measured(v) || (positive_min && v <= 0)) continue;
            m = !measured(m) ? v : positive_min ? std::min(m, v) : std::max(m, v);
        }
    }
    return m;
}

}  // namespace

double niceStep(double lo, double hi, int target) {
    const double raw = std::max(hi - lo, 1e-9) / std::max(target, 1);
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    const double n = raw / magnitude;
    return magnitude * (n < 1.5 ? 1 : n < 3 ? 2 : n < 7 ? 5 : 10);
}

std::string tickLabel(double value, double step) {
    const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
    if (std::fabs(value) < step * 1e-6) value = 0;  // no "-0"
    return format("%.*f", std::clamp(decimals, 0, 6), value);
}

std::string escapeXml(const std::string& s) {
    std::string out;
    for (const char c : s) {
        if (c == '<')
            out += "&lt;";
        else if (c == '>')
            out += "&gt;";
        else if (c == '&')
            out += "&amp;";
        else if (c == '"')
            out += "&quot;";
        else
            out += c;
    }
    return out;
}

std::string renderLinePlot(const LinePlot& plot) {
    const bool has_y2 = std::any_of(plot.series.begin(), plot.series.end(),
                                    [](const PlotSeries& s) { return s.right_axis; });
    Frame f;
    f.width = kWidth - kLeft - (has_y2 ? kRightAxis : kRight);
    f.x = axisRange(plot.x, extent(plot, false, true, true), extent(plot, false, true, false));
    f.y = axisRange(plot.y, kNotMeasured, extent(plot, false, false, false));
    f.y2 = axisRange(plot.y2, kNotMeasured, extent(plot, true, false, false));
    std::string body = format(
        "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
        "fill=\"%s\"/>\n",
        f.left, f.top, f.width, f.height, plot.id.background);
    body += xAxis(f, plot.x.label) + yAxis(f, f.y, plot.y.label, false);
    if (has_y2) body += yAxis(f, f.y2, plot.y2.label, true);
    for (const auto& [y, label] : plot.y_guides) {
        const double py = f.py(y, f.y);
        body += format(
            "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#888\" "
            "stroke-dasharray=\"1 3\"/>\n",
            f.left, f.right(), py, py);
        // A guide within a label's height under another one (p95 under p99) puts its
        // label under its line.
        const bool crowded = std::any_of(plot.y_guides.begin(), plot.y_guides.end(), [&](auto& g) {
            const double other = f.py(g.first, f.y);
            return other < py && py - other < 14;
        });
        const double ty = crowded ? py + 12 : py - 3;
        body += text(f.right() - 4, ty, label, "end", 11, "#555");
    }
    body += drawMarkers(plot.markers, f);
    size_t clipped = 0;
    std::vector<LegendItem> items;
    for (const PlotSeries& s : plot.series) {
        clipped += drawSeries(body, s, f);
        items.push_back({s.name, s.colour, s.dashed, false, s.width});
    }
    if (!plot.markers.empty())
        items.push_back(
            {"change (numbered in its peer's colour, listed below)", kMarkerColour, true});
    body += format(
        "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" "
        "stroke=\"#999\"/>\n",
        f.left, f.top, f.width, f.height);
    double legend_height = 0;
    body += legend(items, f.bottom() + kBelowAxis, legend_height);
    double height = f.bottom() + kBelowAxis + legend_height + 6;
    if (clipped > 0) {
        body += text(kLeft, height + 8,
                     format("%zu point%s above %s drawn on the top edge", clipped,
                            clipped == 1 ? "" : "s", tickLabel(f.y.hi, f.y.step).c_str()),
                     "start", 11, "#555");
        height += 18;
    }
    return svgOpen(plot.id, height) + body + "</svg>\n";
}

std::string renderStackedBars(const StackedBars& bars) {
    constexpr double kBar = 26, kGap = 34, kTop = 12;
    size_t longest = 8;
    for (const std::string& c : bars.categories) longest = std::max(longest, c.size());
    Frame f;
    f.left = std::max(kLeft, 20 + kCharWidth * static_cast<double>(longest));
    f.top = kTop;
    f.width = kWidth - f.left - 40;
    f.height = static_cast<double>(bars.categories.size()) * (kBar + kGap) + 8;
    double widest = 0;
    for (const auto& row : bars.values) {
        double sum = 0;
        for (const double v : row) sum += measured(v) ? v : 0;
        widest = std::max(widest, sum);
    }
    f.x = axisRange({bars.value_label, 0, kNotMeasured}, kNotMeasured, widest);
    std::string body = format(
        "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
        "fill=\"%s\"/>\n",
        f.left, f.top, f.width, f.height, bars.id.background);
    body += xAxis(f, bars.value_label);
    for (size_t c = 0; c < bars.categories.size(); ++c) {
        const double y = f.top + 8 + static_cast<double>(c) * (kBar + kGap);
        body += text(f.left - 8, y + kBar / 2 + 4, bars.categories[c], "end");
        double at = 0;
        for (size_t s = 0; s < bars.segments.size() && s < bars.values[c].size(); ++s) {
            const double v = bars.values[c][s];
            if (!measured(v) || v <= 0) continue;
            // The segment's name and value as a tooltip.
            body +=
                format(
                    "<rect x=\"%.2f\" y=\"%.1f\" width=\"%.2f\" height=\"%.1f\" "
                    "fill=\"%s\"><title>",
                    f.px(at), y, f.px(at + v) - f.px(at), kBar, bars.segments[s].second.c_str()) +
                escapeXml(bars.categories[c] + ": " + bars.segments[s].first + " " +
                          format("%.2f ", v) + bars.unit) +
                "</title></rect>\n";
            at += v;
        }
        if (c < bars.notes.size())
            body += text(f.left + 2, y + kBar + 15, bars.notes[c], "start", 11);
    }
    body += format(
        "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" "
        "stroke=\"#999\"/>\n",
        f.left, f.top, f.width, f.height);
    std::vector<LegendItem> items;
    for (const auto& [name, colour] : bars.segments) items.push_back({name, colour, false, true});
    double legend_height = 0;
    body += legend(items, f.bottom() + kBelowAxis, legend_height);
    return svgOpen(bars.id, f.bottom() + kBelowAxis + legend_height + 6) + body + "</svg>\n";
}

}  // namespace lantern::telemetry
