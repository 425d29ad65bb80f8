// Wire format, hostile side: every malformed packet is rejected with a reason and an error
// that names the field, counted, and never crashes (DESIGN §9). Offsets below are the
// layout of PROTOCOL.md; the header is 10 bytes.
#include <doctest/doctest.h>

#include <random>

#include "NetTestUtil.h"

using namespace lantern::net;
using namespace lantern::net::test;

namespace {

void put16(std::vector<uint8_t>& b, size_t at, uint16_t v) {
    b[at] = uint8_t(v);
    b[at + 1] = uint8_t(v >> 8);
}

void fixLength(std::vector<uint8_t>& b) {
    put16(b, 8, uint16_t(b.size() - kHeaderBytes));
}

// Decodes as the host does (or the peer, for host->peer types) and counts the drop.
Decoded rejectAs(const std::vector<uint8_t>& bytes, Direction dir, DropReason reason,
                 const char* needle) {
    DropCounters drops;
    Decoded d = decode(bytes, dir, std::nullopt, drops, 0);
    CHECK(!d.ok);
    CHECK_MESSAGE(d.reason == reason, d.error, " (got ", std::string(dropReasonName(d.reason)),
                  ")");
    CHECK_MESSAGE(d.error.find(needle) != std::string::npos, d.error, " lacks ",
                  std::string(needle));
    CHECK(drops[reason] == 1);
    CHECK(drops.total() == 1);
    return d;
}

std::vector<uint8_t> sliceBytes() {
    return encode(sampleSlice());
}

constexpr size_t kP = kHeaderBytes;  // payload offset
// FrameSlice payload offsets.
constexpr size_t kSliceIndex = kP + 13, kSliceCount = kP + 14, kSliceX = kP + 19, kSliceY = kP + 21,
                 kSliceJpegLen = kP + 60;

}  // namespace

TEST_CASE("net protocol reject: short packets, every prefix of every message") {
    for (const Message& m : sampleMessages()) {
        std::vector<uint8_t> bytes = encode(m);
        Direction dir = directionOf(messageType(m));
        for (size_t n = 0; n < bytes.size(); ++n) {
            std::vector<uint8_t> prefix(bytes.begin(), bytes.begin() + std::ptrdiff_t(n));
            rejectAs(prefix, dir, DropReason::Truncated, n < kHeaderBytes ? "header" : "length");
        }
        // A prefix whose header length was fixed up runs out inside a field instead.
        if (bytes.size() > kHeaderBytes + 1) {
            std::vector<uint8_t> cut(bytes.begin(), bytes.end() - 1);
            fixLength(cut);
            Decoded d = decode(cut, dir);
            CHECK(!d.ok);
            CHECK((d.reason == DropReason::BadLength || d.reason == DropReason::BadField));
        }
    }
}

TEST_CASE("net protocol reject: trailing bytes, outside and inside the payload length") {
    for (const Message& m : sampleMessages()) {
        std::vector<uint8_t> bytes = encode(m);
        Direction dir = directionOf(messageType(m));
        bytes.push_back(0);
        rejectAs(bytes, dir, DropReason::TrailingBytes, "after the payload");
        fixLength(bytes);
        // A fixed-size type declaring one byte more is over its maximum before it is parsed.
        if (bytes.size() > receiveRule(uint8_t(messageType(m)))->max_bytes)
            rejectAs(bytes, dir, DropReason::TooLarge, "max");
        else
            rejectAs(bytes, dir, DropReason::TrailingBytes, "left unread");
    }
}

TEST_CASE("net protocol reject: magic, version, type, flags") {
    std::vector<uint8_t> hello = encode(sampleMessages()[0]);
    auto bad = hello;
    bad[0] = 'X';
    rejectAs(bad, Direction::PeerToHost, DropReason::BadMagic, "magic");

    bad = hello;
    put16(bad, 4, 7);
    Decoded d = rejectAs(bad, Direction::PeerToHost, DropReason::BadVersion, "version 7");
    // Both versions are named, and the host still learns it was a Hello to refuse.
    CHECK(d.error.find("speaks " + std::to_string(kProtocolVersion)) != std::string::npos);
    CHECK(d.type == MessageType::Hello);
    CHECK(d.peer_version == 7);

    for (uint8_t type : {uint8_t(0), kMessageTypeCount, uint8_t(200), uint8_t(255)}) {
        bad = hello;
        bad[6] = type;
        rejectAs(bad, Direction::PeerToHost, DropReason::UnknownType, "unknown type");
    }
    bad = hello;
    bad[7] = 0x80;
    rejectAs(bad, Direction::PeerToHost, DropReason::BadFlags, "flags");
}

TEST_CASE("net protocol reject: wrong direction and wrong channel") {
    // A peer cannot send frames, welcomes or rosters to the host, nor a host input.
    rejectAs(sliceBytes(), Direction::PeerToHost, DropReason::WrongDirection, "FrameSlice");
    rejectAs(encode(Welcome{7, token(1), 60, 0, 640, 360}), Direction::PeerToHost,
             DropReason::WrongDirection, "Welcome");
    rejectAs(encode(sampleInput()), Direction::HostToPeer, DropReason::WrongDirection, "Input");
    rejectAs(encode(Hello{kProtocolVersion, "x", 640, 360, 1.5f, false, {}}), Direction::HostToPeer,
             DropReason::WrongDirection, "Hello");
    // Both directions are fine for Ping, Pong and Bye.
    CHECK(decode(encode(Ping{1, 2}), Direction::HostToPeer).ok);
    CHECK(decode(encode(Ping{1, 2}), Direction::PeerToHost).ok);

    DropCounters drops;
    Decoded d = decode(encode(sampleInput()), Direction::PeerToHost, Channel::Frames, drops, 0);
    CHECK(d.reason == DropReason::WrongChannel);
    CHECK(drops[DropReason::WrongChannel] == 1);
}

TEST_CASE("net protocol reject: bad lengths") {
    // Hello.name claims 31 bytes (under its bound) but the payload ends first.
    auto hello = encode(Hello{kProtocolVersion, "ab", 640, 360, 1.5f, false, {}});
    hello[kP + 2] = 31;
    rejectAs(hello, Direction::PeerToHost, DropReason::BadLength, "Hello.name");
    hello[kP + 2] = 200;  // above the 32-byte bound
    rejectAs(hello, Direction::PeerToHost, DropReason::BadLength, "above max 32");

    auto slice = sliceBytes();
    put16(slice, kSliceJpegLen, uint16_t(kMaxSliceJpegBytes + 1));
    rejectAs(slice, Direction::HostToPeer, DropReason::BadLength, "FrameSlice.jpeg");
    put16(slice, kSliceJpegLen, 1000);  // under the bound but past the payload (900 bytes)
    rejectAs(slice, Direction::HostToPeer, DropReason::BadLength, "FrameSlice.jpeg");

    // A slice message above one datagram is refused before any field is read.
    FrameSlice s = sampleSlice();
    s.jpeg = fakeJpeg(kMaxSliceJpegBytes);
    auto big = encode(s);
    big.push_back(0);
    put16(big, kSliceJpegLen, uint16_t(kMaxSliceJpegBytes + 1));
    fixLength(big);
    rejectAs(big, Direction::HostToPeer, DropReason::TooLarge, "max 1160");

    // Roster with more than 8 players.
    auto roster = encode(Roster{{{1, "a", 0, PlayerState::Playing}}});
    roster[kP + 12] = 9;  // after tick u32 and host_machine_id u64
    rejectAs(roster, Direction::HostToPeer, DropReason::BadField, "Roster.players");
}

TEST_CASE("net protocol reject: slice index, count and rectangle") {
    auto slice = sliceBytes();
    slice[kSliceIndex] = slice[kSliceCount];
    rejectAs(slice, Direction::HostToPeer, DropReason::BadField, "FrameSlice.slice_index");
    slice = sliceBytes();
    slice[kSliceIndex] = 0;
    slice[kSliceCount] = 0;
    rejectAs(slice, Direction::HostToPeer, DropReason::BadField, "FrameSlice.slice_count: is 0");

    slice = sliceBytes();  // 640 wide tile at x = 16 runs off a 640 px view
    put16(slice, kSliceX, 16);
    rejectAs(slice, Direction::HostToPeer, DropReason::BadField, "beyond view width");
    slice = sliceBytes();  // y = 352 + 16 rows > 360
    put16(slice, kSliceY, 352);
    rejectAs(slice, Direction::HostToPeer, DropReason::BadField, "beyond view height");
    slice = sliceBytes();
    put16(slice, kSliceY, 50);  // inside, but off the MCU grid: would not decode alone
    rejectAs(slice, Direction::HostToPeer, DropReason::BadField, "grid");

    // The last row may be short: 360 = 22 * 16 + 8.
    FrameSlice s = sampleSlice();
    s.y = 352, s.height = 8;
    CHECK(decode(encode(s), Direction::HostToPeer).ok);
}

TEST_CASE("net protocol reject: out-of-range values") {
    Input in = sampleInput();
    auto bytes = encode(in);
    bytes[kP + 13] = 5;  // count (after local_index u8, sequence u32, peer_time_us u64)
    rejectAs(bytes, Direction::PeerToHost, DropReason::BadField, "Input.count");
    bytes[kP + 13] = 0;
    rejectAs(bytes, Direction::PeerToHost, DropReason::BadField, "Input.count");

    bytes = encode(in);
    bytes[kP + 14 + 12] = 0x08;  // buttons of sample 0: a reserved bit
    rejectAs(bytes, Direction::PeerToHost, DropReason::BadField, "buttons");

    bytes = encode(in);
    uint32_t nan = 0x7FC00000u;  // look_x of sample 0
    for (int i = 0; i < 4; ++i) bytes[kP + 14 + 4 + size_t(i)] = uint8_t(nan >> (8 * i));
    rejectAs(bytes, Direction::PeerToHost, DropReason::BadField, "look_x");

    auto hello = encode(Hello{kProtocolVersion, "a\nb", 640, 360, 1.5f, false, {}});
    CHECK(hello.empty());  // the writer refuses control bytes too
    hello = encode(Hello{kProtocolVersion, "a_b", 640, 360, 1.5f, false, {}});
    hello[kP + 4] = '\n';
    rejectAs(hello, Direction::PeerToHost, DropReason::BadField, "control character");

    auto bye = encode(Bye{ByeReason::Quit});
    bye[kP] = 99;
    rejectAs(bye, Direction::PeerToHost, DropReason::BadField, "Bye.reason");

    // Padding carries nothing: one non-zero byte, or none at all, is refused.
    CHECK(encode(Padding{{}}).empty());
    auto pad = encode(Padding{std::vector<uint8_t>(64, 0)});
    REQUIRE(!pad.empty());
    pad[kP + 2 + 63] = 1;
    rejectAs(pad, Direction::HostToPeer, DropReason::BadField, "Padding.filler");
}

TEST_CASE("net protocol fuzz: 20k random mutations never crash and never smuggle junk") {
    std::mt19937 rng(20261213);
    auto messages = sampleMessages();
    size_t accepted = 0, rejected = 0;
    for (int iter = 0; iter < 20000; ++iter) {
        std::vector<uint8_t> bytes = encode(messages[size_t(iter) % messages.size()]);
        int edits = 1 + int(rng() % 4);
        for (int e = 0; e < edits; ++e) {
            switch (rng() % 5) {
                case 0:
                    bytes[rng() % bytes.size()] ^= uint8_t(1u << (rng() % 8));
                    break;
                case 1:
                    bytes[rng() % bytes.size()] = uint8_t(rng());
                    break;
                case 2:
                    bytes.resize(rng() % (bytes.size() + 1));
                    break;
                case 3:
                    bytes.push_back(uint8_t(rng()));
                    break;
                case 4:
                    if (bytes.size() >= kHeaderBytes) fixLength(bytes);
                    break;
            }
            if (bytes.empty()) bytes.push_back(uint8_t(rng()));
        }
        for (Direction dir : {Direction::PeerToHost, Direction::HostToPeer}) {
            Decoded d = decode(bytes, dir);
            if (!d.ok) {
                ++rejected;
                REQUIRE(d.reason != DropReason::None);
                REQUIRE(!d.error.empty());
                continue;
            }
            ++accepted;
            // Whatever gets through is a message our own writer would produce: in bounds.
            if (d.peer_version == kProtocolVersion) REQUIRE(encode(d.message) == bytes);
        }
    }
    CHECK(rejected > 20000);
    CHECK(accepted > 0);  // some mutations only change values within their bounds
}

TEST_CASE("net protocol authority: only the handshake before Welcome") {
    CHECK(allowedBeforeWelcome(MessageType::Hello, Direction::PeerToHost));
    CHECK(allowedBeforeWelcome(MessageType::Ping, Direction::PeerToHost));
    CHECK(allowedBeforeWelcome(MessageType::Bye, Direction::HostToPeer));
    CHECK(allowedBeforeWelcome(MessageType::Welcome, Direction::HostToPeer));
    CHECK(allowedBeforeWelcome(MessageType::Refuse, Direction::HostToPeer));
    // No input, resize or telemetry from a connection that is not a player yet.
    CHECK(!allowedBeforeWelcome(MessageType::Input, Direction::PeerToHost));
    CHECK(!allowedBeforeWelcome(MessageType::Resize, Direction::PeerToHost));
    CHECK(!allowedBeforeWelcome(MessageType::TelemetrySummary, Direction::PeerToHost));
    CHECK(!allowedBeforeWelcome(MessageType::FrameSlice, Direction::HostToPeer));
    CHECK(!allowedBeforeWelcome(MessageType::Hello, Direction::HostToPeer));
    // Input carries no player id at all: the host applies it to the sender's player (its
    // local_index byte picks among the sender's own players only).
    Input in = sampleInput();
    CHECK(encode(in).size() == kHeaderBytes + 1 + 13 + in.count * 13);
}
