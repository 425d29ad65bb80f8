// A thin peer with several local players (issue 9, split-screen across machines), at the
// wire and seat-table level: Hello.local_players, Welcome.more and Input.local_index round
// trip and are refused out of range; one connection gets one seat per local player with
// one token, all or none; an index it does not have finds no seat (never another
// connection's); a rejoin with the token brings every one of them back.
#include <doctest/doctest.h>

#include "NetTestUtil.h"
#include "net/SeatTable.h"

using namespace lantern::net;
using lantern::net::test::token;

namespace {

Hello splitHello(const char* name, uint8_t players, bool with_token = false, RejoinToken t = {}) {
    Hello h;
    h.name = name;
    h.view_width = 320;
    h.view_height = 360;
    h.aspect = 320.0f / 360.0f;
    h.local_players = players;
    h.has_rejoin_token = with_token;
    h.rejoin_token = t;
    return h;
}

Decoded decodeAs(const std::vector<uint8_t>& bytes, Direction d) {
    DropCounters drops;
    return decode(bytes, d, receiveRule(bytes.size() > 6 ? bytes[6] : 0)->channel, drops, 0);
}

// Seats for every local player of an admitted NewSeat, as HostSession::admit makes them.
void seatAll(SeatTable& table, PeerId peer, const Hello& h, uint32_t first_player,
             const RejoinToken& t) {
    for (uint8_t i = 0; i < h.local_players; ++i) table.addSeat(peer, h, first_player + i, t, i);
}

}  // namespace

TEST_CASE("net split peer: the new fields round trip") {
    Hello h = splitHello("sofa", 3);
    Decoded d = decodeAs(encode(h), Direction::PeerToHost);
    REQUIRE_MESSAGE(d.ok, d.error);
    CHECK(std::get<Hello>(d.message).local_players == 3);

    Welcome w{11, token(7), 60, 2, 320, 360, {{12, 3}, {13, 5}}};
    d = decodeAs(encode(w), Direction::HostToPeer);
    REQUIRE_MESSAGE(d.ok, d.error);
    CHECK(std::get<Welcome>(d.message) == w);
    CHECK(std::get<Welcome>(d.message).more.size() == 2);

    Input in = test::sampleInput();
    in.local_index = 3;
    d = decodeAs(encode(in), Direction::PeerToHost);
    REQUIRE_MESSAGE(d.ok, d.error);
    CHECK(std::get<Input>(d.message).local_index == 3);
    CHECK(std::get<Input>(d.message) == in);
}

TEST_CASE("net split peer: out-of-range counts and indices are refused naming the field") {
    // Hello: local_players is its last byte.
    for (uint8_t bad : {uint8_t(0), uint8_t(5), uint8_t(255)}) {
        auto bytes = encode(splitHello("sofa", 2));
        REQUIRE(!bytes.empty());
        bytes.back() = bad;
        const Decoded d = decodeAs(bytes, Direction::PeerToHost);
        CHECK(!d.ok);
        CHECK(d.reason == DropReason::BadField);
        CHECK(d.error.find("Hello.local_players") != std::string::npos);
    }
    // The writer refuses what the reader would.
    CHECK(encode(splitHello("sofa", 0)).empty());
    CHECK(encode(splitHello("sofa", 5)).empty());

    // Input: local_index is the payload's first byte.
    auto input = encode(test::sampleInput());
    input[kHeaderBytes] = kMaxLocalPlayers;
    Decoded d = decodeAs(input, Direction::PeerToHost);
    CHECK(d.reason == DropReason::BadField);
    CHECK(d.error.find("Input.local_index") != std::string::npos);

    // Welcome: at most 3 more players, none with player 0 or a view of 8.
    Welcome w{11, token(7), 60, 2, 320, 360, {{12, 3}}};
    auto welcome = encode(w);
    REQUIRE(!welcome.empty());
    const size_t count_at = kHeaderBytes + 4 + 16 + 2 + 1 + 4;
    CHECK(welcome[count_at] == 1);
    welcome[count_at] = 4;
    d = decodeAs(welcome, Direction::HostToPeer);
    CHECK(!d.ok);
    CHECK(d.error.find("Welcome.more") != std::string::npos);
    welcome = encode(w);
    welcome[count_at] = 2;  // says 2, carries 1: runs past the payload
    CHECK(!decodeAs(welcome, Direction::HostToPeer).ok);
    welcome = encode(w);
    welcome[count_at + 5] = 8;  // the extra player's view
    d = decodeAs(welcome, Direction::HostToPeer);
    CHECK(d.reason == DropReason::BadField);
    CHECK(d.error.find("view") != std::string::npos);
    w.more = {{0, 1}};
    CHECK(encode(w).empty());
    w.more = {{12, 1}, {13, 2}, {14, 3}, {15, 4}};
    CHECK(encode(w).empty());
}

TEST_CASE(
    "net split peer: one seat per local player, one token, indices only within the connection") {
    SeatTable table(4);
    const Hello two = splitHello("sofa", 2);
    REQUIRE(table.admit(7, two).kind == Admission::Kind::NewSeat);
    seatAll(table, 7, two, 101, token(1));
    REQUIRE(table.admit(9, splitHello("solo", 1)).kind == Admission::Kind::NewSeat);
    seatAll(table, 9, splitHello("solo", 1), 201, token(2));

    REQUIRE(table.seatOf(7, 0) != nullptr);
    REQUIRE(table.seatOf(7, 1) != nullptr);
    CHECK(table.seatOf(7, 0)->player_id == 101);
    CHECK(table.seatOf(7, 1)->player_id == 102);
    CHECK(table.seatOf(7, 0)->view != table.seatOf(7, 1)->view);
    CHECK(table.seatsOf(7).size() == 2);
    // Peer 9 has one player: its index 1 is nobody, not peer 7's second player.
    CHECK(table.seatOf(9, 0)->player_id == 201);
    CHECK(table.seatOf(9, 1) == nullptr);
    CHECK(table.seatOf(9, 3) == nullptr);

    // 3 of 4 seats taken: a peer bringing 2 is refused whole, saying what fits.
    const Admission full = table.admit(11, splitHello("pair", 2));
    CHECK(full.kind == Admission::Kind::Refused);
    CHECK(full.refuse.reason == RefuseReason::Full);
    CHECK(full.refuse.text.find("1 free seat") != std::string::npos);
    CHECK(full.refuse.text.find("brings 2") != std::string::npos);
    CHECK(table.admit(11, splitHello("one", 1)).kind == Admission::Kind::NewSeat);

    // A leave parks both; a rejoin with the one token brings both back, in order.
    CHECK(table.park(7, 1'000'000));
    CHECK(table.seatOf(7, 0) == nullptr);
    CHECK(table.seatOf(7, 1) == nullptr);
    const Admission back = table.admit(12, splitHello("sofa", 2, true, token(1)));
    REQUIRE(back.kind == Admission::Kind::Rejoined);
    CHECK(back.seat->player_id == 101);
    REQUIRE(table.seatOf(12, 1) != nullptr);
    CHECK(table.seatOf(12, 1)->player_id == 102);
    CHECK(table.seatOf(12, 1)->name == "sofa");  // a seat made by addSeat keeps the Hello's
    CHECK(table.playing() == 3);
}

TEST_CASE("net split peer: adopted seats of one machine come back together with its token") {
    // After a migration the new host parks every restored player with the token the old
    // host gave that player's connection: a split-screen peer's players share it.
    SeatTable table(8);
    CHECK(table.addParked(31, "sofa 2", token(4), 0xAB, 0));
    CHECK(table.addParked(30, "sofa", token(4), 0xAB, 0));
    CHECK(table.addParked(40, "solo", token(5), 0xCD, 0));
    CHECK(table.seatOfMachine(0xAB, 0)->player_id == 30);
    CHECK(table.seatOfMachine(0xAB, 1)->player_id == 31);
    CHECK(table.seatOfMachine(0xAB, 2) == nullptr);
    const Admission a = table.admit(5, splitHello("sofa", 2, true, token(4)));
    REQUIRE(a.kind == Admission::Kind::Rejoined);
    CHECK(a.seat->player_id == 30);  // local index = player-id order
    REQUIRE(table.seatOf(5, 1) != nullptr);
    CHECK(table.seatOf(5, 1)->player_id == 31);
    CHECK(table.seatOf(5, 1)->name == "sofa 2");
    CHECK(table.seatOf(5, 2) == nullptr);
    CHECK(table.seatOfPlayer(40)->state == PlayerState::Parked);
}
