#include "net/SeatTable.h"

#include <algorithm>

namespace lantern::net {

namespace {

Admission refused(RefuseReason reason, std::string text) {
    Admission a;
    a.kind = Admission::Kind::Refused;
    a.refuse.reason = reason;
    a.refuse.host_version = kProtocolVersion;
    a.refuse.text = std::move(text);
    return a;
}

}  // namespace

Admission SeatTable::admit(PeerId peer, const Hello& hello) {
    if (peer == 0 || seatOf(peer) != nullptr)
        return refused(RefuseReason::BadHello, "this connection already has a player");
    if (hello.protocol_version != kProtocolVersion) {
        return refused(RefuseReason::VersionMismatch,
                       "peer speaks " + std::to_string(hello.protocol_version) + ", host speaks " +
                           std::to_string(kProtocolVersion));
    }
    if (hello.has_rejoin_token) {
        for (Seat& s : m_seats) {
            if (s.token != hello.rejoin_token) continue;
            const PeerId previous = s.state == PlayerState::Playing ? s.peer : 0;
            s.peer = peer;
            s.state = PlayerState::Playing;
            s.parked_since_us = 0;
            s.name = hello.name;
            s.view_width = hello.view_width;
            s.view_height = hello.view_height;
            s.aspect = hello.aspect;
            s.last_peer_sequence = 0;
            s.machine_id = hello.machine_id;
            s.host_score = hello.host_score;
            Admission a;
            a.kind = previous != 0 ? Admission::Kind::TookOver : Admission::Kind::Rejoined;
            a.seat = &s;
            a.previous = previous;
            return a;
        }
        // An unknown or expired token is not an error: the peer simply gets a new player.
    }
    if (m_seats.size() >= m_max) {
        return refused(RefuseReason::Full,
                       "host is full (" + std::to_string(m_max) + " thin peers, parked included)");
    }
    Admission a;
    a.kind = Admission::Kind::NewSeat;
    return a;
}

uint8_t SeatTable::freeView() const {
    for (uint8_t v = 0; v < kMaxPlayers; ++v) {
        const bool used =
            std::any_of(m_seats.begin(), m_seats.end(), [&](const Seat& s) { return s.view == v; });
        if (!used) return v;
    }
    return 0;  // unreachable: m_max <= kMaxPlayers is asserted by the caller's bounds
}

Seat& SeatTable::addSeat(PeerId peer, const Hello& hello, uint32_t player_id,
                         const RejoinToken& token) {
    Seat s;
    s.peer = peer;
    s.player_id = player_id;
    s.view = freeView();
    s.token = token;
    s.name = hello.name;
    s.view_width = hello.view_width;
    s.view_height = hello.view_height;
    s.aspect = hello.aspect;
    s.machine_id = hello.machine_id;
    s.host_score = hello.host_score;
    m_seats.push_back(std::move(s));
    return m_seats.back();
}

bool SeatTable::addParked(uint32_t player_id, const std::string& name, const RejoinToken& token,
                          uint64_t machine_id, uint64_t now_us) {
    if (m_seats.size() >= m_max || player_id == 0 || seatOfPlayer(player_id) != nullptr)
        return false;
    Seat s;
    s.player_id = player_id;
    s.view = freeView();
    s.token = token;
    s.name = name;
    s.machine_id = machine_id;
    s.state = PlayerState::Parked;
    s.parked_since_us = now_us;
    m_seats.push_back(std::move(s));
    return true;
}

Seat* SeatTable::seatOfPlayer(uint32_t player_id) {
    for (Seat& s : m_seats)
        if (s.player_id == player_id) return &s;
    return nullptr;
}

Seat* SeatTable::seatOfMachine(uint64_t machine_id) {
    if (machine_id == 0) return nullptr;
    for (Seat& s : m_seats)
        if (s.machine_id == machine_id) return &s;
    return nullptr;
}

Seat* SeatTable::seatOf(PeerId peer) {
    if (peer == 0) return nullptr;
    for (Seat& s : m_seats)
        if (s.peer == peer && s.state == PlayerState::Playing) return &s;
    return nullptr;
}

const Seat* SeatTable::seatOf(PeerId peer) const {
    return const_cast<SeatTable*>(this)->seatOf(peer);
}

bool SeatTable::park(PeerId peer, uint64_t now_us) {
    Seat* s = seatOf(peer);
    if (s == nullptr) return false;
    s->peer = 0;
    s->state = PlayerState::Parked;
    s->parked_since_us = now_us;
    return true;
}

std::vector<Seat> SeatTable::expire(uint64_t now_us) {
    std::vector<Seat> gone;
    auto it = std::stable_partition(m_seats.begin(), m_seats.end(), [&](const Seat& s) {
        return !(s.state == PlayerState::Parked && now_us - s.parked_since_us >= m_parked_us);
    });
    gone.assign(std::make_move_iterator(it), std::make_move_iterator(m_seats.end()));
    m_seats.erase(it, m_seats.end());
    return gone;
}

std::vector<SeatTable::FreshSample> SeatTable::freshInputs(Seat& seat, const Input& input) const {
    std::vector<FreshSample> fresh;
    // samples[i] has sequence - i: walk oldest first so the game sees them in order.
    for (int i = int(input.count) - 1; i >= 0; --i) {
        const uint32_t seq = input.sequence - uint32_t(i);
        if (seq <= seat.last_peer_sequence) continue;
        fresh.push_back({seat.input_base + seq, input.samples[size_t(i)]});
        seat.last_peer_sequence = seq;
    }
    return fresh;
}

bool SeatTable::resize(PeerId peer, const Resize& resize) {
    Seat* s = seatOf(peer);
    if (s == nullptr) return false;
    s->view_width = resize.view_width;
    s->view_height = resize.view_height;
    s->aspect = resize.aspect;
    return true;
}

size_t SeatTable::playing() const {
    return size_t(std::count_if(m_seats.begin(), m_seats.end(),
                                [](const Seat& s) { return s.state == PlayerState::Playing; }));
}

}  // namespace lantern::net
