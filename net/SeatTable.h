// SeatTable: the host's record of which connection owns which player and view
// (DESIGN §6, §9). A peer that leaves or drops keeps its seat parked for 10 s; a Hello
// carrying that seat's rejoin token within the time gets the same player and view back.
// Authority lives here: the host looks a connection up to find *its* seats, so a peer
// can steer only its own players (no peer message names a player; an Input names one of
// the connection's local players by index, checked against that connection's seats).
// A connection brings 1-4 players (split-screen on a thin peer): one seat each, all with
// the connection's one token, so a rejoin with it brings every one of them back.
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
    uint64_t machine_id = 0;          // from the Hello (0: not yet known: adopted, parked)
    uint32_t host_score = 0;          // from the Hello: who is next in line to host
    uint8_t local_index = 0;          // which of its connection's players (Input.local_index)
};

struct Admission {
    // TookOver: the token of a seat whose old connection the host still holds (the peer's
    // link dropped, came back, and the host has not timed the old one out yet): the seat
    // moves to the new connection and `previous` must be disconnected.
    enum class Kind : uint8_t { NewSeat, Rejoined, TookOver, Refused };
    Kind kind = Kind::Refused;
    Refuse refuse;         // Refused
    Seat* seat = nullptr;  // NewSeat / Rejoined / TookOver: valid until the table changes
    // (Rejoined / TookOver: local player 0's; the token's other seats moved with it)
    PeerId previous = 0;  // TookOver: the connection that held the seat
};

class SeatTable {
public:
    explicit SeatTable(size_t max_seats, uint64_t parked_us = kParkedSeatUs)
        : m_max(max_seats), m_parked_us(parked_us) {}

    // A Hello from `peer`. A valid token of a parked seat rejoins it, of a playing seat takes
    // it over from its old connection (NewSeat otherwise), with every other seat of that
    // token (local indices in player-id order, the order they were created in);
    // a peer that already has a seat, a table without room for all of its
    // hello.local_players (all or none: a split-screen peer never comes half) or a bad view
    // size is refused with a reason the peer can print. For NewSeat the caller then calls addSeat()
    // with the game's new player; for Rejoined it resets the seat's input base to the player's last
    // applied sequence.
    Admission admit(PeerId peer, const Hello& hello);
    // Creates the seat of local player `local_index` for an admitted NewSeat (the caller
    // adds one per hello.local_players, all with the same token).
    Seat& addSeat(PeerId peer, const Hello& hello, uint32_t player_id, const RejoinToken& token,
                  uint8_t local_index = 0);
    // A seat for a player already in the game whose machine is not connected yet: the
    // players a new host adopts after a migration, or that a host that stepped down handed
    // over. Parked from `now_us`: the token brings the player back within the parking time.
    // False if the table is full or the player already has a seat.
    bool addParked(uint32_t player_id, const std::string& name, const RejoinToken& token,
                   uint64_t machine_id, uint64_t now_us);
    // The seat of a player, playing or parked; nullptr if none.
    Seat* seatOfPlayer(uint32_t player_id);
    // The nth seat (playing or parked) of a machine in player-id order (the order a
    // split-screen peer's players were made in, and its local indices); nullptr if none.
    Seat* seatOfMachine(uint64_t machine_id, uint8_t nth = 0);
    // The sender's seat of local player `local_index` (0: the first), or nullptr (not
    // admitted, parked, or no such local player on that connection).
    Seat* seatOf(PeerId peer, uint8_t local_index = 0);
    const Seat* seatOf(PeerId peer, uint8_t local_index = 0) const;
    // Every playing seat of the sender, in local-index order.
    std::vector<Seat*> seatsOf(PeerId peer);
    // A leave or a drop: the peer's seats are parked (not removed). False if it had none.
    bool park(PeerId peer, uint64_t now_us);
    // Seats parked for longer than the parking time: removed and returned; the caller
    // removes their players from the game. A seat parked after `now_us` is not expired
    // (clock readings taken at different moments never remove a seat early).
    std::vector<Seat> expire(uint64_t now_us);
    // The Input samples of `input` that are new for this seat, oldest first, with the
    // game's sequence (base + peer sequence). Repeats and stale samples are dropped.
    struct FreshSample {
        uint32_t game_sequence = 0;
        InputSample sample;
    };
    std::vector<FreshSample> freshInputs(Seat& seat, const Input& input) const;
    // Applies a Resize to the sender's seats (each view is one split-screen rectangle of
    // the peer's window, all the same size); false with no seat.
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
