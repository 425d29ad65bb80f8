// SeatTable: admission, authority (a connection finds only its own seat), parking for
// 10 s with a rejoin token, expiry, and input sequences that keep growing across a rejoin.
#include <doctest/doctest.h>

#include "NetTestUtil.h"
#include "net/SeatTable.h"

using namespace lantern::net;

namespace {

Hello hello(const char* name, bool with_token = false, RejoinToken t = {}) {
    Hello h;
    h.name = name;
    h.view_width = 640;
    h.view_height = 360;
    h.aspect = 16.0f / 9.0f;
    h.has_rejoin_token = with_token;
    h.rejoin_token = t;
    return h;
}

Input input(uint32_t newest, uint8_t count, float look) {
    Input in;
    in.sequence = newest;
    in.count = count;
    for (uint8_t i = 0; i < count; ++i) in.samples[i].look_x = look + float(i);
    return in;
}

}  // namespace

TEST_CASE("net seats: each connection finds only its own seat") {
    SeatTable table(2);
    REQUIRE(table.admit(7, hello("a")).kind == Admission::Kind::NewSeat);
    table.addSeat(7, hello("a"), 101, test::token(1));
    REQUIRE(table.admit(9, hello("b")).kind == Admission::Kind::NewSeat);
    table.addSeat(9, hello("b"), 102, test::token(2));
    REQUIRE(table.seatOf(7) != nullptr);
    CHECK(table.seatOf(7)->player_id == 101);
    CHECK(table.seatOf(9)->player_id == 102);
    CHECK(table.seatOf(7)->view != table.seatOf(9)->view);
    CHECK(table.seatOf(8) == nullptr);
    CHECK(table.seatOf(0) == nullptr);
    // A second Hello on one connection is refused; so is a third peer (full).
    CHECK(table.admit(7, hello("a")).kind == Admission::Kind::Refused);
    const Admission full = table.admit(11, hello("c"));
    CHECK(full.kind == Admission::Kind::Refused);
    CHECK(full.refuse.reason == RefuseReason::Full);
    CHECK(full.refuse.text.find("full") != std::string::npos);
}

TEST_CASE("net seats: version mismatch is refused naming both versions") {
    SeatTable table(4);
    Hello h = hello("old");
    h.protocol_version = 7;
    const Admission a = table.admit(3, h);
    CHECK(a.kind == Admission::Kind::Refused);
    CHECK(a.refuse.reason == RefuseReason::VersionMismatch);
    CHECK(a.refuse.text.find('7') != std::string::npos);
    CHECK(a.refuse.text.find(std::to_string(kProtocolVersion)) != std::string::npos);
}

TEST_CASE("net seats: parked 10 s, rejoin with the token gets the same player and view") {
    SeatTable table(2);
    table.admit(7, hello("a"));
    Seat& s = table.addSeat(7, hello("a"), 101, test::token(5));
    const uint8_t view = s.view;
    CHECK(table.park(7, 1'000'000));
    CHECK(table.seatOf(7) == nullptr);  // parked: the old connection steers nothing
    CHECK(table.playing() == 0);
    CHECK(table.expire(10'999'999).empty());
    // A wrong token gets a new seat, not the parked one.
    CHECK(table.admit(8, hello("x", true, test::token(6))).kind == Admission::Kind::NewSeat);
    const Admission back = table.admit(12, hello("a", true, test::token(5)));
    REQUIRE(back.kind == Admission::Kind::Rejoined);
    CHECK(back.seat->player_id == 101);
    CHECK(back.seat->view == view);
    CHECK(table.seatOf(12) == back.seat);
}

TEST_CASE("net seats: a parked seat is removed after 10 s and its token no longer works") {
    SeatTable table(2);
    table.admit(7, hello("a"));
    table.addSeat(7, hello("a"), 101, test::token(5));
    table.park(7, 1'000'000);
    const auto gone = table.expire(11'000'000);
    REQUIRE(gone.size() == 1);
    CHECK(gone[0].player_id == 101);
    CHECK(table.seats().empty());
    CHECK(table.admit(12, hello("a", true, test::token(5))).kind == Admission::Kind::NewSeat);
}

TEST_CASE("net seats: a seat parked after the expiry clock's reading is not removed early") {
    // A split heal's handover parks seats with a clock read inside message handling, and
    // the pump then expires with its own earlier reading: that must not remove them.
    SeatTable table(3);
    REQUIRE(table.addParked(201, "c", test::token(7), 0xC, 5'000'100));
    CHECK(table.expire(5'000'000).empty());
    CHECK(table.expire(14'000'000).empty());  // parked 8.9 s
    REQUIRE(table.seatOfPlayer(201) != nullptr);
    const auto gone = table.expire(15'000'100);  // 10 s
    REQUIRE(gone.size() == 1);
    CHECK(gone[0].player_id == 201);
}

TEST_CASE("net seats: inputs are fresh once, oldest first, and grow across a rejoin") {
    SeatTable table(2);
    table.admit(7, hello("a"));
    Seat& s = table.addSeat(7, hello("a"), 101, test::token(5));
    auto fresh = table.freshInputs(s, input(3, 3, 0.0f));  // 3, 2, 1
    REQUIRE(fresh.size() == 3);
    CHECK(fresh[0].game_sequence == 1);
    CHECK(fresh[2].game_sequence == 3);
    CHECK(fresh[2].sample.look_x == 0.0f);            // samples[0] is the newest
    fresh = table.freshInputs(s, input(5, 4, 0.0f));  // 5..2: only 4 and 5 are new
    REQUIRE(fresh.size() == 2);
    CHECK(fresh[0].game_sequence == 4);
    CHECK(table.freshInputs(s, input(4, 2, 0.0f)).empty());  // late, repeated
    table.park(7, 0);
    const Admission back = table.admit(8, hello("a", true, test::token(5)));
    REQUIRE(back.kind == Admission::Kind::Rejoined);
    back.seat->input_base = 5;  // what the game applied last
    fresh = table.freshInputs(*back.seat, input(1, 1, 0.0f));
    REQUIRE(fresh.size() == 1);
    CHECK(fresh[0].game_sequence == 6);
}

TEST_CASE("net seats: a token of a seat still held takes the seat over from the old connection") {
    SeatTable table(4);
    REQUIRE(table.admit(7, hello("a")).kind == Admission::Kind::NewSeat);
    Hello first = hello("a");
    first.machine_id = 0xA1;
    table.addSeat(7, first, 101, test::token(1));
    // The peer's link dropped and it came back before the host timed the old one out.
    Hello back = hello("a", true, test::token(1));
    back.machine_id = 0xA1;
    const Admission a = table.admit(12, back);
    REQUIRE(a.kind == Admission::Kind::TookOver);
    CHECK(a.previous == 7);
    CHECK(a.seat->player_id == 101);
    CHECK(table.seatOf(12) == a.seat);
    CHECK(table.seatOf(7) == nullptr);  // the old connection owns nothing now
    CHECK(!table.park(7, 5));           // so its drop parks nothing
    CHECK(table.seats().size() == 1);
    CHECK(table.seatOfMachine(0xA1) == table.seatOf(12));
}

TEST_CASE("net seats: adopted players wait parked for their machine's token") {
    SeatTable table(3);
    CHECK(table.addParked(5, "restored", test::token(9), 0xB2, 1'000'000));
    CHECK(!table.addParked(5, "twice", test::token(8), 0xB2, 1'000'000));  // one seat a player
    REQUIRE(table.seatOfPlayer(5) != nullptr);
    CHECK(table.seatOfPlayer(5)->state == PlayerState::Parked);
    CHECK(table.seatOfMachine(0xB2) == table.seatOfPlayer(5));
    // Its machine comes back with the token the old host gave it: the same player.
    Hello h = hello("restored", true, test::token(9));
    h.machine_id = 0xB2;
    const Admission a = table.admit(4, h);
    REQUIRE(a.kind == Admission::Kind::Rejoined);
    CHECK(a.seat->player_id == 5);
    // Nobody comes for another one: removed after the parking time.
    CHECK(table.addParked(6, "gone", test::token(7), 0xC3, 1'000'000));
    CHECK(table.expire(1'000'000 + kParkedSeatUs - 1).empty());
    const auto gone = table.expire(1'000'000 + kParkedSeatUs);
    REQUIRE(gone.size() == 1);
    CHECK(gone[0].player_id == 6);
    // The table's bound holds for adopted seats too.
    CHECK(table.addParked(7, "a", test::token(1), 1, 0));
    CHECK(table.addParked(8, "b", test::token(2), 2, 0));
    CHECK(!table.addParked(9, "c", test::token(3), 3, 0));
}
