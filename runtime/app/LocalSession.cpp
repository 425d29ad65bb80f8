#include "app/LocalSession.h"

#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "session/ChildProcess.h"
#include "telemetry/Jsonl.h"
#include "telemetry/Report.h"

namespace lantern::app {

namespace {

// The port from the host's "listening on ADDR:PORT" line; 0 if the log has none.
uint16_t portOf(const std::string& log) {
    std::istringstream in(log);
    for (std::string line; std::getline(in, line);) {
        const size_t at = line.find("listening on ");
        if (at == std::string::npos) continue;
        const size_t space = line.find(' ', at + 13);
        const std::string address = line.substr(at + 13, space - at - 13);
        const size_t colon = address.rfind(':');
        if (colon == std::string::npos) continue;
        const unsigned long port = std::strtoul(address.c_str() + colon + 1, nullptr, 10);
        if (port > 0 && port <= 65535) return uint16_t(port);
    }
    return 0;
}

void countDrop(std::map<std::string, uint64_t>& drops, const nlohmann::json& r) {
    drops[r.value("stage", "?") + "/" + r.value("reason", "?")] += r.value("count", 1ull);
}

void addNumbers(std::map<std::string, std::vector<double>>& fields, const nlohmann::json& r) {
    for (const auto& [key, value] : r.items())
        if (value.is_number()) fields[key].push_back(value.get<double>());
}

void readPeer(PeerSummary& p, const std::vector<nlohmann::json>& lines) {
    for (const auto& r : lines) {
        const std::string kind = r.value("kind", "");
        if (kind == "peer_frame" && r.value("shown", 0) == 1) {
            if (r.value("input_to_photon_ms", -1.0) >= 0)
                p.input_to_photon_ms.push_back(r["input_to_photon_ms"]);
            if (r.contains("age_ms")) p.age_ms.push_back(r["age_ms"]);
            p.bytes.push_back(r.value("bytes", 0.0));
            p.decode_ms.push_back(r.value("decode_ms", 0.0));
            addNumbers(p.shown_fields, r);
        } else if (kind == "drop") {
            countDrop(p.drops, r);
        } else if (kind == "peer_exit") {
            p.frames_shown = r.value("frames_shown", 0ull);
            p.frames_complete = r.value("frames_complete", 0ull);
            p.frames_partial = r.value("frames_partial", 0ull);
            p.frames_dropped = r.value("frames_dropped", 0ull);
            p.seconds = r.value("seconds", 0.0);
        }
    }
}

void readTelemetry(LocalSessionResult& result, const std::filesystem::path& dir) {
    for (const auto& path : telemetry::telemetryFilesIn(dir)) {
        const auto lines = telemetry::readRecords(path);
        if (lines.empty()) continue;
        if (lines.front().value("role", "") == "host") {
            result.host_telemetry = path;
            for (const auto& r : lines) {
                const std::string kind = r.value("kind", "");
                if (kind == "drop") countDrop(result.host_drops, r);
                if (kind == "host_stream_frame") {
                    result.host_bytes_per_frame.push_back(r.value("bytes", 0.0));
                    result.host_encode_ms.push_back(r.value("encode_ms", 0.0));
                    addNumbers(result.host_stream_fields, r);
                }
            }
            continue;
        }
        std::string name;
        for (const auto& r : lines)
            if (r.value("kind", "") == "role") name = r.value("name", "");
        for (PeerSummary& p : result.peers) {
            if (p.name == name) {
                p.telemetry = path;
                readPeer(p, lines);
            }
        }
    }
}

}  // namespace

Result<LocalSessionResult> runLocalSession(const LocalSessionDesc& d) {
    std::error_code ec;
    std::filesystem::create_directories(d.out_dir, ec);
    if (ec) return makeError(d.out_dir.string() + ": " + ec.message());
    LocalSessionResult result;
    const std::string dir = d.out_dir.string();
    session::SpawnDesc host;
    // The kernel picks a free port as the host binds it; the host's log says which.
    host.args = {"host",
                 "--headless",
                 "--bind",
                 "127.0.0.1",
                 "--port",
                 "0",
                 "--max-peers",
                 std::to_string(std::max(d.peers, 1u)),
                 "--telemetry-dir",
                 dir};
    if (d.max_kbps) host.args.insert(host.args.end(), {"--max-kbps", std::to_string(d.max_kbps)});
    host.args.insert(host.args.end(), d.host_args.begin(), d.host_args.end());
    result.host_log = host.log = d.out_dir / "host.log";
    auto host_child = session::ChildProcess::spawn(host);
    if (!host_child) return makeError(host_child.error());
    session::ChildProcess& h = **host_child;
    // Peers join once the host listens (loading the scene and building pipelines takes
    // seconds on a CPU device); a host that dies or never listens ends the session.
    if (!h.waitForLog("listening on", 120.0) || (result.port = portOf(h.log())) == 0) {
        result.host_exit_code = h.waitOrKill(0);
        return makeError("the host did not start listening; see " + result.host_log.string());
    }
    const std::string port = std::to_string(result.port);
    std::vector<std::unique_ptr<session::ChildProcess>> peers;
    const std::string size = std::to_string(d.width) + "x" + std::to_string(d.height);
    for (uint32_t i = 0; i < d.peers; ++i) {
        PeerSummary p;
        p.name = "bot" + std::to_string(i + 1);
        p.log = d.out_dir / (p.name + ".log");
        session::SpawnDesc join;
        join.args = {"join",
                     "127.0.0.1:" + port,
                     "--bot",
                     "--name",
                     p.name,
                     "--seed",
                     std::to_string(i + 1),
                     "--seconds",
                     std::to_string(int(d.seconds + 0.5)),
                     "--size",
                     size,
                     "--telemetry-dir",
                     dir};
        if (d.headless) join.args.push_back("--headless");
        join.log = p.log;
        auto c = session::ChildProcess::spawn(join);
        if (!c) {
            h.signal(SIGINT);
            h.waitOrKill(20.0);
            return makeError(c.error());
        }
        peers.push_back(std::move(*c));
        result.peers.push_back(std::move(p));
    }
    // A peer stops itself after --seconds; one that hangs is killed, and says so.
    for (size_t i = 0; i < peers.size(); ++i)
        result.peers[i].exit_code = peers[i]->waitOrKill(d.seconds + 30.0);
    h.signal(SIGINT);
    result.host_exit_code = h.waitOrKill(20.0);
    readTelemetry(result, d.out_dir);
    return result;
}

std::string formatSessionTable(const LocalSessionResult& r) {
    using telemetry::percentile;
    std::string out;
    char line[512];
    std::snprintf(line, sizeof line, "%-6s %7s %6s %9s %9s %9s %9s %9s %9s  %s\n", "peer", "frames",
                  "fps", "i2p p50", "i2p p95", "strm p50", "strm p95", "KB/frame", "partial",
                  "drops by reason");
    out += line;
    for (const PeerSummary& p : r.peers) {
        std::string drops;
        for (const auto& [reason, n] : p.drops) drops += reason + " " + std::to_string(n) + ", ";
        if (drops.empty())
            drops = "none";
        else
            drops.resize(drops.size() - 2);
        std::snprintf(
            line, sizeof line, "%-6s %7llu %6.1f %7.0fms %7.0fms %7.0fms %7.0fms %9.1f %9llu  %s\n",
            p.name.c_str(), (unsigned long long)p.frames_shown,
            p.seconds > 0 ? double(p.frames_shown) / p.seconds : 0.0,
            percentile(p.input_to_photon_ms, 50), percentile(p.input_to_photon_ms, 95),
            percentile(p.age_ms, 50), percentile(p.age_ms, 95), percentile(p.bytes, 50) / 1024.0,
            (unsigned long long)p.frames_partial, drops.c_str());
        out += line;
    }
    std::string host_drops;
    for (const auto& [reason, n] : r.host_drops)
        host_drops += reason + " " + std::to_string(n) + ", ";
    if (!host_drops.empty()) host_drops.resize(host_drops.size() - 2);
    out += "host drops: " + (host_drops.empty() ? std::string("none") : host_drops) + "\n";
    out +=
        "i2p = input-to-photon on the peer's clock; strm = streaming overhead, host readback → "
        "peer present\n";
    return out;
}

}  // namespace lantern::app
