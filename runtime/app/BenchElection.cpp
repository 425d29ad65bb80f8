// `lantern bench --election [--json] [--runs N] [--peers N] [--size WxH] [--out DIR]
// [--netns LAB]`: on loopback (`--discovery lo`, a discovery port of its own) or, with
// --netns, process i in namespace LAB-n<i> of a lab made by `tools/netns-lab.sh up N LAB`
// (`--discovery lab0`, the default ports: beacons stay on the lab's bridge), N `lantern play`
// processes with overridden scores, per run: start → first frame shown on every peer (discovery
// window included), then the host is killed (SIGKILL) → the next frame shown on every survivor,
// with the migration's parts from the survivors' `migration` records (detect, elect,
// restore, first frame). Medians over the runs.
#include <signal.h>

#include <unistd.h>
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/Args.h"
#include "app/Commands.h"
#include "session/ChildProcess.h"
#include "session/PlayCluster.h"
#include "telemetry/TelemetrySink.h"

namespace lantern::app {

namespace {

using nlohmann::json;

struct ElectionOptions {
    uint32_t runs = 5;
    uint32_t peers = 3;
    Size size{320, 180};
    std::filesystem::path out;
    std::string netns;  // empty: loopback; else the lab whose nodes are LAB-n0, LAB-n1, ...
    bool json = false;
};

std::string nodeNamespace(const ElectionOptions& o, uint32_t i) {
    return o.netns + "-n" + std::to_string(i);
}

double median(std::vector<double> v) {
    if (v.empty()) return -1.0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The first record of `kind` (with `phase`, if given) at or after `after_us`; null if none.
json firstRecord(const std::vector<json>& records, const std::string& kind, uint64_t after_us,
                 const std::string& phase = {}) {
    for (const auto& r : records) {
        if (r.value("kind", "") != kind || r.value("t_us", uint64_t(0)) < after_us) continue;
        if (!phase.empty() && r.value("phase", "") != phase) continue;
        return r;
    }
    return nullptr;
}

double msSince(uint64_t from_us, const json& r) {
    if (r.is_null()) return -1.0;
    const uint64_t t = r.value("t_us", uint64_t(0));
    return t > from_us ? double(t - from_us) / 1000.0 : 0.0;
}

struct RunResult {
    bool ok = false;
    std::string error;
    double start_ms = -1.0;  // the last peer's first frame after its start
    double gap_ms = -1.0;    // kill → the last survivor's next frame
    double detect_ms = -1.0, elect_ms = -1.0, restore_ms = -1.0;
    json detail;
};

std::vector<json> recordsOf(session::PlayCluster& c, const std::string& name) {
    return c.records(name);
}

RunResult runOnce(const ElectionOptions& o, uint32_t index) {
    RunResult r;
    const auto dir = o.out / ("run-" + std::to_string(index + 1));
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    std::filesystem::create_directories(dir, ec);
    session::PlayClusterDesc d;
    d.dir = dir;
    d.common = {"--session", "bench-" + std::to_string(getpid()) + "-" + std::to_string(index)};
    if (o.netns.empty())
        d.common.insert(d.common.end(), {"--discovery", "lo", "--discovery-port",
                                         std::to_string(session::pickFreeUdpPort())});
    else  // each namespace has its own ports: the defaults
        d.common.insert(d.common.end(), {"--discovery", "lab0"});
    d.common.insert(
        d.common.end(),
        {"--headless", "--bot", "--size",
         std::to_string(o.size.width) + "x" + std::to_string(o.size.height), "--seconds", "120"});
    session::PlayCluster c(d);
    std::vector<std::string> names;
    for (uint32_t i = 0; i < o.peers; ++i) {
        const std::string name = "p" + std::to_string(i + 1);
        names.push_back(name);
        const std::string score = std::to_string(100 * (o.peers - i));
        std::vector<std::string> a = {"--score-override", score, "--seed", std::to_string(i + 1)};
        std::vector<std::string> prefix;
        if (o.netns.empty())
            a.insert(a.end(), {"--port", std::to_string(session::pickFreeUdpPort())});
        else
            prefix = {"ip", "netns", "exec", nodeNamespace(o, i)};
        auto s = c.start(name, a, prefix);
        if (!s) {
            r.error = s.error();
            return r;
        }
    }
    auto shown = [&](const std::string& n) {
        return !firstRecord(recordsOf(c, n), "first_frame", 0).is_null();
    };
    if (!session::PlayCluster::waitUntil(
            [&] { return std::all_of(names.begin(), names.end(), shown); }, 90.0)) {
        r.error = "not every peer showed a frame within 90 s; see " + dir.string();
        c.stopAll();
        return r;
    }
    for (const auto& p : c.processes()) {
        const double ms =
            msSince(p.started_us, firstRecord(recordsOf(c, p.name), "first_frame", 0));
        r.detail["start_ms"][p.name] = ms;
        r.start_ms = std::max(r.start_ms, ms);
    }
    // The standby has its tokens and a warm host before the host goes.
    session::PlayCluster::waitUntil(
        [&] { return !firstRecord(recordsOf(c, names[1]), "warm_host_ready", 0).is_null(); }, 60.0);
    sleep(2);
    session::PlayProcess* host = c.find(names[0]);
    const uint64_t kill_us = telemetry::steadyMicros();
    host->child->signal(SIGKILL);
    host->child->wait(5.0);
    auto resumed = [&](const std::string& n) {
        return !firstRecord(recordsOf(c, n), "migration", kill_us, "first_frame").is_null();
    };
    const bool all = session::PlayCluster::waitUntil(
        [&] { return std::all_of(names.begin() + 1, names.end(), resumed); }, 60.0);
    for (size_t i = 1; i < names.size(); ++i) {
        const auto recs = recordsOf(c, names[i]);
        const double gap = msSince(kill_us, firstRecord(recs, "migration", kill_us, "first_frame"));
        const double detect = msSince(kill_us, firstRecord(recs, "migration", kill_us, "detect"));
        const json elect = firstRecord(recs, "migration", kill_us, "elect");
        const json restore = firstRecord(recs, "migration", kill_us, "restore");
        r.detail["gap_ms"][names[i]] = gap;
        r.detail["detect_ms"][names[i]] = detect;
        r.gap_ms = std::max(r.gap_ms, gap);
        r.detect_ms = std::max(r.detect_ms, detect);
        if (!elect.is_null())
            r.elect_ms = std::max(r.elect_ms, elect.value("since_detect_ms", -1.0));
        if (!restore.is_null()) {
            r.restore_ms = restore.value("since_detect_ms", -1.0);
            r.detail["new_host"] = names[i];
        }
    }
    c.stopAll();
    r.ok = all;
    if (!all)
        r.error = "not every survivor showed a frame within 60 s of the kill; see " + dir.string();
    return r;
}

}  // namespace

int benchElectionCommand(const ElectionBenchLine& line, bool as_json) {
    ElectionOptions o;
    o.json = as_json;
    o.runs = line.runs;
    o.peers = line.peers;
    if (line.size) {
        auto parsed = parseSize(*line.size, "--size");
        if (!parsed) {
            std::fprintf(stderr, "lantern bench: %s\n", parsed.error().c_str());
            return 2;
        }
        o.size = *parsed;
    }
    const std::time_t t = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&t));
    o.out = !line.out.empty() ? line.out : std::string("lantern-runs/bench-election-") + stamp;
    o.netns = line.netns;
    for (uint32_t i = 0; !o.netns.empty() && i < o.peers; ++i) {
        std::error_code ec;
        if (!std::filesystem::exists("/run/netns/" + nodeNamespace(o, i), ec)) {
            std::fprintf(stderr,
                         "lantern bench: --netns %s: no namespace %s for peer %u (make the lab "
                         "with `tools/netns-lab.sh up %u %s`)\n",
                         o.netns.c_str(), nodeNamespace(o, i).c_str(), i + 1, o.peers,
                         o.netns.c_str());
            return 2;
        }
    }
    std::vector<double> start, gap, detect, elect, restore;
    json runs_json = json::array();
    int failures = 0;
    for (uint32_t i = 0; i < o.runs; ++i) {
        const RunResult r = runOnce(o, i);
        if (!o.json)
            std::printf(
                "run %u: start %.0f ms, migration gap %.0f ms (detect %.0f, elect +%.0f, "
                "restore +%.0f)%s%s\n",
                i + 1, r.start_ms, r.gap_ms, r.detect_ms, r.elect_ms, r.restore_ms,
                r.ok ? "" : " FAILED: ", r.error.c_str());
        runs_json.push_back({{"ok", r.ok},
                             {"error", r.error},
                             {"start_ms", r.start_ms},
                             {"gap_ms", r.gap_ms},
                             {"detect_ms", r.detect_ms},
                             {"elect_after_detect_ms", r.elect_ms},
                             {"restore_after_detect_ms", r.restore_ms},
                             {"detail", r.detail}});
        if (!r.ok) {
            ++failures;
            continue;
        }
        start.push_back(r.start_ms);
        gap.push_back(r.gap_ms);
        detect.push_back(r.detect_ms);
        elect.push_back(r.elect_ms);
        restore.push_back(r.restore_ms);
    }
    const json out = {{"schema", "lantern.bench.election/1"},
                      {"network", o.netns.empty() ? std::string("loopback (--discovery lo)")
                                                  : "namespaces " + o.netns +
                                                        "-n* on a bridge (--discovery lab0)"},
                      {"peers", o.peers},
                      {"view", std::to_string(o.size.width) + "x" + std::to_string(o.size.height)},
                      {"runs", runs_json},
                      {"median",
                       {{"start_to_first_frame_every_peer_ms", median(start)},
                        {"migration_gap_ms", median(gap)},
                        {"detect_ms", median(detect)},
                        {"elect_after_detect_ms", median(elect)},
                        {"restore_after_detect_ms", median(restore)}}},
                      {"goals_ms", {{"start", 3000}, {"migration_gap", 3000}}},
                      {"out", o.out.string()}};
    if (o.json)
        std::cout << out.dump(2) << "\n";
    else
        std::printf(
            "median over %zu runs: start → first frame on every peer %.0f ms, migration "
            "gap %.0f ms (detect %.0f, elect +%.0f, restore +%.0f); runs in %s\n",
            gap.size(), median(start), median(gap), median(detect), median(elect), median(restore),
            o.out.c_str());
    return failures == 0 ? 0 : 1;
}

}  // namespace lantern::app
