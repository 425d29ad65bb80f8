// PipelineCache: a VkPipelineCache kept on disk between runs, one file per device and
// driver in the user's cache directory, so a second start compiles less. Contract:
// owned by the RenderSession beside the Device it was made for; render thread only;
// destroyed before that Device. A file that is missing, cut short, or written by another
// device, driver or cache layout is ignored (the cache starts empty) — it is a cache, so
// nothing about it can stop a start; save() replaces the file atomically.
#pragma once

#include <filesystem>
#include <string>

#include "core/Result.h"
#include "vk/Owned.h"

namespace lantern::vk {

class Device;

// $XDG_CACHE_HOME/lantern, else $HOME/.cache/lantern; empty when neither is set.
std::filesystem::path userCacheDir();

class PipelineCache {
public:
    PipelineCache() = default;
    // Loads `dir`/pipelines-<vendor>-<device>-<driver>-<cache uuid>.bin when it is this
    // device's; an empty `dir` gives a cache that lives in memory only.
    PipelineCache(const Device& device, const std::filesystem::path& dir);

    VkPipelineCache handle() const { return m_cache.get(); }
    const std::filesystem::path& path() const { return m_path; }
    size_t loadedBytes() const { return m_loaded_bytes; }           // 0: started empty
    const std::string& ignoredReason() const { return m_ignored; }  // why a file was not used

    // Writes the cache's data to path() (tmp file + rename). Nothing to do without a path.
    Result<void> save() const;

private:
    VkDevice m_device = VK_NULL_HANDLE;
    Owned<VkPipelineCache> m_cache;
    std::filesystem::path m_path;
    size_t m_loaded_bytes = 0;
    std::string m_ignored;
};

}  // namespace lantern::vk
