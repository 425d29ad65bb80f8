// Election.cpp: the rules of PROTOCOL.md "Discovery and election". See Election.h for the
// contract; every timing constant is explained there.
#include "net/Election.h"

#include <algorithm>
#include <tuple>
#include <utility>

namespace lantern::net {
namespace {

constexpr uint64_t kRateWindowUs = 1'000'000;
constexpr uint64_t kLogGapUs = 1'000'000;  // DESIGN §9: junk is logged at most once a second

// Who should host among claims: the newest term first, then the strongest, then the id so
// that no two peers can see a tie.
bool claimAbove(const Beacon& a, const Beacon& b) {
    return std::tie(a.term, a.score, a.machine_id) > std::tie(b.term, b.score, b.machine_id);
}

bool candidateAbove(uint32_t score_a, uint64_t id_a, uint32_t score_b, uint64_t id_b) {
    return std::tie(score_a, id_a) > std::tie(score_b, id_b);
}

// Built only for a refusal: accepted beacons, the common case, cost no string.
std::string about(const Ipv4Endpoint& from, const std::string& what) {
    return "discovery: beacon from " + from.text() + " " + what;
}

uint32_t nextTerm(uint32_t term) {
    return term < kMaxTerm ? term + 1 : kMaxTerm;
}

}  // namespace

const char* decisionKindName(DecisionKind kind) {
    switch (kind) {
        case DecisionKind::Discover:
            return "discover";
        case DecisionKind::Elect:
            return "elect";
        case DecisionKind::NoHost:
            return "no_host";
        case DecisionKind::Host:
            return "host";
        case DecisionKind::Join:
            return "join";
    }
    return "invalid";
}

const char* decisionReasonName(DecisionReason reason) {
    switch (reason) {
        case DecisionReason::WindowOpen:
            return "window_open";
        case DecisionReason::Alone:
            return "alone";
        case DecisionReason::Elected:
            return "elected";
        case DecisionReason::RunningHost:
            return "running_host";
        case DecisionReason::ClaimTimeout:
            return "claim_timeout";
        case DecisionReason::HostLost:
            return "host_lost";
        case DecisionReason::HostUnreachable:
            return "host_unreachable";
        case DecisionReason::HostSteppedDown:
            return "host_stepped_down";
        case DecisionReason::SplitHeal:
            return "split_heal";
    }
    return "invalid";
}

const char* beaconVerdictName(BeaconVerdict verdict) {
    static constexpr const char* kNames[] = {"accepted",    "malformed",       "other_version",
                                             "self_echo",   "foreign_session", "flood",
                                             "roster_full", "stale",           "stale_claim"};
    const size_t i = size_t(verdict);
    return i < std::size(kNames) ? kNames[i] : "invalid";
}

std::string checkElectionConfig(const ElectionConfig& config) {
    if (config.machine_id == 0) return "machine_id: is 0";
    if (config.host_port == 0) return "host_port: is 0 (a host must say where it listens)";
    Beacon b;
    b.session = config.session;
    b.display_name = config.display_name;
    b.machine_id = config.machine_id;
    b.player_count = config.player_count;
    Writer w;
    serialize(w, b);
    return w.ok() ? std::string() : w.error();
}

Election::Election(ElectionConfig config, uint64_t now_us)
    : m_config(std::move(config)), m_start_us(now_us), m_next_beacon_us(now_us) {
    m_roster.reserve(kMaxRosterPeers);
}

void Election::setHostPort(uint16_t port) {
    if (port != 0) m_config.host_port = port;
}

BeaconResult Election::refuse(BeaconVerdict verdict, std::string error, uint64_t now_us) {
    BeaconResult r;
    r.verdict = verdict;
    r.error = std::move(error);
    // A flood of junk must not become a flood of log lines (DESIGN §9).
    r.log = !m_logged || now_us >= m_last_log_us + kLogGapUs;
    if (r.log) m_logged = true, m_last_log_us = now_us;
    return r;
}

BeaconResult Election::onBeacon(std::span<const uint8_t> bytes, const Ipv4Endpoint& from,
                                uint64_t now_us) {
    DecodedBeacon d = decodeBeacon(bytes);
    if (d.ok) return onBeacon(d.beacon, from, now_us);
    m_counters.drops.record(d.reason, now_us);
    const std::string what = about(from, "dropped: " + d.error);
    if (d.reason != DropReason::BadVersion) return refuse(BeaconVerdict::Malformed, what, now_us);
    ++m_counters.other_version;
    m_counters.last_other_version = d.peer_version;
    return refuse(BeaconVerdict::OtherVersion, what, now_us);
}

BeaconResult Election::onBeacon(const Beacon& beacon, const Ipv4Endpoint& from, uint64_t now_us) {
    {
        // Decoded beacons passed in directly get the same bounds as those from the wire.
        Writer w;
        serialize(w, const_cast<Beacon&>(beacon));
        if (!w.ok()) {
            m_counters.drops.record(DropReason::BadField, now_us);
            return refuse(BeaconVerdict::Malformed, about(from, "dropped: " + w.error()), now_us);
        }
    }
    if (beacon.machine_id == m_config.machine_id) {
        ++m_counters.self_echo;  // every broadcast comes back to its sender: not worth a log
        BeaconResult r;
        r.verdict = BeaconVerdict::SelfEcho;
        return r;
    }
    if (beacon.session != m_config.session) {
        ++m_counters.foreign_session;
        return refuse(BeaconVerdict::ForeignSession,
                      about(from, "ignored: session '" + beacon.session + "', ours is '" +
                                      m_config.session + "'"),
                      now_us);
    }
    if (!addressRateOk(from, now_us)) {
        ++m_counters.flood;
        return refuse(BeaconVerdict::Flood, about(from, "ignored: over 64 beacons/s from it"),
                      now_us);
    }
    expire(now_us);  // frees the roster of the silent before a new id is refused as full
    BeaconResult r = admit(beacon, from, now_us);
    if (r.verdict == BeaconVerdict::Accepted || r.verdict == BeaconVerdict::StaleClaim)
        r.decision_changed = evaluate(now_us);
    return r;
}

bool Election::addressRateOk(const Ipv4Endpoint& from, uint64_t now_us) {
    auto slot = std::find_if(m_rates.begin(), m_rates.end(),
                             [&](const RateSlot& s) { return s.from == from; });
    if (slot == m_rates.end()) {
        slot = std::find_if(m_rates.begin(), m_rates.end(), [&](const RateSlot& s) {
            return now_us >= s.window_us + kRateWindowUs;
        });
        if (slot == m_rates.end()) {
            // More senders within one second than a LAN session has: forged addresses.
            if (m_rates.size() >= kMaxRateSlots) return false;
            slot = m_rates.emplace(m_rates.end());
        }
        *slot = RateSlot{from, now_us, 0};
    }
    if (now_us >= slot->window_us + kRateWindowUs) slot->window_us = now_us, slot->count = 0;
    return ++slot->count <= kMaxBeaconsPerAddressPerS;
}

BeaconResult Election::admit(const Beacon& b, const Ipv4Endpoint& from, uint64_t now_us) {
    RosterPeer* peer = find(b.machine_id);
    if (!peer) {
        const auto same_address =
            std::count_if(m_roster.begin(), m_roster.end(),
                          [&](const RosterPeer& p) { return p.address == from; });
        if (size_t(same_address) >= kMaxIdsPerAddress) {
            ++m_counters.flood;
            return refuse(BeaconVerdict::Flood, about(from, "ignored: 16 ids from it already"),
                          now_us);
        }
        if (m_roster.size() >= kMaxRosterPeers) {
            ++m_counters.roster_full;
            return refuse(BeaconVerdict::RosterFull, about(from, "ignored: roster full (64)"),
                          now_us);
        }
        peer = &m_roster.emplace_back();
        peer->first_heard_us = now_us;
        peer->rate_window_us = now_us;
    } else {
        if (now_us >= peer->rate_window_us + kRateWindowUs)
            peer->rate_window_us = now_us, peer->rate_count = 0;
        if (peer->rate_count + 1 > kMaxBeaconsPerIdPerS) {
            ++m_counters.flood;
            return refuse(BeaconVerdict::Flood,
                          about(from, "ignored: over 16 beacons/s for its id"), now_us);
        }
        // A peer's term never goes down (Election::beacon), so a lower one is an old datagram.
        if (b.term < peer->beacon.term) {
            ++m_counters.stale;
            return refuse(BeaconVerdict::Stale, about(from, "ignored: term below its last"),
                          now_us);
        }
    }
    ++peer->rate_count;
    peer->beacon = b;
    peer->address = from;
    peer->last_heard_us = now_us;
    if (b.role == BeaconRole::Discovering) peer->discovering_heard_us = now_us;
    m_max_term_seen = std::max(m_max_term_seen, b.term);
    ++m_counters.accepted;
    // Heard again after it was lost: alive after all (stalled, or only its beacons lost).
    std::erase_if(m_exclusions, [&](const Exclusion& e) {
        return e.id == b.machine_id && e.why == Excluded::Lost;
    });
    if (b.role == BeaconRole::Host && b.term < m_accepted_term) {
        ++m_counters.stale_claims;
        return refuse(
            BeaconVerdict::StaleClaim,
            about(from, "kept, not followed: host claim of term " + std::to_string(b.term) +
                            " is below the accepted term " + std::to_string(m_accepted_term)),
            now_us);
    }
    return {};
}

void Election::expire(uint64_t now_us) {
    std::erase_if(m_roster, [&](const RosterPeer& p) {
        return now_us >= p.last_heard_us + m_config.expiry_us;
    });
    std::erase_if(m_exclusions, [&](const Exclusion& e) { return now_us >= e.until_us; });
}

bool Election::step(uint64_t now_us) {
    expire(now_us);
    return evaluate(now_us);
}

bool Election::onHostUnreachable(uint64_t host_id, uint64_t now_us) {
    expire(now_us);
    exclude(host_id, now_us, Excluded::Unreachable);
    if (m_phase == ElectionPhase::Following && m_following == host_id)
        return elect(now_us, DecisionReason::HostUnreachable);
    return evaluate(now_us);  // e.g. the expected winner: re-elect without it
}

bool Election::onHostLost(uint64_t now_us) {
    if (m_phase != ElectionPhase::Following) return false;
    expire(now_us);
    exclude(m_following, now_us, Excluded::Lost);
    return elect(now_us, DecisionReason::HostLost);
}

bool Election::evaluate(uint64_t now_us) {
    switch (m_phase) {
        case ElectionPhase::Discovering:
            if (now_us < m_start_us + m_config.discovery_window_us) return false;
            return elect(now_us, DecisionReason::Elected);
        case ElectionPhase::Electing:
            return evaluateElecting(now_us);
        case ElectionPhase::Hosting:
            return evaluateHosting(now_us);
        case ElectionPhase::Following:
            return evaluateFollowing(now_us);
    }
    return false;
}

// A running host wins over any vote; otherwise the strongest of those alive claims.
bool Election::elect(uint64_t now_us, DecisionReason reason) {
    m_reason = reason;
    m_hold_target = 0;
    if (const RosterPeer* host = bestClaim(now_us))
        return follow(*host, now_us,
                      reason == DecisionReason::Elected ? DecisionReason::RunningHost : reason);
    const std::optional<uint64_t> winner = bestCandidate(now_us);
    if (winner && *winner == m_config.machine_id) return claim(now_us, reason);
    return awaitClaim(winner.value_or(0), now_us, reason);
}

bool Election::claim(uint64_t now_us, DecisionReason reason) {
    const bool alone = std::none_of(m_roster.begin(), m_roster.end(),
                                    [&](const RosterPeer& p) { return live(p, now_us); });
    m_phase = ElectionPhase::Hosting;
    m_host_link_up = false;
    // Above every term we know, so that this claim outbids every older host and claim.
    m_term = nextTerm(m_max_term_seen);
    m_max_term_seen = m_accepted_term = m_term;
    m_following = m_expected = 0;
    beaconSoon(now_us);
    Decision d;
    d.kind = DecisionKind::Host;
    d.reason = alone && reason == DecisionReason::Elected ? DecisionReason::Alone : reason;
    d.term = m_term;
    d.alone = alone;
    return setDecision(std::move(d));
}

bool Election::follow(const RosterPeer& host, uint64_t now_us, DecisionReason reason) {
    m_phase = ElectionPhase::Following;
    m_host_link_up = m_host_link_up && m_following == host.beacon.machine_id;
    m_following = host.beacon.machine_id;
    m_expected = 0;
    m_hold_target = 0;
    m_accepted_term = std::max(m_accepted_term, host.beacon.term);
    beaconSoon(now_us);
    Decision d;
    d.kind = DecisionKind::Join;
    d.reason = reason;
    d.term = host.beacon.term;
    d.host_id = host.beacon.machine_id;
    d.address = host.address.ipText();
    d.port = host.beacon.host_port;
    return setDecision(std::move(d));
}

bool Election::awaitClaim(uint64_t expected, uint64_t now_us, DecisionReason reason) {
    m_phase = ElectionPhase::Electing;
    m_host_link_up = false;
    m_expected = expected;
    m_following = 0;
    m_elect_started_us = now_us;
    m_settle_until_us = now_us + m_config.settle_us;
    Decision d;
    d.kind = expected != 0 ? DecisionKind::Elect : DecisionKind::NoHost;
    d.reason = reason;
    d.host_id = expected;
    return setDecision(std::move(d));
}

bool Election::evaluateElecting(uint64_t now_us) {
    if (now_us >= m_settle_until_us)
        if (const RosterPeer* host = bestClaim(now_us)) return follow(*host, now_us, m_reason);
    if (m_expected == 0) {
        // Nobody could host; one that appears since (or our own new score) starts a vote.
        if (bestCandidate(now_us)) return elect(now_us, m_reason);
        return false;
    }
    const RosterPeer* winner = find(m_expected);
    if (!winner || !live(*winner, now_us) || excludedAsCandidate(m_expected, now_us))
        return elect(now_us, m_reason);
    if (now_us < claimDeadline()) return false;
    exclude(m_expected, now_us, Excluded::Claim);
    return elect(now_us, DecisionReason::ClaimTimeout);
}

// The winner's claim is due at the end of *its* window, which may end after ours (windows
// are staggered) and at most one interval after its last beacon that said Discovering: the
// timeout counts from there. Its window began before ours ended (we heard it), so it ends
// within one window of our vote: a peer that says Discovering forever cannot stall it.
uint64_t Election::claimDeadline() const {
    const uint64_t grace = m_config.beacon_interval_us + m_config.claim_timeout_us;
    uint64_t deadline = m_elect_started_us + m_config.claim_timeout_us;
    const RosterPeer* winner = find(m_expected);
    if (winner && winner->discovering_heard_us != 0)
        deadline = std::max(deadline, winner->discovering_heard_us + grace);
    return std::min(deadline, m_elect_started_us + m_config.discovery_window_us + grace);
}

// Split heal, host side: the higher (score, id) stays. It raises its term above the other
// host's, and the lower one steps down only once the higher one's term is above its own:
// then every follower, moving by (term, score, id), lands on the same host.
bool Election::evaluateHosting(uint64_t now_us) {
    const RosterPeer* better = nullptr;
    for (const RosterPeer& p : m_roster) {
        const Beacon& b = p.beacon;
        if (b.role != BeaconRole::Host || !live(p, now_us) || excludedAsHost(b.machine_id, now_us))
            continue;
        if (candidateAbove(b.score, b.machine_id, m_config.score, m_config.machine_id)) {
            if (b.term > m_term && (!better || claimAbove(b, better->beacon))) better = &p;
        } else if (b.term >= m_term && m_term < kMaxTerm) {
            m_term = nextTerm(b.term);
            m_max_term_seen = std::max(m_max_term_seen, m_term);
            m_accepted_term = m_term;
            m_decision.term = m_term;  // still hosting: nothing for the runtime to do
            beaconSoon(now_us);
        }
    }
    return better ? follow(*better, now_us, DecisionReason::SplitHeal) : false;
}

bool Election::evaluateFollowing(uint64_t now_us) {
    const RosterPeer* host = find(m_following);
    if (!host || !live(*host, now_us)) {
        if (m_host_link_up) return false;  // its beacons stopped, ENet has not: ENet decides
        exclude(m_following, now_us, Excluded::Lost);
        return elect(now_us, DecisionReason::HostLost);
    }
    if (host->beacon.role != BeaconRole::Host)
        return elect(now_us, DecisionReason::HostSteppedDown);
    if (host->beacon.term > m_decision.term) {
        m_accepted_term = std::max(m_accepted_term, host->beacon.term);
        m_decision.term = host->beacon.term;  // the host outbid another: still the same host
    }
    const RosterPeer* best = bestClaim(now_us);
    if (!best || best->beacon.machine_id == m_following) {
        m_hold_target = 0;
        return false;
    }
    // Our host is alive but outbid: it may be the split-heal winner about to raise its
    // term, so wait one beacon before moving.
    if (m_hold_target != best->beacon.machine_id) {
        m_hold_target = best->beacon.machine_id;
        m_hold_since_us = now_us;
        return false;
    }
    if (now_us < m_hold_since_us + kSwitchHoldUs) return false;
    return follow(*best, now_us, DecisionReason::SplitHeal);
}

bool Election::setDecision(Decision next) {
    const Decision& cur = m_decision;
    const bool changed = next.kind != cur.kind || next.host_id != cur.host_id ||
                         next.address != cur.address || next.port != cur.port;
    next.generation = cur.generation + (changed ? 1 : 0);
    m_decision = std::move(next);
    return changed;
}

void Election::exclude(uint64_t id, uint64_t now_us, Excluded why) {
    if (id == 0) return;
    const uint64_t until = now_us + kExcludeUs;
    for (Exclusion& e : m_exclusions) {
        if (e.id != id) continue;
        e.until_us = until;
        e.why = std::max(e.why, why);  // the stronger exclusion stays
        return;
    }
    if (m_exclusions.size() >= kMaxExclusions)
        m_exclusions.erase(std::min_element(
            m_exclusions.begin(), m_exclusions.end(),
            [](const Exclusion& a, const Exclusion& b) { return a.until_us < b.until_us; }));
    m_exclusions.push_back({id, until, why});
}

const Election::Exclusion* Election::exclusionOf(uint64_t id, uint64_t now_us) const {
    for (const Exclusion& e : m_exclusions)
        if (e.id == id && now_us < e.until_us) return &e;
    return nullptr;
}

bool Election::excludedAsCandidate(uint64_t id, uint64_t now_us) const {
    return exclusionOf(id, now_us) != nullptr;
}

bool Election::excludedAsHost(uint64_t id, uint64_t now_us) const {
    const Exclusion* e = exclusionOf(id, now_us);
    return e && e->why != Excluded::Claim;
}

bool Election::live(const RosterPeer& peer, uint64_t now_us) const {
    return now_us < peer.last_heard_us + m_config.expiry_us;
}

const RosterPeer* Election::find(uint64_t id) const {
    auto it = std::find_if(m_roster.begin(), m_roster.end(),
                           [&](const RosterPeer& p) { return p.beacon.machine_id == id; });
    return it == m_roster.end() ? nullptr : &*it;
}

RosterPeer* Election::find(uint64_t id) {
    return const_cast<RosterPeer*>(std::as_const(*this).find(id));
}

const RosterPeer* Election::bestClaim(uint64_t now_us) const {
    const RosterPeer* best = nullptr;
    for (const RosterPeer& p : m_roster) {
        const Beacon& b = p.beacon;
        if (b.role != BeaconRole::Host || !live(p, now_us) || b.term < m_accepted_term ||
            excludedAsHost(b.machine_id, now_us))
            continue;
        if (!best || claimAbove(b, best->beacon)) best = &p;
    }
    return best;
}

// The highest (score, id) among the live members that are not hosts, self included; score
// 0 (no GPU) is never elected.
std::optional<uint64_t> Election::bestCandidate(uint64_t now_us) const {
    std::optional<uint64_t> best;
    uint32_t best_score = 0;
    if (m_config.score > 0) best = m_config.machine_id, best_score = m_config.score;
    for (const RosterPeer& p : m_roster) {
        const Beacon& b = p.beacon;
        if (b.role == BeaconRole::Host || b.score == 0 || !live(p, now_us) ||
            excludedAsCandidate(b.machine_id, now_us))
            continue;
        // Happy followers of a host only we cannot reach will not claim: waiting for them
        // would cost a claim timeout each.
        const Exclusion* theirs =
            b.role == BeaconRole::Peer ? exclusionOf(b.following, now_us) : nullptr;
        if (theirs && theirs->why == Excluded::Unreachable) continue;
        if (!best || candidateAbove(b.score, b.machine_id, best_score, *best))
            best = b.machine_id, best_score = b.score;
    }
    return best;
}

void Election::beaconSoon(uint64_t now_us) {
    const uint64_t earliest =
        m_sent_beacon ? std::max(now_us, m_last_beacon_us + kMinBeaconGapUs) : now_us;
    m_next_beacon_us = std::min(m_next_beacon_us, earliest);
}

std::optional<Beacon> Election::beaconDue(uint64_t now_us) {
    if (now_us < m_next_beacon_us) return std::nullopt;
    m_sent_beacon = true;
    m_last_beacon_us = now_us;
    m_next_beacon_us = now_us + m_config.beacon_interval_us;
    return beacon();
}

Beacon Election::beacon() const {
    Beacon b;
    b.session = m_config.session;
    b.machine_id = m_config.machine_id;
    b.display_name = m_config.display_name;
    b.score = m_config.score;
    b.player_count = m_config.player_count;
    b.roster_hash = m_config.roster_hash;
    // Never lower than any earlier beacon of ours, so receivers can drop reordered ones.
    b.term = m_max_term_seen;
    switch (m_phase) {
        case ElectionPhase::Discovering:
            b.role = BeaconRole::Discovering;
            break;
        case ElectionPhase::Electing:
            b.role = BeaconRole::Electing;
            break;
        case ElectionPhase::Hosting:
            b.role = BeaconRole::Host;
            b.term = m_term;
            b.host_port = m_config.host_port;
            break;
        case ElectionPhase::Following:
            b.role = BeaconRole::Peer;
            b.following = m_following;
            break;
    }
    return b;
}

float Election::discoveryProgress(uint64_t now_us) const {
    if (m_phase != ElectionPhase::Discovering || m_config.discovery_window_us == 0) return 1.0f;
    const uint64_t elapsed = now_us > m_start_us ? now_us - m_start_us : 0;
    return std::min(1.0f, float(elapsed) / float(m_config.discovery_window_us));
}

}  // namespace lantern::net
