#include "stream/JpegErrorManager.h"

namespace lantern::stream::detail {
namespace {

[[noreturn]] void jumpOut(j_common_ptr info) {
    // pub is the first member, so the jpeg_error_mgr pointer is the manager's address.
    auto* manager = reinterpret_cast<JpegErrorManager*>(info->err);
    (*info->err->format_message)(info, manager->message);
    std::longjmp(manager->jump, 1);
}

void errorExit(j_common_ptr info) {
    jumpOut(info);
}

// Level -1 is a warning (corrupt data, premature end of data): for a slice that
// means garbage pixels, so it is as fatal as an error. Trace levels are ignored.
void emitMessage(j_common_ptr info, int level) {
    if (level < 0) jumpOut(info);
}

void outputMessage(j_common_ptr) {}

}  // namespace

jpeg_error_mgr* installErrorManager(JpegErrorManager& manager) {
    jpeg_std_error(&manager.pub);
    manager.pub.error_exit = errorExit;
    manager.pub.emit_message = emitMessage;
    manager.pub.output_message = outputMessage;
    return &manager.pub;
}

}  // namespace lantern::stream::detail
