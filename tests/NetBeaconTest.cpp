// Discovery beacon: the layout of PROTOCOL.md "Discovery and election" byte for byte, every
// rejection with its reason and the field it names, and random bytes that never crash.
#include <doctest/doctest.h>

#include <random>

#include "net/Beacon.h"
#include "net/Utf8.h"

using namespace lantern::net;

namespace {

Beacon sampleBeacon(BeaconRole role = BeaconRole::Host) {
    Beacon b;
    b.session = "friday";
    b.machine_id = 0x1122334455667788ull;
    b.display_name = "Zoë";
    b.score = 4321;
    b.term = 7;
    b.role = role;
    b.host_port = role == BeaconRole::Host ? 47300 : 0;
    b.following = role == BeaconRole::Peer ? 0x99ull : 0;
    b.roster_hash = 0xA1B2C3D4E5F60718ull;
    b.player_count = 2;
    return b;
}

void put16(std::vector<uint8_t>& b, size_t at, uint16_t v) {
    b[at] = uint8_t(v);
    b[at + 1] = uint8_t(v >> 8);
}

DecodedBeacon rejected(const std::vector<uint8_t>& bytes, DropReason reason, const char* needle) {
    DecodedBeacon d = decodeBeacon(bytes);
    CHECK(!d.ok);
    CHECK_MESSAGE(d.reason == reason, d.error, " (got ", dropReasonName(d.reason), ")");
    CHECK_MESSAGE(d.error.find(needle) != std::string::npos, d.error, " lacks ", needle);
    return d;
}

// A beacon whose fields break a rule: encodeBeacon refuses it, and the same bytes written
// by hand are refused by decodeBeacon naming the field.
void fieldRejected(Beacon b, const char* field) {
    CAPTURE(field);
    CHECK(encodeBeacon(b).empty());
    Writer w;
    uint32_t magic = kBeaconMagic;
    uint16_t version = kProtocolVersion;
    w.u32(magic, "magic");
    w.u16(version, "version");
    // Writer checks would stop at the first broken rule; write the raw fields instead.
    w.u64(b.machine_id, "");
    uint8_t role = uint8_t(b.role);
    w.u8(role, "");
    w.u32(b.term, "");
    w.u32(b.score, "");
    w.u16(b.host_port, "");
    w.u64(b.following, "");
    w.u64(b.roster_hash, "");
    w.u8(b.player_count, "");
    for (std::string* s : {&b.session, &b.display_name}) {
        uint8_t n = uint8_t(s->size());
        w.u8(n, "");
        w.bytes().insert(w.bytes().end(), s->begin(), s->end());
    }
    DecodedBeacon d = decodeBeacon(w.bytes());
    CHECK(!d.ok);
    CHECK_MESSAGE(d.error.find(std::string("beacon.") + field) == 0, d.error);
}

}  // namespace

TEST_CASE("net Beacon: every role round-trips, layout as PROTOCOL.md") {
    for (BeaconRole role :
         {BeaconRole::Discovering, BeaconRole::Electing, BeaconRole::Host, BeaconRole::Peer}) {
        CAPTURE(beaconRoleName(role));
        const Beacon b = sampleBeacon(role);
        const std::vector<uint8_t> bytes = encodeBeacon(b);
        REQUIRE(bytes.size() == kMinBeaconBytes + b.session.size() + b.display_name.size());
        CHECK(std::string(bytes.begin(), bytes.begin() + 4) == "LNBC");
        CHECK((bytes[4] | bytes[5] << 8) == kProtocolVersion);
        CHECK(bytes[6] == 0x88);  // machine_id, little-endian
        CHECK(bytes[13] == 0x11);
        CHECK(bytes[14] == uint8_t(role));
        CHECK(bytes[15] == 7);                        // term
        CHECK((bytes[19] | bytes[20] << 8) == 4321);  // score
        CHECK((bytes[23] | bytes[24] << 8) == b.host_port);
        CHECK(bytes[25] == (role == BeaconRole::Peer ? 0x99 : 0));  // following
        CHECK(bytes[33] == 0x18);                                   // roster_hash
        CHECK(bytes[41] == 2);                                      // player_count
        CHECK(bytes[42] == 6);                                      // session length
        CHECK(std::string(bytes.begin() + 43, bytes.begin() + 49) == "friday");
        CHECK(bytes[49] == 4);  // "Zoë" is 4 bytes of UTF-8
        const DecodedBeacon d = decodeBeacon(bytes);
        REQUIRE_MESSAGE(d.ok, d.error);
        CHECK(d.beacon == b);
        CHECK(d.peer_version == kProtocolVersion);
        CHECK(encodeBeacon(d.beacon) == bytes);
    }
}

TEST_CASE("net Beacon: the largest beacon is 108 bytes and the magic differs from ENet's") {
    Beacon b = sampleBeacon();
    b.session = std::string(kMaxNameBytes, 's');
    b.display_name = std::string(kMaxNameBytes, 'n');
    b.term = kMaxTerm;
    const std::vector<uint8_t> bytes = encodeBeacon(b);
    CHECK(bytes.size() == kMaxBeaconBytes);
    CHECK(kMaxBeaconBytes == 108);
    CHECK(decodeBeacon(bytes).ok);
    CHECK(kBeaconMagic != kMagic);
    // An ENet message sent to the discovery port by mistake is not a beacon.
    std::vector<uint8_t> enet = bytes;
    enet[2] = 'T', enet[3] = 'N';
    rejected(enet, DropReason::BadMagic, "magic");
}

TEST_CASE("net Beacon reject: truncated, every prefix") {
    const std::vector<uint8_t> bytes = encodeBeacon(sampleBeacon());
    for (size_t n = 0; n < bytes.size(); ++n) {
        CAPTURE(n);
        const std::vector<uint8_t> prefix(bytes.begin(), bytes.begin() + std::ptrdiff_t(n));
        if (n < kBeaconHeaderBytes)
            rejected(prefix, DropReason::Truncated, "need 6");
        else if (n < kMinBeaconBytes)
            rejected(prefix, DropReason::Truncated, "need at least 44");
        else  // the fixed part is there; a text runs past the end
            rejected(prefix, DropReason::BadLength, "needs");
    }
}

TEST_CASE("net Beacon reject: bad magic, other versions named, too large, trailing bytes") {
    const std::vector<uint8_t> good = encodeBeacon(sampleBeacon());
    std::vector<uint8_t> b = good;
    b[0] = 'X';
    rejected(b, DropReason::BadMagic, "bad magic");
    for (uint16_t version : {uint16_t(0), uint16_t(kProtocolVersion + 1), uint16_t(0xFFFF)}) {
        b = good;
        put16(b, 4, version);
        const DecodedBeacon d = rejected(b, DropReason::BadVersion,
                                         ("protocol version " + std::to_string(version)).c_str());
        CHECK(d.error.find("this build speaks " + std::to_string(kProtocolVersion)) !=
              std::string::npos);
        CHECK(d.peer_version == version);
    }
    // A later version may be longer: the version is refused before the size.
    b = good;
    put16(b, 4, kProtocolVersion + 1);
    b.resize(500, 0);
    rejected(b, DropReason::BadVersion,
             ("version " + std::to_string(kProtocolVersion + 1)).c_str());
    b = good;
    b.push_back(0);
    rejected(b, DropReason::TrailingBytes, "1 bytes left unread");
    b = good;
    b.resize(kMaxBeaconBytes + 1, 0);
    rejected(b, DropReason::TooLarge, "max 108");
}

TEST_CASE("net Beacon reject: text lengths above 32 or past the end") {
    const std::vector<uint8_t> good = encodeBeacon(sampleBeacon());
    std::vector<uint8_t> b = good;
    b[42] = 33;  // session length
    rejected(b, DropReason::BadLength, "session: length 33 above max 32");
    b = good;
    b[42] = 30;  // within the bound, past the datagram
    rejected(b, DropReason::BadLength, "session");
    b = good;
    b[49] = 5;  // display_name one byte longer than what is there
    rejected(b, DropReason::BadLength, "display_name");
    b = good;
    b[49] = 200;
    rejected(b, DropReason::BadLength, "display_name: length 200 above max 32");
}

TEST_CASE("net Beacon reject: invalid UTF-8 and control bytes in names") {
    const char* bad_utf8[] = {
        "\xC3\x28",          // a lead byte followed by ASCII
        "\xC0\xAF",          // overlong '/'
        "\xE0\x80\xAF",      // overlong, three bytes
        "\xED\xA0\x80",      // UTF-16 surrogate
        "\xF4\x90\x80\x80",  // above U+10FFFF
        "\xF8\x88\x80\x80",  // five-byte lead
        "ab\xE2\x82",        // cut short at the end
        "\x80",              // lone continuation
    };
    for (const char* text : bad_utf8) {
        CAPTURE(std::string(text));
        CHECK(checkUtf8(text).has_value());
        Beacon b = sampleBeacon();
        b.session = text;
        fieldRejected(b, "session: invalid UTF-8 at byte");
        b = sampleBeacon();
        b.display_name = text;
        fieldRejected(b, "display_name: invalid UTF-8 at byte");
    }
    for (const char* text : {"\x1b[31mred", "line\nbreak", "del\x7f", "nul"}) {
        Beacon b = sampleBeacon();
        b.display_name = text;
        if (b.display_name == "nul") b.display_name.push_back('\0');
        fieldRejected(b, "display_name: control character U+");
    }
    for (const char* text :
         {"plain", "Zoë", "日本語", "🎮 game", "\xEF\xBF\xBD", "\xF4\x8F\xBF\xBF"})
        CHECK_MESSAGE(!checkText(text).has_value(), text);
}

TEST_CASE("net Beacon reject: each field out of its range names it") {
    Beacon b = sampleBeacon();
    b.machine_id = 0;
    fieldRejected(b, "machine_id: is 0");
    b = sampleBeacon();
    b.role = BeaconRole(4);
    fieldRejected(b, "role: unknown enum value");
    b = sampleBeacon();
    b.term = kMaxTerm + 1;
    fieldRejected(b, "term: above");
    b = sampleBeacon();
    b.term = 0;
    fieldRejected(b, "term: is 0 for a host");
    b = sampleBeacon();
    b.host_port = 0;
    fieldRejected(b, "host_port: is 0 for a host");
    b = sampleBeacon(BeaconRole::Electing);
    b.host_port = 47300;
    fieldRejected(b, "host_port: set, not a host");
    b = sampleBeacon(BeaconRole::Peer);
    b.following = 0;
    fieldRejected(b, "following: is 0 for a peer");
    b = sampleBeacon(BeaconRole::Discovering);
    b.following = 5;
    fieldRejected(b, "following: set, not a peer");
    b = sampleBeacon(BeaconRole::Peer);
    b.following = b.machine_id;
    fieldRejected(b, "following: is the sender itself");
    b = sampleBeacon();
    b.player_count = 9;
    fieldRejected(b, "player_count: above 8");
    b = sampleBeacon();
    b.session.clear();
    fieldRejected(b, "session: empty");
    b = sampleBeacon();
    b.display_name.clear();  // a display name may be empty
    CHECK(decodeBeacon(encodeBeacon(b)).ok);
}

TEST_CASE("net Beacon fuzz: random and mutated bytes never crash, accepted ones re-encode") {
    std::mt19937_64 rng(20240611);
    const std::vector<uint8_t> good = encodeBeacon(sampleBeacon(BeaconRole::Peer));
    size_t accepted = 0;
    for (int i = 0; i < 40000; ++i) {
        std::vector<uint8_t> b;
        if (i % 2 == 0) {
            // Random length and bytes, half of them behind a valid magic and version.
            b.resize(size_t(rng() % 160));
            for (uint8_t& c : b) c = uint8_t(rng());
            if (i % 4 == 0 && b.size() >= kBeaconHeaderBytes)
                std::copy(good.begin(), good.begin() + kBeaconHeaderBytes, b.begin());
        } else {
            b = good;
            const int edits = 1 + int(rng() % 4);
            for (int k = 0; k < edits; ++k) {
                const size_t at = size_t(rng() % b.size());
                switch (rng() % 3) {
                    case 0:
                        b[at] = uint8_t(rng());
                        break;
                    case 1:
                        b.insert(b.begin() + std::ptrdiff_t(at), uint8_t(rng()));
                        break;
                    default:
                        if (b.size() > 1) b.erase(b.begin() + std::ptrdiff_t(at));
                }
            }
        }
        const DecodedBeacon d = decodeBeacon(b);
        if (!d.ok) {
            CHECK(d.reason != DropReason::None);
            CHECK(d.error.rfind("beacon", 0) == 0);
            continue;
        }
        ++accepted;
        CHECK(encodeBeacon(d.beacon) == b);
    }
    CHECK(accepted > 0);  // mutations that only touch free fields stay valid
}
