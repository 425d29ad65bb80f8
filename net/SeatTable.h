// SeatTable: the host's record of which connection owns which player and view
// (DESIGN §6, §9). A peer that leaves or drops keeps its seat parked for 10 s; a Hello
// carrying that seat's rejoin token within the time gets the same player and view back.
// Authority lives here: the host looks a connection up to find *its* seat, so a peer
// can steer only its own player (no peer message names a player).
// Contract: a value type owned by the host's main thread; no clock reads (times are
// passed in), no I/O, no locks. Player ids come from the game (the caller), tokens from
// the caller's random source, so the table is deterministic under test.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "net/Messages.h"
#include "net/Transport.h"

namespace lantern::net {

inline constexpr uint64_t kParkedSeatUs = 10'000'000;  // DESIGN §6: parked for 10 s

struct Seat {
    PeerId peer = 0;  // 0 while parked
    uint32_t player_id = 0;
    uint8_t view = 0;  // the id FrameSlices carry; kept across a rejoin
    RejoinToken token{};
    std::string name;
    uint16_t view_width = 0, view_height = 0;  // what the peer asked for (Hello / Resize)
    float aspect = 1.0f;
    PlayerState state = PlayerState::Playing;
    uint64_t parked_since_us = 0;
    // Peer-relative input sequences: a (re)joined peer counts from 1 again, the game's
    // per-player sequence must keep growing, so the host adds this base.
    uint32_t input_base = 0;
    uint32_t last_peer_sequence = 0;  // newest peer sequence handed to the game
};

struct Admission {
    enum class Kind : uint8_t { NewSeat, Rejoined, Refused };
    Kind kind = Kind::Refused;
    Refuse refuse;         // Refused
    Seat* seat = nullptr;  // NewSeat / Rejoined: valid until the table changes
};

class SeatTable {
public:
    explicit SeatTable(size_t max_seats, uint64_t parked_us = kParkedSeatUs)
        : m_max(max_seats), m_parked_us(parked_us) {}

    // A Hello from `peer`. A valid token of a parked seat rejoins it (NewSeat otherwise);
    // a peer that already has a seat, a full table or a bad view size is refused with a
    // reason the peer can print. For NewSeat the caller then calls addSeat() with the game's new
    // player; for Rejoined it resets the seat's input base to the player's last applied sequence.
    Admission admit(PeerId peer, const Hello& hello);
    // Creates the seat for an admitted NewSeat.
    Seat& addSeat(PeerId peer, const Hello& hello, uint32_t player_id, const RejoinToken& token);
    // The sender's seat, or nullptr (not admitted, or parked).
    Seat* seatOf(PeerId peer);
    const Seat* seatOf(PeerId peer) const;
    // A leave or a drop: the seat is parked (not removed). False if the peer had none.
    bool park(PeerId peer, uint64_t now_us);
    // Seats parked for longer than the parking time: removed and returned (the caller
    // removes their players from the game).
    std::vector<Seat> expire(uint64_t now_us);
    // The Input samples of `input` that are new for this seat, oldest first, with the
    // game's sequence (base + peer sequence). Repeats and stale samples are dropped.
    struct FreshSample {
        uint32_t game_sequence = 0;
        InputSample sample;
    };
    std::vector<FreshSample> freshInputs(Seat& seat, const Input& input) const;
    // Applies a Resize to the sender's seat; false with no seat.
    bool resize(PeerId peer, const Resize& resize);

    const std::vector<Seat>& seats() const { return m_seats; }
    size_t playing() const;

private:
    uint8_t freeView() const;
    std::vector<Seat> m_seats;
    size_t m_max;
    uint64_t m_parked_us;
};

}  // namespace lantern::net
