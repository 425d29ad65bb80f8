// Fuzz target `snapshot_chunks`: a stream of SnapshotChunk messages as a peer receives
// them (net/Wire.h decode, then net/SnapshotChunks.h SnapshotAssembler), and each
// snapshot it completes through game/Snapshot.h decodeSnapshot. Input: records
// (FuzzUtil.h), each the payload of one SnapshotChunk, framed with a good header.
// Checked: a completed snapshot has the size its chunks announced, memory stays
// bounded by kMaxSnapshotBytes, the counters add up.
#include "FuzzUtil.h"
#include "game/Snapshot.h"
#include "net/SnapshotChunks.h"

using namespace lantern::net;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    SnapshotAssembler assembler;
    uint64_t accepted = 0, complete = 0, refused = 0;
    lantern::fuzz::forEachRecord({data, size}, 64, [&](const lantern::fuzz::Record& r) {
        const std::vector<uint8_t> bytes =
            lantern::fuzz::framed(uint8_t(MessageType::SnapshotChunk), r.bytes);
        Decoded d = decode(bytes, Direction::HostToPeer, Channel::Control);
        if (!d.ok) return;
        ++accepted;
        const auto& chunk = std::get<SnapshotChunk>(d.message);
        switch (assembler.add(chunk)) {
            case SnapshotAssembler::Verdict::Partial:
                break;
            case SnapshotAssembler::Verdict::Complete: {
                ++complete;
                LANTERN_FUZZ_CHECK(assembler.latest().size() == chunk.total_bytes,
                                   "complete with %zu bytes of %u", assembler.latest().size(),
                                   chunk.total_bytes);
                LANTERN_FUZZ_CHECK(assembler.latestId() == chunk.snapshot_id, "wrong id");
                lantern::game::SimulationState state;
                (void)lantern::game::decodeSnapshot(assembler.latest(), state);
                break;
            }
            case SnapshotAssembler::Verdict::Refused:
                ++refused;
                LANTERN_FUZZ_CHECK(!assembler.error().empty(), "refused without a reason");
                break;
        }
        LANTERN_FUZZ_CHECK(assembler.latest().size() <= kMaxSnapshotBytes, "latest too big");
    });
    LANTERN_FUZZ_CHECK(assembler.completed() == complete && assembler.refused() == refused,
                       "counters %llu/%llu, seen %llu/%llu",
                       (unsigned long long)assembler.completed(),
                       (unsigned long long)assembler.refused(), (unsigned long long)complete,
                       (unsigned long long)refused);
    LANTERN_FUZZ_CHECK(complete + refused <= accepted, "more verdicts than chunks");
    return 0;
}
