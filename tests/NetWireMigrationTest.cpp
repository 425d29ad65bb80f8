// Migration on the wire (PROTOCOL.md, "Migration"): a real game snapshot cut into
// SnapshotChunks and put back together, every chunk rule, the bounds of SeatTokens,
// Handover and the machine ids in Hello and Roster, and every row under the transport's
// packet bound.
#include <doctest/doctest.h>

#include "NetTestUtil.h"
#include "game/Simulation.h"
#include "net/SnapshotChunks.h"
#include "net/Transport.h"

using namespace lantern;
using namespace lantern::net;
using namespace lantern::net::test;

namespace {

std::vector<uint8_t> bytesOf(size_t n) {
    std::vector<uint8_t> b(n);
    for (size_t i = 0; i < n; ++i) b[i] = uint8_t(i * 13 + 5);
    return b;
}

Decoded decodeControl(const Message& m, Direction d = Direction::HostToPeer) {
    return decode(encode(m), d, Channel::Control);
}

}  // namespace

TEST_CASE("net wire migration: a real snapshot travels in chunks and restores the same game") {
    game::Simulation sim;
    for (int i = 0; i < 8; ++i) sim.joinPlayer("player " + std::to_string(i));
    for (int t = 0; t < 120; ++t) sim.tick();
    const std::vector<uint8_t> snapshot = sim.saveSnapshot();
    CAPTURE(snapshot.size());
    CHECK(snapshot.size() > kSnapshotChunkBytes);  // more than one chunk: the point of chunks
    CHECK(snapshot.size() <= kMaxSnapshotBytes);
    const auto chunks = chunkSnapshot(uint32_t(sim.tickCount()), snapshot);
    REQUIRE(chunks.size() == (snapshot.size() + kSnapshotChunkBytes - 1) / kSnapshotChunkBytes);
    SnapshotAssembler assembler;
    for (size_t i = 0; i < chunks.size(); ++i) {
        // Each chunk survives the wire on its own.
        const Decoded d = decodeControl(chunks[i]);
        REQUIRE_MESSAGE(d.ok, d.error);
        const auto verdict = assembler.add(std::get<SnapshotChunk>(d.message));
        CHECK(verdict == (i + 1 == chunks.size() ? SnapshotAssembler::Verdict::Complete
                                                 : SnapshotAssembler::Verdict::Partial));
    }
    REQUIRE(assembler.hasSnapshot());
    CHECK(assembler.latest() == snapshot);
    CHECK(assembler.latestId() == sim.tickCount());
    game::Simulation other;
    REQUIRE(other.restoreSnapshot(assembler.latest()).ok());
    CHECK(other.stateHash() == sim.stateHash());
}

TEST_CASE("net wire migration: chunk sizes are fixed by the index and the total") {
    const auto chunks = chunkSnapshot(7, bytesOf(5000));
    REQUIRE(chunks.size() == 3);
    CHECK(chunks[0].data.size() == 2048);
    CHECK(chunks[1].data.size() == 2048);
    CHECK(chunks[2].data.size() == 904);
    CHECK(chunkSnapshot(7, bytesOf(kMaxSnapshotBytes)).size() == kMaxSnapshotChunks);
    CHECK(chunkSnapshot(7, bytesOf(kMaxSnapshotBytes + 1)).empty());
    CHECK(chunkSnapshot(7, {}).empty());
    // The decoder refuses every chunk that breaks the rule, naming the field.
    SnapshotChunk c = chunks[1];
    c.chunk_count = 4;
    CHECK(decodeControl(c).error.empty() == false);
    CHECK(encode(c).empty());  // and our own writer never sends one
    c = chunks[2];
    c.data.push_back(1);
    CHECK(encode(c).empty());
    c = chunks[0];
    c.total_bytes = 0;
    CHECK(encode(c).empty());
    c = chunks[0];
    c.total_bytes = kMaxSnapshotBytes + 1;
    CHECK(encode(c).empty());
    // Bytes from a peer that lies: the reader says why.
    std::vector<uint8_t> wire = encode(chunks[1]);
    wire[kHeaderBytes + 9] = 2;  // chunk_count 2 for a 5000-byte snapshot
    const Decoded bad = decode(wire, Direction::HostToPeer, Channel::Control);
    CHECK(!bad.ok);
    CHECK(bad.reason == DropReason::BadField);
    CHECK(bad.error.find("SnapshotChunk.chunk_count") != std::string::npos);
}

TEST_CASE("net wire migration: the assembler keeps only whole snapshots in order") {
    const auto a = chunkSnapshot(10, bytesOf(5000));
    const auto b = chunkSnapshot(11, bytesOf(3000));
    SnapshotAssembler s;
    // A chunk without its first one.
    CHECK(s.add(a[1]) == SnapshotAssembler::Verdict::Refused);
    CHECK(s.error().find("without its first chunk") != std::string::npos);
    CHECK(s.add(a[0]) == SnapshotAssembler::Verdict::Partial);
    // A chunk out of order abandons the unfinished one.
    CHECK(s.add(a[2]) == SnapshotAssembler::Verdict::Refused);
    CHECK(!s.hasSnapshot());
    // A newer snapshot's first chunk starts over; the old one is dropped.
    CHECK(s.add(a[0]) == SnapshotAssembler::Verdict::Partial);
    CHECK(s.add(b[0]) == SnapshotAssembler::Verdict::Partial);
    CHECK(s.add(a[1]) == SnapshotAssembler::Verdict::Refused);  // not b's
    CHECK(s.add(b[0]) == SnapshotAssembler::Verdict::Partial);
    CHECK(s.add(b[1]) == SnapshotAssembler::Verdict::Complete);
    CHECK(s.latestId() == 11);
    CHECK(s.latest() == bytesOf(3000));
    CHECK(s.completed() == 1);
    CHECK(s.refused() == 3);
    // The last complete one stays while the next is built.
    CHECK(s.add(a[0]) == SnapshotAssembler::Verdict::Partial);
    CHECK(s.latestId() == 11);
}

TEST_CASE("net wire migration: seat tokens, handover and machine ids keep their bounds") {
    // SeatTokens: tokens only for the standby.
    CHECK(encode(SeatTokens{false, {{7, token(1)}}}).empty());
    CHECK(decodeControl(SeatTokens{false, {}}).ok);
    std::vector<uint8_t> wire = encode(SeatTokens{true, {{7, token(1)}}});
    wire[kHeaderBytes] = 0;  // standby 0 with a seat
    Decoded d = decode(wire, Direction::HostToPeer, Channel::Control);
    CHECK(!d.ok);
    CHECK(d.error.find("SeatTokens.seats") != std::string::npos);
    // Handover: peer to host only, at least one player, at most 8.
    const Handover h{{{0x77ull, 0, "tablet", 12, token(5)}}};
    CHECK(decode(encode(h), Direction::PeerToHost, Channel::Control).ok);
    CHECK(decode(encode(h), Direction::HostToPeer, Channel::Control).reason ==
          DropReason::WrongDirection);
    CHECK(encode(Handover{}).empty());
    Handover nine;
    nine.players.assign(kMaxPlayers + 1, h.players[0]);
    CHECK(encode(nine).empty());
    Handover zero = h;
    zero.players[0].machine_id = 0;
    CHECK(encode(zero).empty());
    // Hello and Roster name machines, never machine 0.
    Hello hello{kProtocolVersion, "a", 640, 360, 1.5f, false, {}, 0, 0};
    CHECK(encode(hello).empty());
    hello.machine_id = 5;
    d = decode(encode(hello), Direction::PeerToHost, Channel::Control);
    REQUIRE(d.ok);
    CHECK(std::get<Hello>(d.message).machine_id == 5);
    Roster r{{{1, "a", 0, PlayerState::Playing, 3, 0}}, 9, 3};
    CHECK(decodeControl(r).ok);
    r.players[0].view = 8;
    CHECK(encode(r).empty());
    r.players[0].view = 0;
    r.host_machine_id = 0;
    CHECK(encode(r).empty());
}

TEST_CASE("net wire migration: every message fits the transport's packet bound") {
    // The snapshot travels in chunks precisely so that this bound need not move.
    for (uint8_t t = 1; t < kMessageTypeCount; ++t) {
        const ReceiveRule* rule = receiveRule(t);
        REQUIRE(rule != nullptr);
        CAPTURE(rule->name);
        CHECK(rule->max_bytes <= kDefaultMaxPacketBytes);
    }
}
