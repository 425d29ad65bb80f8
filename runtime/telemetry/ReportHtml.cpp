// renderSessionHtml(): one page with no external anything (scripts, fonts, styles,
// images), so it opens from a bug report attachment on a machine with no network. The
// plots come first (ReportCharts), then the tables they summarise.
#include <cstdio>

#include "telemetry/ReportCharts.h"

namespace lantern::telemetry {

namespace {

constexpr size_t kMaxEventRows = 1000;

constexpr const char* kStyle =
    "body{font-family:'DejaVu Sans',Verdana,sans-serif;margin:24px;color:#222;max-width:1240px}"
    "h1{font-size:22px}h2{font-size:17px;margin:28px 0 6px}p.why{margin:2px 0 8px;color:#555;"
    "font-size:13px}table{border-collapse:collapse;font-size:13px;margin:6px 0}"
    "td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}th{background:#f3f3f3}"
    "td.l,th.l{text-align:left;white-space:nowrap}svg{display:block}"
    "span.sw{display:inline-block;width:12px;height:12px;margin-right:6px;vertical-align:-1px}"
    "pre{font-size:12px;background:#fafafa;border:1px solid #ddd;padding:8px;overflow:auto}";

std::string fixed(double v, const char* format = "%.1f") {
    if (!measured(v)) return "-";
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, format, v);
    return buffer;
}

std::string cell(const std::string& text, bool left = false) {
    return std::string(left ? "<td class=\"l\">" : "<td>") + escapeXml(text) + "</td>";
}

std::string swatch(const std::string& colour) {
    return "<span class=\"sw\" style=\"background:" + colour + "\"></span>";
}

std::string overview(const Session& session) {
    std::string out =
        "<table><tr><th class=\"l\">peer</th><th>frames</th><th>shown</th><th>complete</th>"
        "<th>partial</th><th>never shown</th><th>fps</th><th>1 % low fps</th>"
        "<th>input-to-photon p50 / p95 / p99 (ms)</th><th>streaming age p50 / p95 / p99 (ms)"
        "</th><th>KB/frame</th><th>drops</th></tr>\n";
    for (size_t i = 0; i < session.peers.size(); ++i) {
        const PeerReport r = summarize(session.peers[i]);
        const auto triple = [](const Stats& s) {
            return fixed(s.p50) + " / " + fixed(s.p95) + " / " + fixed(s.p99);
        };
        out += "<tr><td class=\"l\">" + swatch(peerColour(i)) + escapeXml(r.name) + "</td>" +
               cell(std::to_string(r.frames)) + cell(std::to_string(r.shown)) +
               cell(std::to_string(r.complete)) + cell(std::to_string(r.partial)) +
               cell(std::to_string(r.never_shown)) + cell(fixed(r.fps)) +
               cell(fixed(r.low_1pct_fps)) + cell(triple(r.input_to_photon_ms)) +
               cell(triple(r.age_ms)) + cell(fixed(r.bytes.mean / 1024.0)) +
               cell(std::to_string(r.drops)) + "</tr>\n";
    }
    return out + "</table>\n";
}

std::string stageTable(const Session& session) {
    std::string out = "<table><tr><th class=\"l\">ms</th>";
    for (const PeerStream& p : session.peers)
        out += "<th>" + escapeXml(p.name) + "<br>p50 / p95 / p99 / mean</th>";
    out += "</tr>\n";
    std::vector<PeerReport> reports;
    for (const PeerStream& p : session.peers) reports.push_back(summarize(p));
    const auto row = [&](const std::string& label, auto pick) {
        std::string r = "<tr>" + cell(label, true);
        for (const PeerReport& rep : reports) {
            const Stats& s = pick(rep);
            r += cell(fixed(s.p50, "%.2f") + " / " + fixed(s.p95, "%.2f") + " / " +
                      fixed(s.p99, "%.2f") + " / " + fixed(s.mean, "%.2f"));
        }
        return r + "</tr>\n";
    };
    out += row("frame time", [](const PeerReport& r) -> const Stats& { return r.frame_time_ms; });
    out += row("input-to-photon",
               [](const PeerReport& r) -> const Stats& { return r.input_to_photon_ms; });
    out += row("streaming (age)", [](const PeerReport& r) -> const Stats& { return r.age_ms; });
    for (size_t s = 0; s < kStageCount; ++s)
        out +=
            row(kStageNames[s], [s](const PeerReport& r) -> const Stats& { return r.stages[s]; });
    return out + "</table>\n";
}

std::string dropTable(const Session& session) {
    std::string rows;
    const auto add = [&](const std::string& who, const char* side,
                         const std::map<DropKey, uint64_t>& drops) {
        for (const auto& [key, n] : drops)
            rows += "<tr>" + cell(who, true) + cell(side, true) + cell(key.first, true) +
                    cell(key.second, true) + cell(std::to_string(n)) + "</tr>\n";
    };
    for (const PeerStream& p : session.peers) {
        add(p.name, "peer", p.peer_drops);
        add(p.name, "host", p.host_drops);
    }
    add("(no peer shown)", "host", session.other_drops);
    if (rows.empty()) return "<p>No drops recorded.</p>\n";
    return "<table><tr><th class=\"l\">peer</th><th class=\"l\">side</th><th class=\"l\">stage"
           "</th><th class=\"l\">reason</th><th>drops (Σ count)</th></tr>\n" +
           rows + "</table>\n";
}

std::string eventTable(const Session& session) {
    if (session.events.empty()) return "<p>No quality, scale, tier or role changes recorded.</p>\n";
    std::string out =
        "<table><tr><th>#</th><th>time (s)</th><th class=\"l\">who</th><th class=\"l\">kind"
        "</th><th class=\"l\">change</th></tr>\n";
    for (size_t i = 0; i < session.events.size() && i < kMaxEventRows; ++i) {
        const SessionEvent& e = session.events[i];
        out += "<tr>" + cell(std::to_string(i + 1)) + cell(fixed(e.t_s, "%.2f")) +
               "<td class=\"l\">" + swatch(whoColour(session, e.who)) + escapeXml(e.who) + "</td>" +
               cell(e.kind, true) + cell(e.text, true) + "</tr>\n";
    }
    out += "</table>\n";
    if (session.events.size() > kMaxEventRows)
        out += "<p>... and " + std::to_string(session.events.size() - kMaxEventRows) +
               " more (the CSV has every frame's quality and scale).</p>\n";
    return out;
}

std::string files(const Report& report, const Session& session) {
    std::string out = "<p class=\"why\">";
    for (const FileRecords& f : report.files)
        out += escapeXml(f.path.filename().string()) + " (" +
               escapeXml(f.isHost()   ? "host"
                         : f.isPeer() ? "peer " + f.name
                                      : f.first_role) +
               ")<br>";
    return out + fixed(session.duration_s) + " s of frames; " + std::to_string(report.lines) +
           " lines read, " + std::to_string(report.skipped.size()) + " skipped.</p>\n";
}

std::string section(const char* title, const char* why, const std::string& body) {
    return std::string("<h2>") + title + "</h2>\n<p class=\"why\">" + why + "</p>\n" + body;
}

std::string plots(const Session& session) {
    return section("Frame time per peer",
                   "Time between consecutive frames shown on each peer; numbered dashes are "
                   "the changes listed below.",
                   frameTimeChart(session)) +
           section("Input-to-photon latency over time",
                   "Input sent on the peer → the present that showed the first frame applying "
                   "it (the peer's own clock: no clock offset involved).",
                   inputToPhotonChart(session)) +
           section("Streaming latency (age) over time",
                   "Host readback done → the present on the peer that showed the frame's last "
                   "slice: what streaming adds to a locally rendered frame.",
                   ageChart(session)) +
           section("Latency breakdown by stage",
                   "Mean of each stage over shown frames, stacked in the order pixels travel. "
                   "\"present\" is what is left of the streaming age after decode.",
                   breakdownChart(session)) +
           section("Latency percentiles",
                   "Share of frames at or below a latency (a CDF; logarithmic latency axis, so "
                   "milliseconds and seconds both show): read p50/p95/p99 where a curve crosses "
                   "the dotted lines.",
                   percentileChart(session)) +
           section("Quality and scale",
                   "JPEG quality of each frame (left axis) and the host's resolution scale "
                   "(right axis, dashed); numbered dashes are controller, tier and role "
                   "changes.",
                   qualityChart(session)) +
           section("Frame size", "Bytes of each frame's slices.", bytesChart(session));
}

}  // namespace

std::string renderSessionHtml(const Report& report, const Session& session) {
    std::string html =
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Lantern "
        "telemetry report</title>\n<style>";
    html += kStyle;
    html += "</style></head><body>\n<h1>Lantern telemetry report</h1>\n";
    html += files(report, session);
    html += "<h2>Summary per peer</h2>\n" + overview(session);
    html += plots(session);
    html += section("Changes",
                    "Quality, scale and frame-rate decisions of the host's controller, "
                    "tier decisions and role changes, numbered as on the time axes.",
                    eventTable(session));
    html += section("Stages per peer", "Milliseconds; \"-\" where no record measured it.",
                    stageTable(session));
    html += section("Drops", "By side, stage and reason; a drop record counts `count` drops.",
                    dropTable(session));
    html += "<h2>Summary as text</h2>\n<pre>" + escapeXml(formatSummary(session)) + "</pre>\n";
    html += "<details><summary>Every numeric field of every record kind</summary>\n<pre>" +
            escapeXml(formatTable(report)) + "</pre></details>\n";
    if (!report.skipped.empty()) {
        html += "<h2>Skipped lines</h2>\n<pre>";
        for (const std::string& s : report.skipped) html += escapeXml(s) + "\n";
        html += "</pre>\n";
    }
    return html + "</body></html>\n";
}

std::string renderHtml(const Report& report) {
    return renderSessionHtml(report, joinSession(report));
}

}  // namespace lantern::telemetry
