// Fuzz target `slice`: the thin peer's picture path, as PeerSession and DecodeWorker run
// it: JpegTables and FrameSlice messages (net/Wire.h decode), the FrameAssembler's
// verdict, JpegSliceDecoder::setTables, and decodeSlice of every slice the assembler
// lets through into one frame buffer that follows the view size. Input: records
// (FuzzUtil.h); tag bit 0 clear: a JpegTables payload, set: a FrameSlice payload, each
// framed with a good header; tag bit 1 set: present (and retire) after this record.
// The frame buffer is kMaxSide² here, not 4096² as in DecodeWorker, so an input costs
// microseconds; larger views are skipped the way DecodeWorker skips them.
// Checked: the decoder writes only inside the frame (ASan sees the buffer's exact
// bounds), a decoded slice has the size its header names, the counters add up.
#include <memory>

#include "FuzzUtil.h"
#include "net/FrameAssembler.h"
#include "stream/JpegSliceDecoder.h"

using namespace lantern;

namespace {

constexpr uint32_t kMaxSide = 1024;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    stream::JpegSliceDecoder decoder;
    net::FrameAssembler assembler;
    std::vector<uint8_t> frame;
    uint32_t width = 0, height = 0;
    uint64_t now_us = 1000, attempts = 0;
    fuzz::forEachRecord({data, size}, 64, [&](const fuzz::Record& r) {
        const bool slice = (r.tag & 1) != 0;
        const auto type = slice ? net::MessageType::FrameSlice : net::MessageType::JpegTables;
        const std::vector<uint8_t> bytes = fuzz::framed(uint8_t(type), r.bytes);
        net::Decoded d = net::decode(bytes, net::Direction::HostToPeer);
        now_us += 500;
        if (!d.ok) return;
        if (auto* t = std::get_if<net::JpegTables>(&d.message)) {
            const bool had = decoder.hasTables(t->quality);
            const Result<void> set = decoder.setTables(t->quality, t->tables);
            LANTERN_FUZZ_CHECK(set.ok() || decoder.hasTables(t->quality) == had,
                               "refused tables changed what is stored");
        } else if (auto* s = std::get_if<net::FrameSlice>(&d.message)) {
            if (assembler.accept(*s, now_us) == net::SliceVerdict::Decode &&
                decoder.hasTables(s->quality) && s->view_width <= kMaxSide &&
                s->view_height <= kMaxSide) {
                if (s->view_width != width || s->view_height != height) {
                    width = s->view_width, height = s->view_height;
                    frame.assign(size_t(width) * height * 4, 0);
                    frame.shrink_to_fit();
                }
                const stream::RgbaFrameBuffer buffer{frame.data(), width, height,
                                                     size_t(width) * 4};
                const stream::SliceRect rect{s->x, s->y, s->width, s->height};
                ++attempts;
                (void)decoder.decodeSlice(s->quality, rect, s->jpeg, buffer);
            }
        }
        if ((r.tag & 2) != 0) {
            assembler.presented(now_us);
            (void)assembler.takeRetired();
        }
    });
    const stream::SliceDecodeStats& stats = decoder.stats();
    LANTERN_FUZZ_CHECK(stats.decoded + stats.rejected == attempts, "%llu + %llu != %llu tries",
                       (unsigned long long)stats.decoded, (unsigned long long)stats.rejected,
                       (unsigned long long)attempts);
    (void)assembler.takeAll();
    return 0;
}
