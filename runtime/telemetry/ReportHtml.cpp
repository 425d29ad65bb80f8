// renderHtml(): one page with no external anything (scripts, fonts, styles), so it
// opens from a bug report attachment on a machine with no network.
#include <algorithm>
#include <cstdio>

#include "telemetry/Report.h"

namespace lantern::telemetry {

namespace {

constexpr int kWidth = 800;
constexpr int kHeight = 220;
constexpr int kMargin = 40;
constexpr size_t kMaxPoints = 800;  // more than the plot has pixels

std::string escape(const std::string& text) {
    std::string out;
    for (char c : text) {
        switch (c) {
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '&':
                out += "&amp;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

// Keeps the worst (largest) value of each bucket so that downsampling hides no spike.
std::vector<Sample> downsample(const std::vector<Sample>& samples) {
    if (samples.size() <= kMaxPoints) return samples;
    std::vector<Sample> out;
    const size_t per_bucket = (samples.size() + kMaxPoints - 1) / kMaxPoints;
    for (size_t i = 0; i < samples.size(); i += per_bucket) {
        const auto end =
            samples.begin() + static_cast<ptrdiff_t>(std::min(i + per_bucket, samples.size()));
        out.push_back(
            *std::max_element(samples.begin() + static_cast<ptrdiff_t>(i), end,
                              [](const Sample& a, const Sample& b) { return a.value < b.value; }));
    }
    return out;
}

std::string plot(const std::string& name, const std::vector<Sample>& samples, const FieldStats& s) {
    std::vector<Sample> points = downsample(samples);
    std::sort(points.begin(), points.end(),
              [](const Sample& a, const Sample& b) { return a.t_us < b.t_us; });
    const double t_max = std::max(1.0, static_cast<double>(points.back().t_us));
    const double y_max = std::max(1e-9, s.max * 1.05);
    auto x = [&](uint64_t t) {
        return kMargin + (kWidth - 2 * kMargin) * (static_cast<double>(t) / t_max);
    };
    auto y = [&](double v) { return kHeight - kMargin - (kHeight - 2 * kMargin) * (v / y_max); };
    std::string svg;
    char buffer[512];
    std::snprintf(
        buffer, sizeof(buffer),
        "<h3>%s</h3>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
        "viewBox=\"0 0 %d %d\"><title>%s</title>\n"
        "<rect x=\"0\" y=\"0\" width=\"%d\" height=\"%d\" fill=\"#fff\" stroke=\"#ccc\"/>\n",
        escape(name).c_str(), kWidth, kHeight, kWidth, kHeight, escape(name).c_str(), kWidth,
        kHeight);
    svg += buffer;
    svg += "<polyline fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"1\" points=\"";
    for (const Sample& p : points) {
        std::snprintf(buffer, sizeof(buffer), "%.1f,%.1f ", x(p.t_us), y(p.value));
        svg += buffer;
    }
    svg += "\"/>\n";
    const std::pair<const char*, double> lines[] = {{"p50", s.p50}, {"p99", s.p99}};
    for (const auto& [label, value] : lines) {
        std::snprintf(buffer, sizeof(buffer),
                      "<line x1=\"%d\" x2=\"%d\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#d62728\" "
                      "stroke-dasharray=\"4 3\"/><text x=\"%d\" y=\"%.1f\" font-size=\"10\" "
                      "font-family=\"sans-serif\" fill=\"#d62728\">%s %.3f</text>\n",
                      kMargin, kWidth - kMargin, y(value), y(value), kWidth - kMargin + 2,
                      y(value) + 3, label, value);
        svg += buffer;
    }
    std::snprintf(buffer, sizeof(buffer),
                  "<text x=\"%d\" y=\"%d\" font-size=\"10\" font-family=\"sans-serif\">%.3f</text>"
                  "<text x=\"%d\" y=\"%d\" font-size=\"10\" font-family=\"sans-serif\">0</text>"
                  "<text x=\"%d\" y=\"%d\" font-size=\"10\" font-family=\"sans-serif\" "
                  "text-anchor=\"end\">%.2f s</text>\n</svg>\n",
                  2, kMargin - 4, y_max, 2, kHeight - kMargin, kWidth - kMargin,
                  kHeight - kMargin + 14, t_max / 1e6);
    svg += buffer;
    return svg;
}

}  // namespace

std::string renderHtml(const Report& report) {
    std::string html =
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Lantern telemetry "
        "report</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:"
        "collapse}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}</style>"
        "</head><body>\n<h1>Lantern telemetry report</h1>\n";
    html += "<h2>Frame time and latency</h2>\n";
    for (const auto& [kind, fields] : report.series) {
        for (const auto& [field, samples] : fields) {
            if (!isFrameTimeLike(field) || samples.empty()) continue;
            html += plot(kind + "." + field, samples, fieldStats(samples, true));
        }
    }
    html += "<h2>Percentiles</h2>\n<pre>" + escape(formatTable(report)) + "</pre>\n";
    if (!report.skipped.empty()) {
        html += "<h2>Skipped lines</h2>\n<pre>";
        for (const std::string& s : report.skipped) html += escape(s) + "\n";
        html += "</pre>\n";
    }
    html += "</body></html>\n";
    return html;
}

}  // namespace lantern::telemetry
