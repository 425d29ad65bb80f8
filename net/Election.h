// Election: who hosts a session, decided from the beacons every peer broadcasts (DESIGN §6,
// PROTOCOL.md "Discovery and election" is the rule book; this is its implementation).
//
// A pure state machine: it never reads a clock (every call takes `now_us`, a monotonic
// time in microseconds) and owns no socket. Beacons go in through onBeacon(), timers move
// through step(), and the runtime reads decision() (discover / elect / host / join) and
// sends beaconDue() twice a second. Rosters differ between peers (windows are staggered,
// beacons get lost), so agreement comes from three rules that every peer applies alike:
//   - a running host of the session is joined; among several, the highest (term, score, id);
//   - otherwise the highest (score, id) heard, self included, *claims* (role Host with a
//     term above every term it has seen) and the others follow the best claim after a
//     settle time, dropping a winner that does not claim in time;
//   - two hosts that hear each other: the lower (score, id) steps down; the higher makes
//     sure its term is the highest, so that "follow the highest (term, score, id)" and
//     "the higher (score, id) stays" point every follower at the same host.
//
// Contract: a value type owned by one thread (the runtime's main loop); no locks, no
// globals, no I/O, deterministic for a given sequence of calls. Memory is bounded whatever
// arrives: the roster, the flood table and the exclusions have fixed maximum sizes.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "net/Beacon.h"
#include "net/Wire.h"

namespace lantern::net {

// Timing. Every value is a multiple of the beacon interval so that it survives lost beacons.
// 2 Hz (DESIGN §6): fast enough that a window of three beacons is short, slow enough that
// eight peers on a LAN cost nothing.
inline constexpr uint64_t kBeaconIntervalUs = 500'000;
// Three beacons: a peer that is up is heard even when two of its beacons in a row are lost.
inline constexpr uint64_t kDiscoveryWindowUs = 1'500'000;
// One beacon: claims made at about the same time (rosters that differed) all arrive before
// a follower picks one, so it rarely has to move.
inline constexpr uint64_t kSettleUs = 500'000;
// Three beacons after the winner should have claimed (after our window, or after its own:
// one interval past its last beacon that said Discovering): its claim survives two lost
// beacons before we give up on it.
inline constexpr uint64_t kClaimTimeoutUs = 1'500'000;
// A peer is gone once four beacons in a row are lost (with delivery jitter, three would
// do at 2 s): at 5 % loss that is one interval in 160 000 per pair. Later than ENet's 1.5 s
// timeout, so an ENet link reports a lost host first (onHostLost).
inline constexpr uint64_t kPeerExpiryUs = 2'250'000;
// One beacon: a follower whose live host is outbid waits this long, because the host that
// wins a split heal raises its term within a beacon and the follower need not hop twice.
inline constexpr uint64_t kSwitchHoldUs = 500'000;
// A host we could not reach is not followed for this long: retried in a tight loop it would
// cost a connect timeout each time. A lost host is excluded until its beacons come back (or
// this long), a winner that never claimed loses its candidacy for this long; either may
// then win the session back by the split-heal rule.
inline constexpr uint64_t kExcludeUs = 10'000'000;
// Urgent beacons (a claim, a step-down) go out at once, but never more than 10 a second.
inline constexpr uint64_t kMinBeaconGapUs = 100'000;

// Flood bounds. One machine's processes share one source address (they all send from the
// discovery port), so the address budget fits eight processes on two interfaces at 2 Hz
// with room for urgent beacons; one id sends ~2/s per interface it is heard on.
inline constexpr uint32_t kMaxBeaconsPerAddressPerS = 64;
inline constexpr uint32_t kMaxBeaconsPerIdPerS = 16;
inline constexpr size_t kMaxIdsPerAddress = 16;  // fake ids from one address fill only this
inline constexpr size_t kMaxRosterPeers = 64;
inline constexpr size_t kMaxRateSlots = 64;  // source addresses tracked per second
inline constexpr size_t kMaxExclusions = 64;

struct ElectionConfig {
    std::string session = "lantern";    // text 1..32 (Beacon rules); only this session counts
    std::string display_name;           // text 0..32
    uint64_t machine_id = 0;            // != 0: random per process start
    uint32_t score = 0;                 // 0: cannot host, never elected
    uint16_t host_port = kDefaultPort;  // ENet port a host listens on; != 0 before claiming
    uint8_t player_count = 1;
    uint64_t roster_hash = 0;  // opaque: lets peers see whose roster is current
    uint64_t discovery_window_us = kDiscoveryWindowUs;
    uint64_t settle_us = kSettleUs;
    uint64_t claim_timeout_us = kClaimTimeoutUs;
    uint64_t expiry_us = kPeerExpiryUs;
    uint64_t beacon_interval_us = kBeaconIntervalUs;
};

// Empty if a beacon of this config can be sent, else what is wrong ("session: empty").
std::string checkElectionConfig(const ElectionConfig& config);

enum class ElectionPhase : uint8_t { Discovering, Electing, Hosting, Following };

enum class DecisionKind : uint8_t {
    Discover,  // window open: listen (show discoveryProgress())
    Elect,     // waiting for `host_id`, the expected winner, to claim
    NoHost,    // nobody heard can host (every score 0): keep listening
    Host,      // host the session with `term`
    Join,      // connect to `host_id` at `address`:`port`
};

// Why the current election started (or, for Discover, that none has yet).
enum class DecisionReason : uint8_t {
    WindowOpen,
    Alone,            // Host: nobody of the session was heard
    Elected,          // decided at the end of the discovery window
    RunningHost,      // Join: a host of the session was already running
    ClaimTimeout,     // the expected winner never claimed: re-elected without it
    HostLost,         // the followed host's beacons stopped or ENet timed out
    HostUnreachable,  // the runtime could not connect to the followed host
    HostSteppedDown,  // the followed host stopped claiming the role
    SplitHeal,        // two hosts met: stepped down, or moved to the better host
};
const char* decisionKindName(DecisionKind kind);
const char* decisionReasonName(DecisionReason reason);

struct Decision {
    DecisionKind kind = DecisionKind::Discover;
    DecisionReason reason = DecisionReason::WindowOpen;
    // Host: our term. Join: the host's term. Updated in place when only the term grows
    // (a split-heal winner outbids), which needs no action and leaves `generation` alone.
    uint32_t term = 0;
    uint64_t host_id = 0;     // Join: the host; Elect: the expected winner
    std::string address;      // Join: the host's IPv4 address, from its beacon's sender
    uint16_t port = 0;        // Join: the host's ENet port
    bool alone = false;       // Host: nobody else was heard when this was decided
    uint64_t generation = 0;  // +1 on every change the runtime must act on
};

struct RosterPeer {
    Beacon beacon;  // the newest accepted
    Ipv4Endpoint address;
    uint64_t first_heard_us = 0;
    uint64_t last_heard_us = 0;
    uint64_t discovering_heard_us = 0;  // newest beacon that said Discovering (0: none)
    uint64_t rate_window_us = 0;        // flood bound per id
    uint32_t rate_count = 0;
};

// What became of one beacon. Everything but Accepted and StaleClaim leaves the roster alone.
enum class BeaconVerdict : uint8_t {
    Accepted,
    Malformed,       // decodeBeacon refused it (reason in counters().drops)
    OtherVersion,    // another protocol version: counted, and named in `error`
    SelfEcho,        // our own broadcast, heard back
    ForeignSession,  // another session's beacon
    Flood,           // over a rate or the ids-per-address bound
    RosterFull,      // a new id while the roster is full
    Stale,           // a term lower than this sender's previous beacon (reordered, old)
    StaleClaim,      // a host claim below the term we accepted: kept as a peer, never followed
};
const char* beaconVerdictName(BeaconVerdict verdict);

struct BeaconResult {
    BeaconVerdict verdict = BeaconVerdict::Accepted;
    bool decision_changed = false;
    bool log = false;   // a refusal worth a log line: at most one a second
    std::string error;  // refusals: what and why
};

struct ElectionCounters {
    uint64_t accepted = 0;
    uint64_t self_echo = 0;
    uint64_t foreign_session = 0;
    uint64_t other_version = 0;
    uint16_t last_other_version = 0;
    uint64_t flood = 0;
    uint64_t roster_full = 0;
    uint64_t stale = 0;
    uint64_t stale_claims = 0;
    DropCounters drops;  // every decode failure by reason (other versions included)
};

class Election {
public:
    // Starts discovering at `now_us`; config must pass checkElectionConfig.
    Election(ElectionConfig config, uint64_t now_us);

    // A received datagram (decoded and checked here) or an already decoded beacon.
    BeaconResult onBeacon(std::span<const uint8_t> bytes, const Ipv4Endpoint& from,
                          uint64_t now_us);
    BeaconResult onBeacon(const Beacon& beacon, const Ipv4Endpoint& from, uint64_t now_us);
    // Timers: window end, settle, claim timeout, expiry (a silent followed host counts as
    // lost), switch hold. Call at least every 100 ms. True when the decision changed.
    bool step(uint64_t now_us);
    // The runtime could not connect to `host_id`: it is excluded for kExcludeUs and, if we
    // followed it, the session re-elects without it. True when the decision changed.
    bool onHostUnreachable(uint64_t host_id, uint64_t now_us);
    // ENet timed out on the followed host (faster than beacon expiry): re-elect among the
    // live members without it; survivors agree because they apply the same rule.
    bool onHostLost(uint64_t now_us);

    // Carried by the next beacon. The runtime freezes the score for a term (DESIGN §7).
    void setScore(uint32_t score) { m_config.score = score; }
    void setPlayerCount(uint8_t count) { m_config.player_count = count; }
    void setRosterHash(uint64_t hash) { m_config.roster_hash = hash; }
    void setHostPort(uint16_t port);
    // The runtime's ENet link to the followed host is up (true) or not. While it is, the
    // host's beacons may stop (lost, filtered) without it counting as lost: ENet's timeout
    // (onHostLost) decides. Reset by every change of host.
    void setHostLink(bool up) { m_host_link_up = up && m_phase == ElectionPhase::Following; }

    const Decision& decision() const { return m_decision; }
    ElectionPhase phase() const { return m_phase; }
    // The beacon to send if one is due at `now_us` (every interval, or at once after a
    // claim or step-down); marks it sent.
    std::optional<Beacon> beaconDue(uint64_t now_us);
    Beacon beacon() const;  // what we would send now, with no side effect
    uint64_t nextBeaconUs() const { return m_next_beacon_us; }
    // 0 at start, 1 when the discovery window is over: for a progress bar.
    float discoveryProgress(uint64_t now_us) const;
    const std::vector<RosterPeer>& roster() const { return m_roster; }
    const ElectionCounters& counters() const { return m_counters; }
    uint64_t machineId() const { return m_config.machine_id; }

private:
    struct RateSlot {
        Ipv4Endpoint from;
        uint64_t window_us = 0;
        uint32_t count = 0;
    };
    // Claim: a winner that never claimed loses its candidacy only; if its claim comes after
    // all, it is followed like any claim. Lost: neither followed nor elected until a fresh
    // beacon shows it alive (a host that stalled and came back, or beacons that were only
    // lost). Unreachable: neither, for the whole time, beacons or not.
    enum class Excluded : uint8_t { Claim, Lost, Unreachable };
    struct Exclusion {
        uint64_t id = 0;
        uint64_t until_us = 0;
        Excluded why = Excluded::Lost;
    };

    BeaconResult refuse(BeaconVerdict verdict, std::string error, uint64_t now_us);
    BeaconResult admit(const Beacon& beacon, const Ipv4Endpoint& from, uint64_t now_us);
    bool addressRateOk(const Ipv4Endpoint& from, uint64_t now_us);
    void expire(uint64_t now_us);
    bool evaluate(uint64_t now_us);
    bool evaluateElecting(uint64_t now_us);
    bool evaluateHosting(uint64_t now_us);
    bool evaluateFollowing(uint64_t now_us);
    bool elect(uint64_t now_us, DecisionReason reason);
    bool claim(uint64_t now_us, DecisionReason reason);
    bool follow(const RosterPeer& host, uint64_t now_us, DecisionReason reason);
    bool awaitClaim(uint64_t expected, uint64_t now_us, DecisionReason reason);
    bool setDecision(Decision next);
    void exclude(uint64_t id, uint64_t now_us, Excluded why);
    const Exclusion* exclusionOf(uint64_t id, uint64_t now_us) const;
    bool excludedAsCandidate(uint64_t id, uint64_t now_us) const;
    bool excludedAsHost(uint64_t id, uint64_t now_us) const;
    bool live(const RosterPeer& peer, uint64_t now_us) const;
    const RosterPeer* find(uint64_t id) const;
    RosterPeer* find(uint64_t id);
    const RosterPeer* bestClaim(uint64_t now_us) const;
    std::optional<uint64_t> bestCandidate(uint64_t now_us) const;
    uint64_t claimDeadline() const;
    void beaconSoon(uint64_t now_us);

    ElectionConfig m_config;
    uint64_t m_start_us = 0;
    ElectionPhase m_phase = ElectionPhase::Discovering;
    DecisionReason m_reason = DecisionReason::WindowOpen;
    Decision m_decision;
    uint32_t m_term = 0;           // ours, while Hosting
    uint32_t m_max_term_seen = 0;  // in any accepted beacon, and our own
    uint32_t m_accepted_term = 0;  // highest term we hosted or followed: claims below are stale
    uint64_t m_following = 0;
    uint64_t m_expected = 0;  // Electing: the winner we wait for (0: nobody can host)
    uint64_t m_elect_started_us = 0;
    uint64_t m_settle_until_us = 0;
    uint64_t m_hold_target = 0;  // Following: a better claim waiting out kSwitchHoldUs
    uint64_t m_hold_since_us = 0;
    uint64_t m_next_beacon_us = 0;
    uint64_t m_last_beacon_us = 0;
    bool m_sent_beacon = false;
    bool m_host_link_up = false;
    uint64_t m_last_log_us = 0;
    bool m_logged = false;
    std::vector<RosterPeer> m_roster;
    std::vector<RateSlot> m_rates;
    std::vector<Exclusion> m_exclusions;
    ElectionCounters m_counters;
};

}  // namespace lantern::net
