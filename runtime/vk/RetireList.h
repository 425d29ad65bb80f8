// RetireList: resources that a frame in flight may still use, destroyed once that
// frame's fence has signalled. Contract: one list per frame slot, owned by the
// render thread; retire() moves a resource in while recording frame N, and
// release() runs after the wait on frame N's fence, before slot N is reused.
// Plain containers of owners, not captured lambdas, so what is pending can be seen.
#pragma once

#include <vector>

#include "vk/AccelerationStructure.h"
#include "vk/Resources.h"

namespace lantern::vk {

class RetireList {
public:
    void retire(Buffer&& buffer) { m_buffers.push_back(std::move(buffer)); }
    void retire(Image&& image) { m_images.push_back(std::move(image)); }
    void retire(AccelerationStructure&& as) { m_structures.push_back(std::move(as)); }
    void release() {
        m_structures.clear();  // before buffers a build may have read
        m_buffers.clear();
        m_images.clear();
    }
    size_t pending() const { return m_buffers.size() + m_images.size() + m_structures.size(); }

private:
    std::vector<Buffer> m_buffers;
    std::vector<Image> m_images;
    std::vector<AccelerationStructure> m_structures;
};

}  // namespace lantern::vk
