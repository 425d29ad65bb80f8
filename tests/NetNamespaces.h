// NetLab: a private LAN of network namespaces for the tests (issue 9 "Tests", issue 12
// "Faults and soak"). N node namespaces, each with one veth (`lab0`, 10.213.X.(i+1)/24,
// broadcast 10.213.X.255) into a bridge that lives in a namespace of its own, so nothing
// touches the machine's interfaces and nothing can leave: no namespace has a route out.
// X is the first /24 of 10.213/16 that no address or route of the machine overlaps.
// Faults on a node's link: loss by an nftables rule (`numgen random mod 100 < N drop`, in
// table `inet lantern_fault` of that node's namespace), a rate cap by a tc tbf qdisc on
// its `lab0` (egress), and delay by tools/udp-relay (started by the caller inside a node).
//
// Contract: test thread only (runIn() starts its own thread). Names are
// `lnt<pid>x<k>-br` and `lnt<pid>x<k>-n<i>`: the destructor deletes its namespaces (their
// veths and the bridge go with them), and removeStale() deletes those of processes that
// no longer exist (a crashed earlier run). Every external command (ip, nft, tc) runs with
// a time bound and its output is kept for the error message. Needs root and iproute2 (+
// nftables for loss); netnsProbe() says why not, and netnsSkipOrFail() turns that into a
// loud skip (ctest shows "Skipped") or, with LANTERN_REQUIRE_NETNS=1 (CI here), a failure.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/Result.h"

namespace lantern::test {

inline constexpr const char* kNetLabPrefix = "lnt";
inline constexpr const char* kNetLabIface = "lab0";
inline constexpr const char* kSkipMarker = "LANTERN-SKIP";  // ctest SKIP_REGULAR_EXPRESSION

struct CommandOutput {
    int code = -1;       // exit code; 128+n for signal n; -1: could not start or timed out
    std::string output;  // stdout and stderr together (the first 64 KiB)
};

// Runs argv[0] (searched in PATH) with these arguments, at most `seconds`, stdin from
// /dev/null or `input`; a command still running then is killed.
CommandOutput runCommand(const std::vector<std::string>& argv, double seconds = 20.0,
                         const std::string& input = {});

struct NetnsProbe {
    bool ok = false;
    std::string reason;  // why not, in words (empty when ok)
};
// Whether this process may make namespaces with veths and a bridge, and has nft and tc.
// Tried once per process (creates and deletes one namespace).
const NetnsProbe& netnsProbe();
// For a test that needs namespaces: true when they are there. Otherwise prints
// "LANTERN-SKIP: <what>: <reason>" (ctest reports Skipped) and returns false, or FAILs the
// test when LANTERN_REQUIRE_NETNS=1.
bool netnsSkipOrFail(const std::string& what);

enum class LinkDirection : uint8_t { In, Out, Both };

class NetLab {
public:
    static Result<std::unique_ptr<NetLab>> create(uint32_t nodes);
    ~NetLab();
    NetLab(const NetLab&) = delete;
    NetLab& operator=(const NetLab&) = delete;

    uint32_t nodes() const { return uint32_t(m_nodes.size()); }
    const std::string& ns(uint32_t node) const { return m_nodes.at(node); }
    const std::string& bridgeNs() const { return m_bridge; }
    std::string address(uint32_t node) const;  // 10.213.X.(node+1)
    std::string broadcast() const;             // 10.213.X.255
    std::string subnet() const;                // 10.213.X.0/24

    // argv that runs `argv` inside the node's namespace (`ip netns exec` execs it: the pid
    // is the program's own, so signals reach it).
    std::vector<std::string> inside(uint32_t node, std::vector<std::string> argv) const;
    CommandOutput run(uint32_t node, const std::vector<std::string>& argv,
                      double seconds = 20.0) const;
    // Runs `fn` on a thread whose network namespace is the node's: sockets it opens live
    // there. Returns once `fn` returned; false (with `error`) if setns failed.
    bool runIn(uint32_t node, const std::function<void()>& fn, std::string& error) const;

    // Drops `percent` % of the node's packets on lab0 (each direction asked for); 100: all.
    Result<void> setLoss(uint32_t node, uint32_t percent, LinkDirection dir = LinkDirection::Both);
    Result<void> clearLoss(uint32_t node);
    // Packets the loss rule dropped so far (both directions); -1 if no rule or unreadable.
    int64_t lossDropped(uint32_t node) const;
    // Caps the node's egress on lab0 (tc tbf): rate, bucket and how long a packet may wait.
    Result<void> setRate(uint32_t node, uint32_t kbit, uint32_t burst_bytes = 32 * 1024,
                         uint32_t latency_ms = 50);
    Result<void> clearRate(uint32_t node);
    // The tbf's counters (`tc -s qdisc show dev lab0`), for messages.
    std::string rateStats(uint32_t node) const;
    // Bytes the node has sent on lab0 (its counter; -1 if unreadable).
    int64_t txBytes(uint32_t node) const;

    // Deletes namespaces named lnt<pid>x... whose pid is not a running process, killing
    // what still runs inside them first; returns how many. Each test calls it (through
    // create()) so a crash leaves nothing for long.
    static size_t removeStale();
    // Every namespace name now present with this prefix.
    static std::vector<std::string> listNamespaces(const std::string& prefix = kNetLabPrefix);

private:
    NetLab() = default;
    Result<void> build(uint32_t nodes);

    std::string m_bridge;
    std::vector<std::string> m_nodes;
    uint32_t m_third_octet = 0;
    std::vector<bool> m_loss_table;
};

}  // namespace lantern::test
