// renderCsv(): one row per frame per peer. Columns named as PresentMon's CSV names them
// where the field means the same thing (README.md, "CSV"), ours after them. A value that
// was not measured is `NA`, as PresentMon writes it.
#include <cstdio>

#include "telemetry/ReportSession.h"

namespace lantern::telemetry {

namespace {

// RFC 4180: a field with a comma, quote or line break is quoted, quotes doubled.
std::string csvText(const std::string& text) {
    if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
    std::string out = "\"";
    for (const char c : text) {
        if (c == '"') out += '"';
        out += c;
    }
    return out + "\"";
}

std::string csvNumber(double v, const char* format = "%.3f") {
    if (!measured(v)) return "NA";
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, format, v);
    return buffer;
}

constexpr const char* kHeader =
    // PresentMon's names (console application's CSV, 1.x for TimeInSeconds and Dropped).
    "Application,TimeInSeconds,MsBetweenPresents,MsBetweenDisplayChange,DisplayedTime,"
    "Dropped,MsAllInputToPhotonLatency,MsCPUBusy,MsGPUTime,"
    // Ours.
    "Peer,PeerId,Conn,Frame,Complete,Slices,SliceCount,Bytes,Quality,Scale,Width,Height,"
    "MsStreamAge,MsFirstShown,MsSimRecord,MsGpuRender,MsReadback,MsQueueWait,MsEncode,MsSend,"
    "MsNetwork,MsReassembly,MsDecode,MsPresent\n";

std::string row(const PeerStream& peer, const JoinedFrame& f) {
    std::string out = "lantern";
    const auto add = [&](const std::string& field) { out += "," + field; };
    add(csvNumber(f.t_s, "%.6f"));
    add(csvNumber(f.ms_between_presents));
    add(csvNumber(f.ms_between_presents));  // one present per new frame: the same interval
    add(csvNumber(f.displayed_ms));
    add(f.from_peer ? (f.shown ? "0" : "1") : "NA");
    add(csvNumber(f.input_to_photon_ms));
    add(csvNumber(f.cpu_busy_ms));
    add(csvNumber(f.gpu_time_ms));
    add(csvText(peer.name));
    add(peer.peer_id.empty() ? "NA" : peer.peer_id);
    add(peer.conns.empty() ? "NA" : std::to_string(peer.conns.front()));
    add(std::to_string(f.frame));
    add(f.from_peer ? (f.complete ? "1" : "0") : "NA");
    add(f.from_peer ? std::to_string(f.slices) : "NA");
    add(f.from_peer ? std::to_string(f.slice_count) : "NA");
    add(csvNumber(f.bytes, "%.0f"));
    add(csvNumber(f.quality, "%.0f"));
    add(csvNumber(f.scale, "%.3f"));
    add(csvNumber(f.width, "%.0f"));
    add(csvNumber(f.height, "%.0f"));
    add(csvNumber(f.age_ms));
    add(csvNumber(f.first_shown_ms));
    for (const double v : f.stage_ms) add(csvNumber(v));
    return out + "\n";
}

}  // namespace

std::string renderCsv(const Session& session) {
    std::string out = kHeader;
    for (const PeerStream& peer : session.peers)
        for (const JoinedFrame& f : peer.frames) out += row(peer, f);
    return out;
}

}  // namespace lantern::telemetry
