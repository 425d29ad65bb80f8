// summarize() and formatSummary(): a joined session → the numbers per peer, as text.
#include <algorithm>
#include <cstdio>
#include <numeric>

#include "telemetry/ReportSession.h"

namespace lantern::telemetry {

Stats stats(std::vector<double> values) {
    std::erase_if(values, [](double v) { return !measured(v); });
    Stats s;
    s.n = values.size();
    if (values.empty()) return s;
    std::sort(values.begin(), values.end());
    s.p50 = percentile(values, 50);
    s.p95 = percentile(values, 95);
    s.p99 = percentile(values, 99);
    s.max = values.back();
    s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(s.n);
    return s;
}

namespace {

template <class Field>
std::vector<double> column(const PeerStream& peer, Field field, bool shown_only) {
    std::vector<double> out;
    out.reserve(peer.frames.size());
    for (const JoinedFrame& f : peer.frames)
        if (!shown_only || f.shown) out.push_back(field(f));
    return out;
}

}  // namespace

PeerReport summarize(const PeerStream& peer) {
    PeerReport r;
    r.name = peer.name;
    double first = kNotMeasured, last = kNotMeasured;
    for (const JoinedFrame& f : peer.frames) {
        r.frames += 1;
        if (!f.from_peer) continue;
        r.complete += f.complete ? 1 : 0;
        r.partial += f.complete ? 0 : 1;
        if (!f.shown) {
            r.never_shown += 1;
            continue;
        }
        r.shown += 1;
        if (!measured(first)) first = f.t_s;
        last = f.t_s;
    }
    if (r.shown >= 2) r.seconds = last - first;
    std::vector<double> frame_times = column(
        peer, [](const JoinedFrame& f) { return f.ms_between_presents; }, true);
    r.frame_time_ms = stats(frame_times);
    if (r.frame_time_ms.n > 0 && r.frame_time_ms.mean > 0) {
        r.fps = 1000.0 / r.frame_time_ms.mean;
        std::erase_if(frame_times, [](double v) { return !measured(v); });
        r.low_1pct_fps = 1000.0 / lowOnePercent(std::move(frame_times));
    }
    r.input_to_photon_ms = stats(column(
        peer, [](const JoinedFrame& f) { return f.input_to_photon_ms; }, true));
    r.age_ms = stats(column(
        peer, [](const JoinedFrame& f) { return f.age_ms; }, true));
    r.bytes = stats(column(
        peer, [](const JoinedFrame& f) { return f.bytes; }, false));
    // Stages of the frames a person saw; from the host side only, of every frame sent.
    const bool shown_only = r.shown > 0;
    for (size_t s = 0; s < kStageCount; ++s)
        r.stages[s] = stats(column(
            peer, [s](const JoinedFrame& f) { return f.stage_ms[s]; }, shown_only));
    for (const auto* drops : {&peer.peer_drops, &peer.host_drops})
        for (const auto& [key, n] : *drops) r.drops += n;
    return r;
}

namespace {

std::string fixed(double v, const char* format = "%.1f") {
    if (!measured(v)) return "-";
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, format, v);
    return buffer;
}

std::string overviewTable(const std::vector<PeerReport>& reports) {
    std::string out;
    char line[320];
    std::snprintf(line, sizeof line,
                  "%-18s %6s %6s %6s %5s %6s %6s | %7s %7s %7s | %7s %7s %7s | %8s %6s\n", "peer",
                  "frames", "shown", "compl", "part", "fps", "1%low", "i2p p50", "p95", "p99",
                  "age p50", "p95", "p99", "KB/frame", "drops");
    out += line;
    for (const PeerReport& r : reports) {
        std::snprintf(
            line, sizeof line,
            "%-18.18s %6llu %6llu %6llu %5llu %6s %6s | %7s %7s %7s | %7s %7s %7s | "
            "%8s %6llu\n",
            r.name.c_str(), (unsigned long long)r.frames, (unsigned long long)r.shown,
            (unsigned long long)r.complete, (unsigned long long)r.partial, fixed(r.fps).c_str(),
            fixed(r.low_1pct_fps).c_str(), fixed(r.input_to_photon_ms.p50).c_str(),
            fixed(r.input_to_photon_ms.p95).c_str(), fixed(r.input_to_photon_ms.p99).c_str(),
            fixed(r.age_ms.p50).c_str(), fixed(r.age_ms.p95).c_str(), fixed(r.age_ms.p99).c_str(),
            fixed(r.bytes.mean / 1024.0).c_str(), (unsigned long long)r.drops);
        out += line;
    }
    out +=
        "latencies in ms: i2p = input-to-photon (input sent → the present that showed a frame "
        "applying it), age = streaming (host readback done → present of its last slice)\n";
    return out;
}

std::string statsRow(const char* label, const Stats& s) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-18s %7zu %8s %8s %8s %8s\n", label, s.n,
                  fixed(s.p50, "%.2f").c_str(), fixed(s.p95, "%.2f").c_str(),
                  fixed(s.p99, "%.2f").c_str(), fixed(s.mean, "%.2f").c_str());
    return line;
}

std::string dropsLine(const PeerStream& peer) {
    std::string out;
    for (const auto& [side, drops] :
         {std::pair{"peer", &peer.peer_drops}, std::pair{"host", &peer.host_drops}}) {
        for (const auto& [key, n] : *drops) {
            out += out.empty() ? "" : ", ";
            out += std::string(side) + " " + key.first + "/" + key.second + " " + std::to_string(n);
        }
    }
    return "  drops: " + (out.empty() ? std::string("none") : out) + "\n";
}

std::string changesLine(const PeerStream& peer) {
    constexpr size_t kShown = 8;
    if (peer.events.empty()) return "  changes: none\n";
    std::string out = "  changes (" + std::to_string(peer.events.size()) + "):";
    for (size_t i = 0; i < peer.events.size() && i < kShown; ++i) {
        const SessionEvent& e = peer.events[i];
        out += "\n    " + fixed(e.t_s, "%7.2f") + " s  " + e.kind + ": " + e.text;
    }
    if (peer.events.size() > kShown)
        out += "\n    ... " + std::to_string(peer.events.size() - kShown) +
               " more (all in the HTML page and the CSV's Quality/Scale columns)";
    return out + "\n";
}

std::string peerDetail(const PeerStream& peer, const PeerReport& r) {
    std::string out = r.name;
    if (!peer.peer_id.empty()) out += " (peer " + peer.peer_id;
    if (!peer.conns.empty()) {
        out += peer.peer_id.empty() ? " (" : ", ";
        out += "host conn";
        for (const uint64_t c : peer.conns) out += " " + std::to_string(c);
    }
    if (!peer.peer_id.empty() || !peer.conns.empty()) out += ")";
    out += ": " + std::to_string(r.frames) + " frames";
    if (r.seconds > 0) out += " over " + fixed(r.seconds) + " s";
    out += "\n  shown " + std::to_string(r.shown) + ", complete " + std::to_string(r.complete) +
           ", partial " + std::to_string(r.partial) + ", never shown " +
           std::to_string(r.never_shown) + "; " + fixed(r.fps) + " fps, 1% low " +
           fixed(r.low_1pct_fps) + " fps\n";
    char head[160];
    std::snprintf(head, sizeof head, "  %-18s %7s %8s %8s %8s %8s\n", "ms", "n", "p50", "p95",
                  "p99", "mean");
    out += head;
    out += statsRow("frame time", r.frame_time_ms);
    out += statsRow("input-to-photon", r.input_to_photon_ms);
    out += statsRow("streaming (age)", r.age_ms);
    for (size_t s = 0; s < kStageCount; ++s) out += statsRow(kStageNames[s], r.stages[s]);
    out += "  bytes/frame: p50 " + fixed(r.bytes.p50 / 1024.0) + " KB, mean " +
           fixed(r.bytes.mean / 1024.0) + " KB\n";
    return out + dropsLine(peer) + changesLine(peer);
}

}  // namespace

std::string formatSummary(const Session& session) {
    std::vector<PeerReport> reports;
    for (const PeerStream& p : session.peers) reports.push_back(summarize(p));
    std::string out = overviewTable(reports);
    for (size_t i = 0; i < reports.size(); ++i)
        out += "\n" + peerDetail(session.peers[i], reports[i]);
    if (!session.other_drops.empty()) {
        out += "\nhost drops tied to no peer shown:";
        for (const auto& [key, n] : session.other_drops)
            out += " " + key.first + "/" + key.second + " " + std::to_string(n);
        out += "\n";
    }
    return out;
}

}  // namespace lantern::telemetry
