// net/Utf8 and the wire's text fields: strict UTF-8 (no overlong forms, no surrogates,
// nothing past U+10FFFF, no split characters), no control characters, and byte cuts that
// keep characters whole (PROTOCOL.md, "Framing": text).
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "NetTestUtil.h"
#include "net/Utf8.h"

using namespace lantern::net;
using namespace lantern::net::test;

namespace {

// The Hello carrying `name` as raw bytes, header length fixed up: what a hostile peer can
// put on the wire without going through Writer's checks.
std::vector<uint8_t> helloWithName(const std::string& name) {
    std::vector<uint8_t> b = encode(Hello{kProtocolVersion, "", 640, 360, 1.5f, false, {}});
    REQUIRE(!b.empty());
    const size_t at = kHeaderBytes + 2;  // protocol_version, then the name's length byte
    REQUIRE(b[at] == 0);
    b[at] = uint8_t(name.size());
    b.insert(b.begin() + std::ptrdiff_t(at + 1), name.begin(), name.end());
    const size_t payload = b.size() - kHeaderBytes;
    b[8] = uint8_t(payload);
    b[9] = uint8_t(payload >> 8);
    return b;
}

}  // namespace

TEST_CASE("net utf8: valid text of every length class is accepted and round-trips the wire") {
    const std::vector<std::string> names = {
        "",
        "plain",
        "Zoë",
        "日本語",
        "🦊 fox",
        "\xC2\xA0",
        "\xEF\xBF\xBD",
        "\xF4\x8F\xBF\xBF" /* U+10FFFF */,
        std::string(kMaxNameBytes, 'n'),
    };
    for (const std::string& name : names) {
        CAPTURE(name);
        CHECK(!checkUtf8(name));
        CHECK(!checkText(name));
        Hello hello{kProtocolVersion, name, 640, 360, 1.5f, false, {}};
        const auto bytes = encode(hello);
        REQUIRE(!bytes.empty());
        Decoded d = decode(bytes, Direction::PeerToHost);
        REQUIRE_MESSAGE(d.ok, d.error);
        CHECK(std::get<Hello>(d.message).name == name);
    }
}

TEST_CASE("net utf8: split characters overlong forms surrogates and controls are refused") {
    struct Bad {
        std::string bytes;
        const char* reason;
    };
    const std::vector<Bad> bad = {
        {"ab\xC3", "truncated sequence"},           // a 2-byte character cut after its lead
        {"\xE6\x97", "truncated sequence"},         // a 3-byte character cut in two
        {"\xF0\x9F\xA6", "truncated sequence"},     // a 4-byte character cut in three
        {"a\x80z", "stray continuation byte"},      // a continuation with no lead
        {"\xC0\xAF", "overlong encoding"},          // '/' in two bytes
        {"\xC1\xBF", "overlong encoding"},          // U+007F in two bytes
        {"\xE0\x80\xAF", "overlong encoding"},      // '/' in three bytes
        {"\xF0\x80\x80\xAF", "overlong encoding"},  // '/' in four bytes
        {"\xED\xA0\x80", "UTF-16 surrogate"},       // U+D800
        {"\xED\xBF\xBF", "UTF-16 surrogate"},       // U+DFFF
        {"\xF4\x90\x80\x80", "above U+10FFFF"},     // U+110000
        {"\xF8\x88\x80\x80\x80", "byte not used in UTF-8"},
        {"\xFF", "byte not used in UTF-8"},
    };
    for (const Bad& b : bad) {
        CAPTURE(b.bytes);
        const auto e = checkUtf8(b.bytes);
        REQUIRE(e);
        CHECK(std::string(e->reason) == b.reason);
        CHECK(describe(*e).find("invalid UTF-8") != std::string::npos);
        // On the wire: dropped as a bad field, naming the field, never smuggled through.
        DropCounters drops;
        Decoded d = decode(helloWithName(b.bytes), Direction::PeerToHost, std::nullopt, drops, 0);
        CHECK(!d.ok);
        CHECK(d.reason == DropReason::BadField);
        CHECK_MESSAGE(d.error.find("Hello.name") != std::string::npos, d.error);
        CHECK(drops.total() == 1);
        // And the writer refuses to send it.
        CHECK(encode(Hello{kProtocolVersion, b.bytes, 640, 360, 1.5f, false, {}}).empty());
    }
    CHECK(checkUtf8("ab\xC3")->offset == 2);
    // Control characters: valid UTF-8, refused as text (C0, DEL, C1; ESC starts terminal
    // escapes, U+009B is the one-byte CSI).
    for (const std::string& s :
         {std::string("a\tb"), std::string("line\n"), std::string("\x1B[2J"),
          std::string("del\x7F"), std::string("csi\xC2\x9B"), std::string("nul\0x", 5)}) {
        CAPTURE(s);
        CHECK(!checkUtf8(s));
        const auto e = checkText(s);
        REQUIRE(e);
        CHECK(describe(*e).find("control character U+") != std::string::npos);
        Decoded d = decode(helloWithName(s), Direction::PeerToHost);
        CHECK(!d.ok);
        CHECK(d.reason == DropReason::BadField);
    }
    CHECK(describe(*checkText("a\tb")) == "control character U+0009 at byte 1");
}

TEST_CASE("net utf8: a byte-bounded cut never splits a character") {
    // 31 ASCII bytes then a 4-byte character: a 32-byte cut must drop the whole fox.
    const std::string fox = std::string(31, 'a') + "\xF0\x9F\xA6\x8A";
    CHECK(utf8PrefixLength(fox, 32) == 31);
    CHECK(truncateUtf8(fox, 32) == std::string(31, 'a'));
    CHECK(truncateUtf8(fox, 35) == fox);
    CHECK(truncateUtf8(fox, 34) == std::string(31, 'a'));
    // Every cut of a mixed string is valid UTF-8 and a prefix of it.
    const std::string mixed = "Zoë 日本語 🦊 ok";
    for (size_t max = 0; max <= mixed.size() + 1; ++max) {
        CAPTURE(max);
        const std::string cut = truncateUtf8(mixed, max);
        CHECK(cut.size() <= max);
        CHECK(mixed.compare(0, cut.size(), cut) == 0);
        CHECK(!checkUtf8(cut));
        CHECK(max - cut.size() <= 3);  // at most one character is dropped
    }
    CHECK(truncateUtf8("", 0).empty());
    CHECK(truncateUtf8("abc", 0).empty());
    // Garbage is cut before continuation bytes too, and the loop stays bounded.
    CHECK(utf8PrefixLength(std::string(40, '\x80'), 32) == 0);
}
