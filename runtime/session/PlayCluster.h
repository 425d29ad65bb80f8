// PlayCluster: N `lantern play` processes of one session, each with its own log and
// telemetry directory under one folder, and what their telemetry says: for `lantern bench
// --election` and the integration tests (loopback here; the namespace harness passes a
// command prefix such as {"ip", "netns", "exec", "ns1"} per process).
// Contract: owned and used by one thread; every process it started is killed (SIGKILL) by
// the destructor if still running. Times are the steady clock (CLOCK_MONOTONIC), the same
// clock the children stamp telemetry with, so records and spawn times compare directly.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/Result.h"
#include "session/ChildProcess.h"

namespace lantern::session {

struct PlayClusterDesc {
    std::filesystem::path dir;      // <dir>/<name>.log and <dir>/<name>/telemetry-*.jsonl
    std::filesystem::path program;  // empty: this program
    // Flags every process gets after `play`, e.g. {"--session", "s", "--discovery", "lo",
    // "--discovery-port", "47999", "--headless", "--bot", "--size", "320x180"}.
    std::vector<std::string> common;
};

struct PlayProcess {
    std::string name;
    std::vector<std::string> args;    // after `common`
    std::vector<std::string> prefix;  // e.g. ip netns exec ns1
    std::unique_ptr<ChildProcess> child;
    uint64_t started_us = 0;
};

class PlayCluster {
public:
    explicit PlayCluster(PlayClusterDesc desc) : m_desc(std::move(desc)) {}

    // Starts `play <common> --name NAME --telemetry-dir <dir>/<name> <args>`.
    Result<void> start(const std::string& name, const std::vector<std::string>& args,
                       const std::vector<std::string>& prefix = {});
    PlayProcess* find(const std::string& name);
    std::vector<PlayProcess>& processes() { return m_processes; }
    // The process's telemetry records (empty before it wrote any).
    std::vector<nlohmann::json> records(const std::string& name) const;
    // Its latest `role` record's `to` ("discovering", "electing", "host", "peer"), "" if none.
    std::string role(const std::string& name) const;
    // Its machine id (16 hex digits) from its first `role` record, "" if none yet.
    std::string machine(const std::string& name) const;
    // Names of the running processes whose latest role is host.
    std::vector<std::string> hosts() const;
    // Polls `done` every 100 ms for up to `seconds`; true once it held.
    static bool waitUntil(const std::function<bool()>& done, double seconds);
    // SIGINT to everyone still running, then waits (SIGKILL after `seconds`); exit codes.
    std::vector<int> stopAll(double seconds = 30.0);
    std::string logs() const;  // every log's tail, for a failure message

private:
    PlayClusterDesc m_desc;
    std::vector<PlayProcess> m_processes;
};

}  // namespace lantern::session
