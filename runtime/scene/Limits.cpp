// Limits: what keeps a hostile glTF from costing more than GltfLimits allows before
// tinygltf ever sees it: a scan that bounds JSON nesting, and the filesystem callbacks
// that confine every external uri to the scene's folder.
#include <algorithm>
#include <fstream>
#include <iterator>
#include <limits>

#include "scene/GltfInternal.h"

namespace lantern::gltf {

size_t jsonTooDeepAt(std::string_view json, uint32_t limit) {
    uint32_t depth = 0;
    bool in_string = false;
    for (size_t i = 0; i < json.size(); ++i) {
        const char c = json[i];
        if (in_string) {
            if (c == '\\') {
                ++i;  // whatever is escaped, it neither ends the string nor nests
            } else if (c == '"') {
                in_string = false;
            }
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > limit) return i;
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth;
        }
    }
    return std::string_view::npos;
}

std::string_view jsonText(const std::vector<unsigned char>& bytes, bool binary) {
    const auto* text = reinterpret_cast<const char*>(bytes.data());
    if (!binary) return {text, bytes.size()};
    // GLB: 12-byte header, then the JSON chunk's length, type and data.
    constexpr size_t kChunkData = 20;
    if (bytes.size() < kChunkData) return {};
    const uint32_t length = uint32_t(bytes[12]) | uint32_t(bytes[13]) << 8 |
                            uint32_t(bytes[14]) << 16 | uint32_t(bytes[15]) << 24;
    return {text + kChunkData, std::min<size_t>(length, bytes.size() - kChunkData)};
}

std::string decodeUri(std::string_view uri) {
    // Exactly tinygltf's dlib::urldecode, non-hex digits included (they count as 0).
    const auto hex = [](char c) -> unsigned {
        if (c >= '0' && c <= '9') return unsigned(c - '0');
        if (c >= 'a' && c <= 'f') return unsigned(c - 'a' + 10);
        if (c >= 'A' && c <= 'F') return unsigned(c - 'A' + 10);
        return 0;
    };
    std::string out;
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '+') {
            out += ' ';
        } else if (uri[i] == '%' && uri.size() > i + 2) {
            out += char((hex(uri[i + 1]) << 4) | hex(uri[i + 2]));
            i += 2;
        } else {
            out += uri[i];
        }
    }
    return out;
}

namespace {

// tinygltf joins base_dir and the uri with '/': with this as base_dir the callbacks
// can tell our candidate (marker + "/" + uri) from its fallback ("./" + uri, the
// current directory, which is never searched). Control characters cannot come from
// a real folder name.
const std::string kMarker = "\x01lantern-scene-folder\x01";

}  // namespace

UriGuard::UriGuard(const std::filesystem::path& scene_dir) {
    std::error_code ec;
    const std::filesystem::path dir = scene_dir.empty() ? std::filesystem::path(".") : scene_dir;
    m_root = std::filesystem::weakly_canonical(std::filesystem::absolute(dir, ec), ec);
    if (ec) m_root = std::filesystem::absolute(dir, ec).lexically_normal();
}

const std::string& UriGuard::baseDir() {
    return kMarker;
}

tinygltf::FsCallbacks UriGuard::callbacks() {
    tinygltf::FsCallbacks fs{};
    fs.FileExists = &UriGuard::fileExists;
    fs.ExpandFilePath = &UriGuard::expand;
    fs.ReadWholeFile = &UriGuard::readWholeFile;
    fs.WriteWholeFile = nullptr;  // loading never writes
    fs.user_data = this;
    return fs;
}

std::string UriGuard::refusal(const std::string& decoded_uri) const {
    const auto found = m_refused.find(decoded_uri);
    return found == m_refused.end() ? std::string() : found->second;
}

// The file `uri` names inside the folder, or empty (and the reason remembered).
std::string UriGuard::confine(const std::string& uri) {
    const auto refuse = [&](std::string why) {
        m_refused.emplace(uri, std::move(why));
        return std::string();
    };
    if (uri.empty()) return refuse("the uri is empty");
    for (const char c : uri) {
        // A NUL would cut the path the kernel sees short of the one checked here.
        if (static_cast<unsigned char>(c) < 0x20)
            return refuse("the uri holds a control character");
    }
    const std::filesystem::path relative(uri);
    if (relative.is_absolute() || relative.has_root_name())
        return refuse("an absolute path; uris must stay inside the scene's folder " +
                      m_root.string());
    std::error_code ec;
    // Resolves symlinks along the part that exists, and every "..".
    const std::filesystem::path target = std::filesystem::weakly_canonical(m_root / relative, ec);
    if (ec) return refuse("cannot resolve it: " + ec.message());
    const std::filesystem::path inside = target.lexically_relative(m_root);
    if (inside.empty() || inside == "." || *inside.begin() == "..")
        return refuse("it leads outside the scene's folder " + m_root.string() + " (to " +
                      target.string() + ")");
    return target.string();
}

std::string UriGuard::expand(const std::string& path, void* self) {
    const std::string prefix = kMarker + "/";
    if (path.compare(0, prefix.size(), prefix) != 0) return {};  // "./uri": never the cwd
    return static_cast<UriGuard*>(self)->confine(path.substr(prefix.size()));
}

bool UriGuard::fileExists(const std::string& path, void* /*self*/) {
    std::error_code ec;
    return !path.empty() && std::filesystem::is_regular_file(path, ec);
}

bool UriGuard::readWholeFile(std::vector<unsigned char>* out, std::string* err,
                             const std::string& path, void* /*self*/) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        if (err) *err = "cannot open the file";
        return false;
    }
    out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) {
        if (err) *err = "cannot read the file";
        return false;
    }
    return true;
}

}  // namespace lantern::gltf
