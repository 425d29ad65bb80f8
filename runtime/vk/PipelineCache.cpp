#include "vk/PipelineCache.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "vk/Device.h"
#include "vk/VkCheck.h"

namespace lantern::vk {

namespace {

std::string hex(const uint8_t* bytes, size_t n) {
    static const char* kDigits = "0123456789abcdef";
    std::string out;
    for (size_t i = 0; i < n; ++i) {
        out += kDigits[bytes[i] >> 4];
        out += kDigits[bytes[i] & 15];
    }
    return out;
}

// The header every driver writes first (VkPipelineCacheHeaderVersionOne): a file is
// handed to the driver only when it says it is this device's, so a driver never sees
// another's data.
std::string headerMismatch(const std::vector<uint8_t>& data, const PhysicalDeviceInfo& info) {
    VkPipelineCacheHeaderVersionOne h{};
    if (data.size() < sizeof h) return "shorter than a cache header";
    std::memcpy(&h, data.data(), sizeof h);
    if (h.headerSize < sizeof h || h.headerSize > data.size()) return "header size out of range";
    if (h.headerVersion != VK_PIPELINE_CACHE_HEADER_VERSION_ONE) return "unknown header version";
    if (h.vendorID != info.vendor_id || h.deviceID != info.device_id) return "another device's";
    if (std::memcmp(h.pipelineCacheUUID, info.pipeline_cache_uuid.data(), VK_UUID_SIZE) != 0)
        return "another driver build's";
    return {};
}

}  // namespace

std::filesystem::path userCacheDir() {
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg == '/')
        return std::filesystem::path(xdg) / "lantern";
    if (const char* home = std::getenv("HOME"); home != nullptr && *home == '/')
        return std::filesystem::path(home) / ".cache" / "lantern";
    return {};
}

PipelineCache::PipelineCache(const Device& device, const std::filesystem::path& dir)
    : m_device(device.handle()) {
    const PhysicalDeviceInfo& info = device.info();
    std::vector<uint8_t> data;
    if (!dir.empty()) {
        char name[96];
        std::snprintf(name, sizeof name, "pipelines-%04x-%04x-%08x-", info.vendor_id,
                      info.device_id, info.driver_version);
        m_path = dir / (name + hex(info.pipeline_cache_uuid.data(), VK_UUID_SIZE) + ".bin");
        std::ifstream in(m_path, std::ios::binary);
        if (in) data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        if (!data.empty()) m_ignored = headerMismatch(data, info);
        if (!m_ignored.empty()) data.clear();
    }
    VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
    ci.initialDataSize = data.size();
    ci.pInitialData = data.empty() ? nullptr : data.data();
    VkPipelineCache cache = VK_NULL_HANDLE;
    VkResult r = vkCreatePipelineCache(m_device, &ci, nullptr, &cache);
    if (r != VK_SUCCESS && !data.empty()) {
        // A driver may still refuse data whose header matched: start empty instead.
        m_ignored = std::string("refused by the driver (") + resultName(r) + ")";
        data.clear();
        ci.initialDataSize = 0;
        ci.pInitialData = nullptr;
        r = vkCreatePipelineCache(m_device, &ci, nullptr, &cache);
    }
    VK_CHECK(r);
    m_cache = Owned<VkPipelineCache>(m_device, cache);
    m_loaded_bytes = data.size();
}

Result<void> PipelineCache::save() const {
    if (m_path.empty() || m_cache.get() == VK_NULL_HANDLE) return {};
    size_t size = 0;
    VK_CHECK(vkGetPipelineCacheData(m_device, m_cache.get(), &size, nullptr));
    std::vector<uint8_t> data(size);
    if (size != 0) VK_CHECK(vkGetPipelineCacheData(m_device, m_cache.get(), &size, data.data()));
    data.resize(size);
    std::error_code ec;
    std::filesystem::create_directories(m_path.parent_path(), ec);
    if (ec) return makeError(m_path.parent_path().string() + ": cannot create: " + ec.message());
    const std::filesystem::path tmp = m_path.string() + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
        if (!out) return makeError(tmp.string() + ": cannot write the pipeline cache");
    }
    std::filesystem::rename(tmp, m_path, ec);
    if (ec) return makeError(m_path.string() + ": cannot replace: " + ec.message());
    return {};
}

}  // namespace lantern::vk
