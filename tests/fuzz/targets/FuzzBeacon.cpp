// Fuzz target `beacon`: net/Beacon.h decodeBeacon over any datagram. An accepted beacon
// must re-encode to the same bytes and decode again to the same value.
#include "FuzzUtil.h"
#include "net/Beacon.h"

using namespace lantern::net;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::span<const uint8_t> bytes(data, size);
    const DecodedBeacon d = decodeBeacon(bytes);
    if (!d.ok) {
        LANTERN_FUZZ_CHECK(d.reason != DropReason::None && !d.error.empty(),
                           "a refusal without a reason");
        return 0;
    }
    LANTERN_FUZZ_CHECK(size >= kMinBeaconBytes && size <= kMaxBeaconBytes,
                       "a beacon of %zu bytes accepted", size);
    const std::vector<uint8_t> again = encodeBeacon(d.beacon);
    LANTERN_FUZZ_CHECK(again.size() == size && std::equal(again.begin(), again.end(), data),
                       "re-encodes to other bytes (%zu vs %zu)", again.size(), size);
    const DecodedBeacon round = decodeBeacon(again);
    LANTERN_FUZZ_CHECK(round.ok && round.beacon == d.beacon, "does not round-trip");
    return 0;
}
