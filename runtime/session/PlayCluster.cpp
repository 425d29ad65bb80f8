#include "session/PlayCluster.h"

#include <signal.h>

#include <chrono>
#include <thread>

#include "telemetry/Jsonl.h"
#include "telemetry/TelemetrySink.h"

namespace lantern::session {

Result<void> PlayCluster::start(const std::string& name, const std::vector<std::string>& args,
                                const std::vector<std::string>& prefix) {
    std::error_code ec;
    const auto tdir = m_desc.dir / name;
    std::filesystem::create_directories(tdir, ec);
    if (ec) return makeError(tdir.string() + ": " + ec.message());
    SpawnDesc d;
    d.program = m_desc.program;
    d.prefix = prefix;
    d.log = m_desc.dir / (name + ".log");
    d.args = {"play"};
    d.args.insert(d.args.end(), m_desc.common.begin(), m_desc.common.end());
    d.args.insert(d.args.end(), {"--name", name, "--telemetry-dir", tdir.string()});
    d.args.insert(d.args.end(), args.begin(), args.end());
    PlayProcess p;
    p.name = name;
    p.args = args;
    p.prefix = prefix;
    p.started_us = telemetry::steadyMicros();
    auto child = ChildProcess::spawn(d);
    if (!child) return makeError(child.error());
    p.child = std::move(child.value());
    m_processes.push_back(std::move(p));
    return {};
}

PlayProcess* PlayCluster::find(const std::string& name) {
    for (auto& p : m_processes)
        if (p.name == name) return &p;
    return nullptr;
}

std::vector<nlohmann::json> PlayCluster::records(const std::string& name) const {
    const auto files = telemetry::telemetryFilesIn(m_desc.dir / name);
    return files.empty() ? std::vector<nlohmann::json>{} : telemetry::readRecords(files.front());
}

std::string PlayCluster::role(const std::string& name) const {
    std::string to;
    for (const auto& r : records(name))
        if (r.value("kind", "") == "role") to = r.value("to", "");
    return to;
}

std::string PlayCluster::machine(const std::string& name) const {
    for (const auto& r : records(name))
        if (r.value("kind", "") == "role") return r.value("machine", "");
    return {};
}

std::vector<std::string> PlayCluster::hosts() const {
    std::vector<std::string> out;
    for (const auto& p : m_processes)
        if (p.child && !p.child->exited() && role(p.name) == "host") out.push_back(p.name);
    return out;
}

bool PlayCluster::waitUntil(const std::function<bool()>& done, double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (true) {
        if (done()) return true;
        if (std::chrono::steady_clock::now() >= until) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
}

std::vector<int> PlayCluster::stopAll(double seconds) {
    for (auto& p : m_processes)
        if (p.child && p.child->wait(0) < 0) p.child->signal(SIGINT);
    std::vector<int> codes;
    for (auto& p : m_processes) codes.push_back(p.child ? p.child->waitOrKill(seconds) : -1);
    return codes;
}

std::string PlayCluster::logs() const {
    std::string out;
    for (const auto& p : m_processes) {
        if (!p.child) continue;
        std::string log = p.child->log();
        if (log.size() > 3000) log = "..." + log.substr(log.size() - 3000);
        out += "---- " + p.name + " ----\n" + log + "\n";
    }
    return out;
}

}  // namespace lantern::session
