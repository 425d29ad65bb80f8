// TinyGltf.h: the one place that includes tinygltf.
// Contract: header only, no state. Debian ships tinygltf as a shared library
// (libtinygltf.so, built with stb_image and nlohmann json), so the
// implementation is never compiled here: never define TINYGLTF_IMPLEMENTATION.
// Private to runtime/scene; tinygltf types never appear in a public header.
#pragma once
// Third-party code is not held to our -Werror warning set.
#pragma GCC system_header

#include <tiny_gltf.h>
