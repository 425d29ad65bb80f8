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
        std::vector<Seat*> covered;
        for (Seat& s : m_seats)
            if (s.token == hello.rejoin_token) covered.push_back(&s);
        std::sort(covered.begin(), covered.end(),
                  [](const Seat* a, const Seat* b) { return a->player_id < b->player_id; });
        if (!covered.empty()) {
            Admission a;
            a.previous = covered.front()->state == PlayerState::Playing ? covered.front()->peer : 0;
            a.kind = a.previous != 0 ? Admission::Kind::TookOver : Admission::Kind::Rejoined;
            a.seat = covered.front();
            for (size_t i = 0; i < covered.size(); ++i) {
                Seat& s = *covered[i];
                s.peer = peer;
                s.state = PlayerState::Playing;
                s.parked_since_us = 0;
                if (i == 0) s.name = hello.name;  // the others keep theirs ("name 2", ...)
                s.view_width = hello.view_width;
                s.view_height = hello.view_height;
                s.aspect = hello.aspect;
                s.last_peer_sequence = 0;
                s.machine_id = hello.machine_id;
                s.host_score = hello.host_score;
                s.local_index = uint8_t(i);
            }
            return a;
        }
        // An unknown or expired token is not an error: the peer simply gets new players.
    }
    if (m_seats.size() + hello.local_players > m_max) {
        const size_t free = m_seats.size() < m_max ? m_max - m_seats.size() : 0;
        if (hello.local_players > 1) {
            return refused(RefuseReason::Full,
                           "host has " + std::to_string(free) + " free seat(s) (" +
                               std::to_string(m_max) + " thin-peer players, parked included), " +
                               "this peer brings " + std::to_string(hello.local_players));
        }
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
                         const RejoinToken& token, uint8_t local_index) {
    Seat s;
    s.peer = peer;
    s.local_index = local_index;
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

Seat* SeatTable::seatOfMachine(uint64_t machine_id, uint8_t nth) {
    if (machine_id == 0) return nullptr;
    std::vector<Seat*> mine;
    for (Seat& s : m_seats)
        if (s.machine_id == machine_id) mine.push_back(&s);
    std::sort(mine.begin(), mine.end(),
              [](const Seat* a, const Seat* b) { return a->player_id < b->player_id; });
    return nth < mine.size() ? mine[nth] : nullptr;
}

Seat* SeatTable::seatOf(PeerId peer, uint8_t local_index) {
    if (peer == 0) return nullptr;
    for (Seat& s : m_seats)
        if (s.peer == peer && s.state == PlayerState::Playing && s.local_index == local_index)
            return &s;
    return nullptr;
}

const Seat* SeatTable::seatOf(PeerId peer, uint8_t local_index) const {
    return const_cast<SeatTable*>(this)->seatOf(peer, local_index);
}

std::vector<Seat*> SeatTable::seatsOf(PeerId peer) {
    std::vector<Seat*> out;
    if (peer == 0) return out;
    for (Seat& s : m_seats)
        if (s.peer == peer && s.state == PlayerState::Playing) out.push_back(&s);
    std::sort(out.begin(), out.end(),
              [](const Seat* a, const Seat* b) { return a->local_index < b->local_index; });
    return out;
}

bool SeatTable::park(PeerId peer, uint64_t now_us) {
    const std::vector<Seat*> seats = seatsOf(peer);
    for (Seat* s : seats) {
        s->peer = 0;
        s->state = PlayerState::Parked;
        s->parked_since_us = now_us;
    }
    return !seats.empty();
}

std::vector<Seat> SeatTable::expire(uint64_t now_us) {
    std::vector<Seat> gone;
    // A seat parked "later" than now_us (a caller whose clock reading is older than the one
    // the seat was parked with, e.g. a handover applied mid-pump) is not expired: unsigned
    // now - since would wrap and remove it at once.
    auto it = std::stable_partition(m_seats.begin(), m_seats.end(), [&](const Seat& s) {
        return !(s.state == PlayerState::Parked && now_us >= s.parked_since_us &&
                 now_us - s.parked_since_us >= m_parked_us);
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
    const std::vector<Seat*> seats = seatsOf(peer);
    for (Seat* s : seats) {
        s->view_width = resize.view_width;
        s->view_height = resize.view_height;
        s->aspect = resize.aspect;
    }
    return !seats.empty();
}

size_t SeatTable::playing() const {
    return size_t(std::count_if(m_seats.begin(), m_seats.end(),
                                [](const Seat& s) { return s.state == PlayerState::Playing; }));
}

}  // namespace lantern::net
