// Wire format: every message survives encode -> decode unchanged, the receive table and the
// serialize functions agree on sizes, and FrameSlices fit one datagram.
#include <doctest/doctest.h>

#include <fstream>
#include <sstream>

#include "NetTestUtil.h"

using namespace lantern::net;
using namespace lantern::net::test;

TEST_CASE("net wire: every message round-trips unchanged") {
    auto messages = sampleMessages();
    REQUIRE(messages.size() == kMessageTypeCount - 1);
    for (const Message& m : messages) {
        MessageType type = messageType(m);
        const ReceiveRule* rule = receiveRule(uint8_t(type));
        REQUIRE(rule != nullptr);
        CAPTURE(rule->name);
        std::vector<uint8_t> bytes = encode(m);
        REQUIRE(!bytes.empty());
        // Framing: magic 'LNTN', version, type, flags, payload length, little-endian.
        CHECK(bytes[0] == 'L');
        CHECK(bytes[1] == 'N');
        CHECK(bytes[2] == 'T');
        CHECK(bytes[3] == 'N');
        CHECK(bytes[4] == (kProtocolVersion & 0xFF));
        CHECK(bytes[5] == (kProtocolVersion >> 8));
        CHECK(bytes[6] == uint8_t(type));
        CHECK(bytes[7] == 0);
        CHECK(size_t(bytes[8] | bytes[9] << 8) == bytes.size() - kHeaderBytes);

        Decoded d = decode(bytes, directionOf(type), rule->channel);
        REQUIRE_MESSAGE(d.ok, d.error);
        CHECK(d.type == type);
        CHECK(d.reason == DropReason::None);
        CHECK(d.peer_version == kProtocolVersion);
        CHECK(d.message == m);
        // The same bytes again: decoding is deterministic and re-encodes identically.
        CHECK(encode(d.message) == bytes);
    }
}

TEST_CASE("net wire: maximal messages fit the receive table and one datagram") {
    for (const Message& m : maximalMessages()) {
        const ReceiveRule* rule = receiveRule(uint8_t(messageType(m)));
        CAPTURE(rule->name);
        std::vector<uint8_t> bytes = encode(m);
        REQUIRE(!bytes.empty());
        // The table's maximum is exact: a looser one would accept oversized junk.
        CHECK(bytes.size() == rule->max_bytes);
        CHECK(decode(bytes, directionOf(rule->type), rule->channel).ok);
        // Everything except the reliable control channel must fit one datagram with ENet's
        // and the AEAD's overhead, or ENet would fragment it (PROTOCOL.md, "Channels").
        if (rule->channel != Channel::Control)
            CHECK(bytes.size() + kEnetOverheadBytes + kAeadOverheadBytes <= kDatagramBytes);
    }
    FrameSlice s = sampleSlice();
    s.jpeg = fakeJpeg(kMaxSliceJpegBytes);
    CHECK(encode(s).size() == kMaxSliceMessageBytes);
}

TEST_CASE("net wire: Input samples repeat the last inputs newest first") {
    Input in = sampleInput();
    Decoded d = decode(encode(in), Direction::PeerToHost, Channel::Input);
    REQUIRE(d.ok);
    const Input& got = std::get<Input>(d.message);
    CHECK(got.count == 3);
    CHECK(got.sequence == 42);
    CHECK(got.samples[0].buttons == kButtonJump);
    CHECK(moveFromWire(got.samples[0].move_x) == doctest::Approx(0.5f).epsilon(1e-4));
    CHECK(moveFromWire(got.samples[0].move_y) == -1.0f);
    // Unused slots are not on the wire, so they come back zeroed.
    CHECK(got.samples[3] == InputSample{});
    CHECK(moveToWire(2.0f) == kMoveScale);
    CHECK(moveToWire(-7.0f) == -kMoveScale);
    CHECK(moveToWire(std::nanf("")) == 0);
}

TEST_CASE("net wire: encode refuses messages that break their own bounds") {
    Hello h{kProtocolVersion, std::string(kMaxNameBytes + 1, 'x'), 640, 360, 1.7f, false, {}};
    CHECK(encode(h).empty());
    FrameSlice s = sampleSlice();
    s.jpeg = fakeJpeg(kMaxSliceJpegBytes + 1);
    CHECK(encode(s).empty());
    s = sampleSlice();
    s.slice_index = s.slice_count;
    CHECK(encode(s).empty());
    Roster r;
    r.players.assign(kMaxPlayers + 1, RosterEntry{1, "a", 0, PlayerState::Playing});
    CHECK(encode(r).empty());
    CHECK(encode(Welcome{0, {}, 60, 0, 640, 360}).empty());
}

TEST_CASE("net wire: Refuse from another protocol version is still readable") {
    // A host of version 9 refuses us; its Refuse layout is frozen, so we learn why.
    std::vector<uint8_t> bytes = encode(Refuse{RefuseReason::VersionMismatch, 9, "host speaks 9"});
    bytes[4] = 9;
    Decoded d = decode(bytes, Direction::HostToPeer, Channel::Control);
    REQUIRE_MESSAGE(d.ok, d.error);
    CHECK(d.peer_version == 9);
    CHECK(std::get<Refuse>(d.message).host_version == 9);
    CHECK(std::get<Refuse>(d.message).text == "host speaks 9");
}

TEST_CASE("net wire: drop counters count by reason and rate-limit logging") {
    DropCounters drops;
    std::vector<uint8_t> junk = {1, 2, 3};
    CHECK(!decode(junk, Direction::PeerToHost, std::nullopt, drops, 5'000'000).ok);
    CHECK(drops[DropReason::Truncated] == 1);
    CHECK(drops.total() == 1);
    // Logged at most once per second, whatever the flood.
    CHECK(!drops.record(DropReason::BadMagic, 5'500'000));
    CHECK(drops.record(DropReason::BadMagic, 6'000'000));
    CHECK(drops[DropReason::BadMagic] == 2);
    CHECK(drops.total() == 3);
    CHECK(std::string(dropReasonName(DropReason::WrongDirection)) == "wrong_direction");
}

// The cells of a markdown table row "| a | b |", trimmed; empty for other lines.
std::vector<std::string> tableCells(const std::string& line) {
    std::vector<std::string> cells;
    if (line.size() < 2 || line.front() != '|' || line.back() != '|') return cells;
    std::istringstream in(line.substr(1));
    for (std::string cell; std::getline(in, cell, '|');) {
        size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
        cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
    }
    return cells;
}

TEST_CASE("net wire: PROTOCOL.md's receive table matches the code") {
    // The spec is normative; this keeps its numbers from drifting from the code's table.
    std::ifstream in(std::string(LANTERN_SOURCE_DIR) + "/net/PROTOCOL.md");
    REQUIRE(in);
    int rows = 0;
    for (std::string line; std::getline(in, line);) {
        auto c = tableCells(line);
        bool is_row = c.size() == 5 && !c[0].empty() && std::isdigit(uint8_t(c[0][0])) &&
                      (c[2] == "either" || c[2] == "peer→host" || c[2] == "host→peer");
        if (!is_row) continue;
        const ReceiveRule* rule = receiveRule(uint8_t(std::stoi(c[0])));
        REQUIRE(rule != nullptr);
        CHECK(c[1] == rule->name);
        Direction dir = c[2] == "either"      ? Direction::Either
                        : c[2] == "peer→host" ? Direction::PeerToHost
                                              : Direction::HostToPeer;
        CHECK(dir == rule->direction);
        CHECK(std::stoi(c[3]) == int(rule->channel));
        CHECK(size_t(std::stoul(c[4])) == rule->max_bytes);
        ++rows;
    }
    CHECK(rows == kMessageTypeCount - 1);
}
