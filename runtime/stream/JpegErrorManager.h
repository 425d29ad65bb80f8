// Internal to runtime/stream/: a libjpeg error manager that turns every error and
// every warning into a longjmp back to the caller, so a bad slice is rejected instead
// of calling exit() (libjpeg's default) or being decoded half-grey (what libjpeg does
// with a truncated stream, which it only warns about).
// Contract: one per libjpeg object, owned by the encoder/decoder that owns the object;
// same thread as that object. The function that calls setjmp(jump) must hold no C++
// objects with destructors across libjpeg calls (longjmp skips them).
#pragma once

#include <csetjmp>
#include <cstdio>

#include <jpeglib.h>

namespace lantern::stream::detail {

struct JpegErrorManager {
    jpeg_error_mgr pub{};
    std::jmp_buf jump{};
    char message[JMSG_LENGTH_MAX] = {};
};

// Installs the manager into a compress or decompress object before it is created.
jpeg_error_mgr* installErrorManager(JpegErrorManager& manager);

}  // namespace lantern::stream::detail
