#include "telemetry/ReportSession.h"

#include <algorithm>
#include <set>

namespace lantern::telemetry {

const std::array<const char*, kStageCount> kStageNames = {
    "host sim/record", "GPU render", "readback", "queue wait", "encode", "send",
    "network",         "reassembly", "decode",   "present"};

namespace {

// One host file, indexed for the joins.
struct HostIndex {
    const FileRecords* file = nullptr;
    std::map<std::pair<uint64_t, uint64_t>, const HostStreamRecord*> streams;  // conn, frame
    std::set<uint64_t> claimed;  // connections a peer file matched

    double seconds(uint64_t t_us) const {
        return (static_cast<double>(t_us) - static_cast<double>(file->first_t_us)) / 1e6;
    }
};

// Where a peer file's records go: its host (if any), connections and clock mapping.
struct PeerLink {
    HostIndex* host = nullptr;
    std::vector<uint64_t> conns;
    double zero_us = 0.0;  // subtract from (peer t + offset) for session µs
    double offset_us = 0.0;

    double seconds(uint64_t t_us) const {
        return (static_cast<double>(t_us) + offset_us - zero_us) / 1e6;
    }
};

double median(std::vector<double> v) {
    return v.empty() ? 0.0 : percentile(std::move(v), 50);
}

double sumMeasured(double a, double b) {
    if (!measured(a)) return b;
    if (!measured(b)) return a;
    return a + b;
}

double firstMeasured(double a, double b) {
    return measured(a) ? a : b;
}

// Connections of `host` whose seat is this peer; empty when none is.
std::vector<uint64_t> seatsOf(const HostIndex& host, const FileRecords& peer) {
    std::vector<uint64_t> conns;
    for (const SeatRecord& seat : host.file->seats) {
        const bool same_name = peer.name.empty() || seat.name == peer.name;
        const bool same_player = peer.player == 0 || seat.player == peer.player;
        if (same_name && same_player) conns.push_back(seat.conn);
    }
    return conns;
}

size_t sharedFrames(const HostIndex& host, const std::vector<uint64_t>& conns,
                    const FileRecords& peer) {
    size_t n = 0;
    for (const PeerFrameRecord& f : peer.peer_frames)
        for (const uint64_t conn : conns) n += host.streams.count({conn, f.frame});
    return n;
}

PeerLink linkPeer(std::vector<HostIndex>& hosts, const FileRecords& peer) {
    PeerLink link;
    size_t best = 0;
    for (HostIndex& host : hosts) {
        std::vector<uint64_t> conns = seatsOf(host, peer);
        if (conns.empty()) continue;
        const size_t shared = sharedFrames(host, conns, peer);
        if (link.host == nullptr || shared > best) {
            link.host = &host;
            link.conns = std::move(conns);
            best = shared;
        }
    }
    if (link.host != nullptr) {
        link.offset_us = median(peer.clock_offsets_us);
        link.zero_us = static_cast<double>(link.host->file->first_t_us);
        for (const uint64_t conn : link.conns) link.host->claimed.insert(conn);
    } else {
        link.zero_us = static_cast<double>(peer.first_t_us);
    }
    return link;
}

// Host-side stages of a frame, from its host_stream_frame and the frame's host records.
void hostStages(JoinedFrame& j, const HostIndex& host, const HostStreamRecord& s) {
    j.from_host = true;
    j.scale = s.scale;
    if (!measured(j.bytes)) j.bytes = s.bytes;
    if (!measured(j.quality)) j.quality = s.quality;
    if (!measured(j.width)) j.width = s.width, j.height = s.height;
    double readback_gpu = kNotMeasured;
    if (const auto it = host.file->host_frames.find(s.frame); it != host.file->host_frames.end()) {
        const HostFrameRecord& h = it->second;
        j.cpu_busy_ms = sumMeasured(h.sim_and_record_ms, h.record_ms);
        j.gpu_time_ms = h.gpu_frame_ms;
        if (h.views > 0) readback_gpu = h.gpu_readback_sum_ms / h.views;
        j.stage_ms[size_t(Stage::SimRecord)] = j.cpu_busy_ms;
        j.stage_ms[size_t(Stage::GpuRender)] =
            measured(h.gpu_frame_ms) ? h.gpu_frame_ms - (measured(readback_gpu) ? readback_gpu : 0)
                                     : kNotMeasured;
    }
    j.stage_ms[size_t(Stage::Readback)] = sumMeasured(readback_gpu, s.copy_ms);
    j.stage_ms[size_t(Stage::QueueWait)] = s.queue_wait_ms;
    j.stage_ms[size_t(Stage::Encode)] = s.encode_ms;
    j.stage_ms[size_t(Stage::Send)] = s.send_ms;
}

// Peer-side stages; the host's own figures, when joined, are kept for its stages.
void peerStages(JoinedFrame& j, const PeerFrameRecord& f) {
    auto& st = j.stage_ms;
    if (!j.from_host) {
        st[size_t(Stage::Readback)] = f.host_copy_ms;
        st[size_t(Stage::Encode)] = f.host_encode_ms;  // queue wait included
    }
    // The frame header's encode-done → send stamp: includes the hand-off to the sender,
    // which the host's own send_ms does not; it is what `age_ms` is made of.
    st[size_t(Stage::Send)] = firstMeasured(f.host_send_ms, st[size_t(Stage::Send)]);
    st[size_t(Stage::Network)] = f.network_ms;
    st[size_t(Stage::Reassembly)] = f.reassembly_ms;
    st[size_t(Stage::Decode)] = f.decode_ms;
    if (measured(f.age_ms)) {
        // decode_ms is CPU time summed over decode threads, partly under reassembly; where
        // the peer wrote decoded_ms (last slice in → decoded), the parts are a partition.
        const double decode = measured(f.decoded_ms) ? f.decoded_ms : f.decode_ms;
        double known = 0.0;
        for (const double v : {f.host_copy_ms, f.host_encode_ms, f.host_send_ms, f.network_ms,
                               f.reassembly_ms, decode})
            if (measured(v)) known += v;
        st[size_t(Stage::Present)] = std::max(0.0, f.age_ms - known);
    }
}

JoinedFrame joinPeerFrame(const PeerFrameRecord& f, const PeerLink& link) {
    JoinedFrame j;
    j.stage_ms.fill(kNotMeasured);
    j.frame = f.frame;
    j.from_peer = true;
    j.shown = f.shown;
    j.complete = f.complete;
    j.slices = f.slices;
    j.slice_count = f.slice_count;
    j.bytes = f.bytes;
    j.quality = f.quality;
    j.width = f.width;
    j.height = f.height;
    j.input_to_photon_ms = f.input_to_photon_ms;
    j.age_ms = f.age_ms;
    j.first_shown_ms = f.first_shown_ms;
    j.t_s = link.seconds(f.presented_us != 0 ? f.presented_us : f.t_us);
    if (link.host != nullptr) {
        for (const uint64_t conn : link.conns) {
            const auto it = link.host->streams.find({conn, f.frame});
            if (it == link.host->streams.end()) continue;
            hostStages(j, *link.host, *it->second);
            break;
        }
    }
    peerStages(j, f);
    return j;
}

// Frame time and time on screen, from consecutive shown frames.
void presentIntervals(std::vector<JoinedFrame>& frames) {
    std::sort(frames.begin(), frames.end(),
              [](const JoinedFrame& a, const JoinedFrame& b) { return a.t_s < b.t_s; });
    JoinedFrame* previous = nullptr;
    for (JoinedFrame& f : frames) {
        if (!f.shown) continue;
        if (previous != nullptr) {
            f.ms_between_presents = (f.t_s - previous->t_s) * 1000.0;
            previous->displayed_ms = f.ms_between_presents;
        }
        previous = &f;
    }
}

void addDrops(std::map<DropKey, uint64_t>& into, const DropRecord& d) {
    into[{d.stage, d.reason}] += d.count;
}

SessionEvent event(const ChangeRecord& c, double t_s, const std::string& who) {
    return {t_s, c.kind, who, c.text, c.quality, c.scale};
}

PeerStream peerStream(const FileRecords& file, const PeerLink& link) {
    PeerStream p;
    p.name = file.name.empty() ? file.peer_id : file.name;
    p.peer_id = file.peer_id;
    p.conns = link.conns;
    p.peer_file = file.path.string();
    if (link.host != nullptr) p.host_file = link.host->file->path.string();
    for (const PeerFrameRecord& f : file.peer_frames) p.frames.push_back(joinPeerFrame(f, link));
    presentIntervals(p.frames);
    for (const DropRecord& d : file.drops) addDrops(p.peer_drops, d);
    for (const ChangeRecord& c : file.changes)
        p.events.push_back(event(c, link.seconds(c.t_us), p.name));
    return p;
}

// A connection no peer file matched: what the host sent it.
PeerStream hostOnlyStream(const HostIndex& host, uint64_t conn) {
    PeerStream p;
    p.name = "conn " + std::to_string(conn);
    for (const SeatRecord& seat : host.file->seats)
        if (seat.conn == conn && !seat.name.empty()) p.name = seat.name + " (host side)";
    p.conns = {conn};
    p.host_file = host.file->path.string();
    for (const HostStreamRecord& s : host.file->host_streams) {
        if (s.conn != conn) continue;
        JoinedFrame j;
        j.stage_ms.fill(kNotMeasured);
        j.frame = s.frame;
        j.t_s = host.seconds(s.t_us);
        hostStages(j, host, s);
        p.frames.push_back(j);
    }
    presentIntervals(p.frames);
    return p;
}

// Host drops and changes go to the peer whose connection they name; the rest are the
// session's (a change without `conn`, such as a tier decision, concerns every peer).
void attachHostRecords(Session& session, const HostIndex& host) {
    for (const DropRecord& d : host.file->drops) {
        bool placed = false;
        for (PeerStream& p : session.peers) {
            if (p.host_file != host.file->path.string() || d.conn == 0) continue;
            if (std::find(p.conns.begin(), p.conns.end(), d.conn) == p.conns.end()) continue;
            addDrops(p.host_drops, d);
            placed = true;
        }
        if (!placed) addDrops(session.other_drops, d);
    }
    for (const ChangeRecord& c : host.file->changes) {
        const double t = host.seconds(c.t_us);
        bool placed = false;
        for (PeerStream& p : session.peers) {
            if (p.host_file != host.file->path.string()) continue;
            const bool mine = std::find(p.conns.begin(), p.conns.end(), c.conn) != p.conns.end();
            if (c.conn != 0 && !mine) continue;
            p.events.push_back(event(c, t, c.conn != 0 ? p.name : "host"));
            if (c.conn != 0) session.events.push_back(p.events.back());
            placed = true;
        }
        if (c.conn == 0 || !placed) session.events.push_back(event(c, t, "host"));
    }
}

}  // namespace

Session joinSession(const Report& report) {
    Session session;
    std::vector<HostIndex> hosts;
    for (const FileRecords& file : report.files) {
        if (!file.isHost()) continue;
        HostIndex h;
        h.file = &file;
        for (const HostStreamRecord& s : file.host_streams) h.streams[{s.conn, s.frame}] = &s;
        hosts.push_back(std::move(h));
    }
    for (const FileRecords& file : report.files) {
        if (!file.isPeer()) continue;
        const PeerLink link = linkPeer(hosts, file);
        session.peers.push_back(peerStream(file, link));
        for (const SessionEvent& e : session.peers.back().events) session.events.push_back(e);
    }
    for (HostIndex& host : hosts) {
        std::set<uint64_t> conns;
        for (const HostStreamRecord& s : host.file->host_streams) conns.insert(s.conn);
        for (const uint64_t conn : conns)
            if (!host.claimed.count(conn)) session.peers.push_back(hostOnlyStream(host, conn));
        attachHostRecords(session, host);
    }
    // By name, so that a peer keeps its colour and row from one report to the next.
    std::stable_sort(session.peers.begin(), session.peers.end(),
                     [](const PeerStream& a, const PeerStream& b) { return a.name < b.name; });
    const auto by_time = [](const SessionEvent& a, const SessionEvent& b) { return a.t_s < b.t_s; };
    std::stable_sort(session.events.begin(), session.events.end(), by_time);
    for (PeerStream& p : session.peers) {
        std::stable_sort(p.events.begin(), p.events.end(), by_time);
        for (const JoinedFrame& f : p.frames)
            session.duration_s = std::max(session.duration_s, f.t_s);
    }
    return session;
}

}  // namespace lantern::telemetry
