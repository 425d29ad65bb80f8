#include "telemetry/ReportCollect.h"

#include <cstdio>
#include <nlohmann/json.hpp>

namespace lantern::telemetry {

namespace {

using nlohmann::json;

double number(const json& j, const char* key) {
    const auto it = j.find(key);
    return it != j.end() && it->is_number() ? it->get<double>() : kNotMeasured;
}

// Input-to-photon and age are written as -1 when there was nothing to measure.
double latency(const json& j, const char* key) {
    const double v = number(j, key);
    return measured(v) && v >= 0.0 ? v : kNotMeasured;
}

uint64_t whole(const json& j, const char* key, uint64_t otherwise = 0) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_number()) return otherwise;
    if (it->is_number_unsigned()) return it->get<uint64_t>();
    const double v = it->get<double>();
    return v >= 0.0 ? static_cast<uint64_t>(v) : otherwise;
}

std::string text(const json& j, const char* key, const std::string& otherwise = {}) {
    const auto it = j.find(key);
    return it != j.end() && it->is_string() ? it->get<std::string>() : otherwise;
}

PeerFrameRecord peerFrame(const json& j, uint64_t t_us) {
    PeerFrameRecord f;
    f.t_us = t_us;
    f.frame = whole(j, "frame");
    f.presented_us = whole(j, "presented_us");
    f.shown = whole(j, "shown") != 0 || f.presented_us != 0;
    f.slices = static_cast<uint32_t>(whole(j, "slices"));
    f.slice_count = static_cast<uint32_t>(whole(j, "slice_count"));
    // Files before decoded_ms wrote `complete`; it is every slice arrived.
    f.complete = j.contains("complete") ? whole(j, "complete") != 0
                                        : f.slice_count != 0 && f.slices == f.slice_count;
    f.bytes = number(j, "bytes");
    f.quality = number(j, "quality");
    f.width = number(j, "width");
    f.height = number(j, "height");
    f.host_copy_ms = number(j, "host_copy_ms");
    f.host_encode_ms = number(j, "host_encode_ms");
    f.host_send_ms = number(j, "host_send_ms");
    f.network_ms = number(j, "network_ms");
    f.reassembly_ms = number(j, "reassembly_ms");
    f.decode_ms = number(j, "decode_ms");
    f.decoded_ms = latency(j, "decoded_ms");
    f.age_ms = latency(j, "age_ms");
    f.first_shown_ms = latency(j, "first_shown_ms");
    f.input_to_photon_ms = latency(j, "input_to_photon_ms");
    return f;
}

HostStreamRecord hostStream(const json& j, uint64_t t_us) {
    HostStreamRecord s;
    s.t_us = t_us;
    s.frame = whole(j, "frame");
    s.conn = whole(j, "conn");
    s.bytes = number(j, "bytes");
    s.quality = number(j, "quality");
    s.scale = number(j, "scale");
    s.width = number(j, "width");
    s.height = number(j, "height");
    s.slices = number(j, "slices");
    s.copy_ms = number(j, "copy_ms");
    s.queue_wait_ms = number(j, "queue_wait_ms");
    s.encode_ms = number(j, "encode_ms");
    s.send_ms = number(j, "send_ms");
    return s;
}

void hostView(HostFrameRecord& f, const json& j) {
    f.views += 1;
    if (const double g = number(j, "gpu_frame_ms"); measured(g)) f.gpu_frame_ms = g;
    if (const double r = number(j, "record_ms"); measured(r)) f.record_ms = r;
    if (const double rb = number(j, "gpu_readback_ms"); measured(rb)) f.gpu_readback_sum_ms += rb;
}

// "key=value, ..." of the fields a reader has not seen elsewhere in the row.
std::string describeFields(const json& j) {
    std::string out;
    for (const auto& [key, value] : j.items()) {
        if (key == "t_us" || key == "role" || key == "peer" || key == "kind" || key == "conn")
            continue;
        std::string v;
        if (value.is_string()) {
            v = value.get<std::string>();
        } else if (value.is_number()) {
            char buffer[32];
            std::snprintf(buffer, sizeof buffer, "%g", value.get<double>());
            v = buffer;
        } else {
            continue;
        }
        if (!out.empty()) out += ", ";
        out += key + "=" + v;
    }
    return out;
}

std::string describeQuality(const ChangeRecord& c, const json& j) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "q%.0f, scale %.2f, %.0f fps cap", c.quality, c.scale,
                  c.fps_cap);
    std::string out = buffer;
    if (const std::string reason = text(j, "reason"); !reason.empty()) out += " (" + reason + ")";
    return out;
}

ChangeRecord change(const json& j, const std::string& kind, uint64_t t_us) {
    ChangeRecord c;
    c.t_us = t_us;
    c.kind = kind;
    c.conn = whole(j, "conn");
    c.quality = number(j, "quality");
    c.scale = number(j, "scale");
    c.fps_cap = number(j, "fps_cap");
    if (kind == "quality") {
        c.text = describeQuality(c, j);
    } else if (kind == "tier") {
        c.text = "tier " + text(j, "tier", "?");
        // Since the host decides again during play: the scale it draws at, for which views.
        if (const std::string work = text(j, "workload"); !work.empty()) {
            char scale[32];
            std::snprintf(scale, sizeof scale, " at scale %.3g", number(j, "policy_scale"));
            c.text += scale + std::string(" for ") + work;
        }
        if (const std::string reason = text(j, "reason"); !reason.empty())
            c.text += " (" + reason + ")";
    } else if (kind == "role") {
        c.text = "role " + text(j, "role", "?");
        if (const std::string more = describeFields(j); !more.empty()) c.text += ": " + more;
    } else {
        c.text = describeFields(j);
    }
    return c;
}

void collectDrop(FileRecords& file, const json& j, uint64_t t_us) {
    DropRecord d;
    d.t_us = t_us;
    d.stage = text(j, "stage", "?");
    d.reason = text(j, "reason", "?");
    d.conn = whole(j, "conn");
    d.count = whole(j, "count", 1);
    file.drops.push_back(std::move(d));
}

// The first `role` record names the file; a later one is a role change (migration).
void collectRole(FileRecords& file, const json& j, uint64_t t_us) {
    if (file.seen_role_record) {
        file.changes.push_back(change(j, "role", t_us));
        return;
    }
    file.seen_role_record = true;
    if (const std::string name = text(j, "name"); !name.empty()) file.name = name;
}

}  // namespace

void collectRecord(FileRecords& file, const json& j) {
    const std::string kind = j["kind"].get<std::string>();
    const uint64_t t_us = j["t_us"].get<uint64_t>();
    if (file.first_t_us == UINT64_MAX) {
        file.first_role = text(j, "role");
        file.peer_id = text(j, "peer");
    }
    file.first_t_us = std::min(file.first_t_us, t_us);
    if (kind == "peer_frame") {
        file.peer_frames.push_back(peerFrame(j, t_us));
    } else if (kind == "host_stream_frame") {
        file.host_streams.push_back(hostStream(j, t_us));
    } else if (kind == "host_frame") {
        file.host_frames[whole(j, "frame")].sim_and_record_ms = number(j, "sim_and_record_ms");
    } else if (kind == "host_view_frame") {
        hostView(file.host_frames[whole(j, "frame")], j);
    } else if (kind == "drop") {
        collectDrop(file, j, t_us);
    } else if (kind == "quality" || kind == "tier" || kind == "migration") {
        file.changes.push_back(change(j, kind, t_us));
    } else if (kind == "role") {
        collectRole(file, j, t_us);
    } else if (kind == "peer_joined") {
        file.seats.push_back({whole(j, "conn"), whole(j, "player"), text(j, "name")});
    } else if (kind == "welcome") {
        file.player = whole(j, "player");
    } else if (kind == "net" && text(j, "role") == "peer" && whole(j, "clock_samples") > 0) {
        if (const double offset = number(j, "offset_us"); measured(offset))
            file.clock_offsets_us.push_back(offset);
    }
}

}  // namespace lantern::telemetry
