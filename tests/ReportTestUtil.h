// A synthetic session for the report tests, with answers known by construction: one host
// file and two peer files (alpha, beta) as `lantern host` and `lantern join` write them.
//
// Host (its clock: 0 s = 1 000 000 µs): 100 frames, 2 views each (gpu_frame_ms 4,
// gpu_readback_ms 0.5, record_ms 0.5; sim_and_record_ms 1), streamed to conn 1 (alpha)
// and conn 2 (beta), written in *reverse* frame order so only the frame id can join them;
// conn 1's encode_ms is 1 + frame/100 (frame 42 → 1.42), every other stage constant
// (copy 0.25, queue wait 0.5, send 0.25). A quality change for conn 1 at 3 s (q70,
// scale 0.75, 30 fps), the tier at 0 s; drops: conn 1 encode/rate_cap count 7 + 3, conn 0
// receive/before_welcome count 2.
// alpha (clock 500 000 µs behind the host's, said by `net.offset_us`): frame i shown at
// 2 s + Σ intervals, every interval 10 ms except 100 ms before frame 51; frames 96..99
// partial, 98 and 99 never shown; input_to_photon_ms = i + 1; age 20 ms made of copy 0.25,
// encode 2, send 0.75, network 1, reassembly 0.5, decode 3 (present 12.5); 10 KiB each.
// Drops: reassemble/superseded 2 + 3, present/never_shown 2.
// beta (same clock as the host): 100 frames shown 20 ms apart from 2 s, i2p 30 ms; a
// `migration` record and a second `role` record at 2.5 s.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace report_test {

namespace fs = std::filesystem;

inline constexpr uint64_t kHostStart = 1'000'000;
inline constexpr uint64_t kAlphaBehind = 500'000;

inline std::string line(uint64_t t_us, const char* role, const char* peer, const char* kind,
                        const std::string& fields) {
    return "{\"t_us\":" + std::to_string(t_us) + ",\"role\":\"" + role + "\",\"peer\":\"" + peer +
           "\",\"kind\":\"" + kind + "\"" + (fields.empty() ? "" : "," + fields) + "}\n";
}

inline void writeHost(const fs::path& path) {
    std::ofstream out(path, std::ios::binary);
    const char* id = "00000000000000aa";
    out << line(kHostStart, "host", id, "role", "\"port\":0,\"max_peers\":2");
    out << line(kHostStart, "host", id, "tier", "\"tier\":\"raster\",\"reason\":\"only tier\"");
    out << line(kHostStart + 10, "host", id, "peer_joined",
                "\"conn\":1,\"player\":1,\"view\":0,\"name\":\"alpha\"");
    out << line(kHostStart + 20, "host", id, "peer_joined",
                "\"conn\":2,\"player\":2,\"view\":1,\"name\":\"beta\"");
    for (int f = 99; f >= 0; --f) {
        const uint64_t t = kHostStart + 1'900'000 + uint64_t(f) * 10'000;
        const std::string frame = "\"frame\":" + std::to_string(f);
        out << line(t, "host", id, "host_frame", frame + ",\"sim_and_record_ms\":1");
        for (int v = 0; v < 2; ++v)
            out << line(t, "host", id, "host_view_frame",
                        frame + ",\"view\":" + std::to_string(v) +
                            ",\"gpu_frame_ms\":4,\"gpu_readback_ms\":0.5,\"record_ms\":0.5");
        for (int conn = 1; conn <= 2; ++conn) {
            const double encode = conn == 1 ? 1.0 + f / 100.0 : 1.5;
            out << line(t, "host", id, "host_stream_frame",
                        frame + ",\"conn\":" + std::to_string(conn) +
                            ",\"bytes\":10240,\"quality\":90,\"scale\":1,\"copy_ms\":0.25,"
                            "\"queue_wait_ms\":0.5,\"encode_ms\":" +
                            std::to_string(encode) + ",\"send_ms\":0.25");
        }
    }
    out << line(kHostStart + 3'000'000, "host", id, "quality",
                "\"conn\":1,\"quality\":70,\"scale\":0.75,\"fps_cap\":30,\"reason\":\"loss\"");
    out << line(kHostStart + 3'100'000, "host", id, "drop",
                "\"stage\":\"encode\",\"reason\":\"rate_cap\",\"conn\":1,\"count\":7");
    out << line(kHostStart + 4'100'000, "host", id, "drop",
                "\"stage\":\"encode\",\"reason\":\"rate_cap\",\"conn\":1,\"count\":3");
    out << line(kHostStart + 4'200'000, "host", id, "drop",
                "\"stage\":\"receive\",\"reason\":\"before_welcome\",\"count\":2");
}

inline std::string peerFrame(int f, uint64_t presented, bool complete, double i2p) {
    const bool shown = presented != 0;
    return "\"frame\":" + std::to_string(f) + ",\"complete\":" + (complete ? "1" : "0") +
           ",\"shown\":" + (shown ? "1" : "0") +
           ",\"slices\":4,\"slice_count\":4,\"bytes\":10240,\"quality\":90,\"width\":320,"
           "\"height\":180,\"host_copy_ms\":0.25,\"host_encode_ms\":2,\"host_send_ms\":0.75,"
           "\"network_ms\":1,\"reassembly_ms\":0.5,\"decode_ms\":3,\"age_ms\":" +
           (shown ? "20" : "-1") +
           ",\"input_to_photon_ms\":" + (shown ? std::to_string(i2p) : "-1") +
           ",\"presented_us\":" + std::to_string(presented);
}

inline void writeAlpha(const fs::path& path) {
    std::ofstream out(path, std::ios::binary);
    const char* id = "00000000000000a1";
    const uint64_t base = kHostStart - kAlphaBehind;  // alpha's clock reads this at host 0 s
    out << line(base, "peer", id, "role", "\"name\":\"alpha\",\"host\":\"127.0.0.1\"");
    out << line(base + 20, "peer", id, "welcome", "\"player\":1,\"view\":0");
    out << line(
        base + 30, "peer", id, "net",
        "\"rtt_ms\":1,\"offset_us\":" + std::to_string(kAlphaBehind) + ",\"clock_samples\":3");
    uint64_t present = base + 2'000'000;
    for (int f = 0; f < 100; ++f) {
        if (f > 0) present += f == 51 ? 100'000 : 10'000;
        const bool shown = f < 98;
        out << line(present + 1000, "peer", id, "peer_frame",
                    peerFrame(f, shown ? present : 0, f < 96, f + 1));
    }
    out << line(base + 3'000'000, "peer", id, "drop",
                "\"stage\":\"reassemble\",\"reason\":\"superseded\",\"count\":2");
    out << line(base + 4'000'000, "peer", id, "drop",
                "\"stage\":\"reassemble\",\"reason\":\"superseded\",\"count\":3");
    out << line(base + 4'000'000, "peer", id, "drop",
                "\"stage\":\"present\",\"reason\":\"never_shown\",\"count\":2");
}

inline void writeBeta(const fs::path& path) {
    std::ofstream out(path, std::ios::binary);
    const char* id = "00000000000000b2";
    out << line(kHostStart, "peer", id, "role", "\"name\":\"beta\",\"host\":\"127.0.0.1\"");
    out << line(kHostStart + 25, "peer", id, "welcome", "\"player\":2,\"view\":1");
    for (int f = 0; f < 100; ++f) {
        const uint64_t present = kHostStart + 2'000'000 + uint64_t(f) * 20'000;
        out << line(present + 500, "peer", id, "peer_frame", peerFrame(f, present, true, 30));
    }
    out << line(kHostStart + 2'500'000, "peer", id, "migration",
                "\"from\":\"00000000000000aa\",\"to\":\"00000000000000b2\"");
    out << line(kHostStart + 2'500'001, "host", id, "role", "\"port\":7000");
}

struct Files {
    fs::path host, alpha, beta;
    std::vector<fs::path> all() const { return {host, alpha, beta}; }
};

inline Files writeSession(const fs::path& dir) {
    fs::create_directories(dir);
    Files f{dir / "telemetry-00000000000000aa-host.jsonl",
            dir / "telemetry-00000000000000a1-alpha.jsonl",
            dir / "telemetry-00000000000000b2-beta.jsonl"};
    writeHost(f.host);
    writeAlpha(f.alpha);
    writeBeta(f.beta);
    return f;
}

}  // namespace report_test
