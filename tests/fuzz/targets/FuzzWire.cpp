// Fuzz target `wire`: every message decoder of net/Wire.h, in both directions and on
// every channel, for every type byte (the receive table decides which exist, so a
// message added to the table is fuzzed without touching this file).
// Input: byte 0 even: the rest is one packet exactly as received (header parsing
// fuzzed too); odd: byte 1 is the type and the rest its payload, framed with a good
// header (the payload parsers get the mutations).
// Checked beyond "no crash, no leak, no UB": an accepted packet is of an allowed
// direction and channel, within its type's maximum, and re-encodes to the same bytes
// (one serialize function per message: writer and reader agree).
#include <array>
#include <optional>

#include "FuzzUtil.h"

using namespace lantern::net;

namespace {

constexpr std::array<Direction, 2> kDirections = {Direction::PeerToHost, Direction::HostToPeer};

void checkAccepted(std::span<const uint8_t> bytes, const Decoded& d, Direction dir) {
    const ReceiveRule* rule = receiveRule(uint8_t(d.type));
    LANTERN_FUZZ_CHECK(rule != nullptr, "accepted type %d has no rule", int(d.type));
    LANTERN_FUZZ_CHECK(messageType(d.message) == d.type, "%s decoded as another alternative",
                       rule->name);
    LANTERN_FUZZ_CHECK((uint8_t(rule->direction) & uint8_t(dir)) != 0,
                       "%s accepted in a direction it may not travel", rule->name);
    LANTERN_FUZZ_CHECK(bytes.size() <= rule->max_bytes, "%s of %zu bytes above its max %zu",
                       rule->name, bytes.size(), rule->max_bytes);
    LANTERN_FUZZ_CHECK(d.reason == DropReason::None && d.error.empty(), "%s ok with reason %s",
                       rule->name, d.error.c_str());
    for (uint8_t c = 0; c < kChannelCount; ++c) {
        const bool ok = decode(bytes, dir, Channel(c)).ok;
        LANTERN_FUZZ_CHECK(ok == (Channel(c) == rule->channel), "%s on channel %d: ok=%d",
                           rule->name, int(c), int(ok));
    }
    const std::vector<uint8_t> again = encode(d.message);
    LANTERN_FUZZ_CHECK(!again.empty(), "%s accepted but its writer refuses it", rule->name);
    // Refuse is read from any version (its layout is frozen) but written with ours.
    const size_t from = d.peer_version == kProtocolVersion ? 0 : 6;
    LANTERN_FUZZ_CHECK(again.size() == bytes.size() &&
                           std::equal(again.begin() + std::ptrdiff_t(from), again.end(),
                                      bytes.begin() + std::ptrdiff_t(from)),
                       "%s re-encodes to other bytes (%zu vs %zu)", rule->name, again.size(),
                       bytes.size());
    const Decoded round = decode(again, dir);
    LANTERN_FUZZ_CHECK(round.ok && round.message == d.message, "%s does not round-trip",
                       rule->name);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    const std::span<const uint8_t> input(data, size);
    std::vector<uint8_t> built;
    std::span<const uint8_t> bytes = input.subspan(1);
    if ((data[0] & 1) != 0) {
        if (size < 2) return 0;
        built = lantern::fuzz::framed(data[1], input.subspan(2));
        bytes = built;
    }
    DropCounters drops;
    for (Direction dir : kDirections) {
        const Decoded d = decode(bytes, dir, std::nullopt, drops, 0);
        if (d.ok) {
            checkAccepted(bytes, d, dir);
        } else {
            LANTERN_FUZZ_CHECK(d.reason != DropReason::None && !d.error.empty(),
                               "a refusal without a reason");
            LANTERN_FUZZ_CHECK(std::string(dropReasonName(d.reason)) != "invalid",
                               "reason %d has no name", int(d.reason));
        }
    }
    LANTERN_FUZZ_CHECK(drops.total() <= 2, "more drops counted than packets");
    return 0;
}
