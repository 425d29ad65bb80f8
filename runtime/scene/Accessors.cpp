// Accessors: every byte read from a glTF buffer goes through here, after its
// range has been checked, so a hostile file can only produce an error.
#include <algorithm>
#include <cstring>
#include <string>

#include "scene/GltfInternal.h"

namespace lantern::gltf {
namespace {

// A run of equally spaced elements inside one checked bufferView.
struct ElementRun {
    const uint8_t* first = nullptr;
    size_t stride = 0;
};

// Where the reader takes its elements from and what it turns them into.
struct Layout {
    int component_type = 0;
    uint32_t components = 0;
    uint32_t component_size = 0;
    bool normalized = false;
    size_t elementSize() const { return size_t(components) * component_size; }
};

uint32_t componentSize(int component_type) {
    switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return 4;
        default:
            return 0;  // INT and DOUBLE are not glTF 2.0 accessor types
    }
}

// Matrix types are never vertex data, so they count as unsupported here.
uint32_t componentCount(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR:
            return 1;
        case TINYGLTF_TYPE_VEC2:
            return 2;
        case TINYGLTF_TYPE_VEC3:
            return 3;
        case TINYGLTF_TYPE_VEC4:
            return 4;
        default:
            return 0;
    }
}

std::string typeName(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR:
            return "SCALAR";
        case TINYGLTF_TYPE_VEC2:
            return "VEC2";
        case TINYGLTF_TYPE_VEC3:
            return "VEC3";
        case TINYGLTF_TYPE_VEC4:
            return "VEC4";
        case TINYGLTF_TYPE_MAT2:
            return "MAT2";
        case TINYGLTF_TYPE_MAT3:
            return "MAT3";
        case TINYGLTF_TYPE_MAT4:
            return "MAT4";
        default:
            return "type " + std::to_string(type);
    }
}

std::string allowedTypes(uint32_t allowed_components) {
    std::string names;
    for (uint32_t n = 1; n <= 4; ++n) {
        if ((allowed_components & (1u << n)) == 0) continue;
        if (!names.empty()) names += " or ";
        names += n == 1 ? "SCALAR" : "VEC" + std::to_string(n);
    }
    return names;
}

// glTF 2.0, 3.11 "Animations" table of normalised integer conversions.
double readComponent(const uint8_t* p, int component_type, bool normalized) {
    auto load = [p]<typename T>(T value) {
        std::memcpy(&value, p, sizeof(T));
        return value;
    };
    switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            double v = load(int8_t{});
            return normalized ? std::max(v / 127.0, -1.0) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
            double v = load(uint8_t{});
            return normalized ? v / 255.0 : v;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            double v = load(int16_t{});
            return normalized ? std::max(v / 32767.0, -1.0) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            double v = load(uint16_t{});
            return normalized ? v / 65535.0 : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            double v = load(uint32_t{});
            return normalized ? v / 4294967295.0 : v;
        }
        default:
            return load(float{});
    }
}

std::string accessorLabel(int index, std::string_view usage) {
    return indexed("accessors", size_t(index)) + " (" + std::string(usage) + ")";
}

// The bufferView itself must lie inside its buffer.
Result<const tinygltf::BufferView*> checkedView(const LoadContext& ctx, int view_index,
                                                const std::string& field) {
    const auto& model = ctx.model;
    if (auto problem = rangeProblem(view_index, model.bufferViews.size(), "bufferViews");
        !problem.empty()) {
        return ctx.fail(field, "bufferView " + problem);
    }
    const auto& view = model.bufferViews[size_t(view_index)];
    const std::string view_field = indexed("bufferViews", size_t(view_index));
    if (auto problem = rangeProblem(view.buffer, model.buffers.size(), "buffers");
        !problem.empty()) {
        return ctx.fail(view_field, "buffer " + problem);
    }
    const size_t buffer_size = model.buffers[size_t(view.buffer)].data.size();
    if (view.byteOffset > buffer_size || view.byteLength > buffer_size - view.byteOffset) {
        return ctx.fail(view_field, "byteOffset " + std::to_string(view.byteOffset) +
                                        " + byteLength " + std::to_string(view.byteLength) +
                                        " exceeds " + indexed("buffers", size_t(view.buffer)) +
                                        " size " + std::to_string(buffer_size));
    }
    return &view;
}

// offset + stride * (count - 1) + element size must fit in the bufferView;
// written with subtractions so that no sum of file values can overflow.
// Sparse data is always tightly packed (packed = true): the view's stride is
// not used for it.
Result<ElementRun> checkedRun(const LoadContext& ctx, const std::string& field, int view_index,
                              size_t byte_offset, size_t count, size_t element_size, bool packed) {
    auto view = checkedView(ctx, view_index, field);
    if (!view) return makeError(view.error());
    const tinygltf::BufferView& bv = **view;
    const size_t stride = !packed && bv.byteStride != 0 ? bv.byteStride : element_size;
    if (stride < element_size) {
        return ctx.fail(field, "byteStride " + std::to_string(stride) + " of " +
                                   indexed("bufferViews", size_t(view_index)) +
                                   " is smaller than the element size " +
                                   std::to_string(element_size));
    }
    const bool fits = byte_offset <= bv.byteLength && element_size <= bv.byteLength - byte_offset &&
                      (count == 0 || count - 1 <= (bv.byteLength - byte_offset - element_size) /
                                                      std::max<size_t>(stride, 1));
    if (count > 0 && !fits) {
        return ctx.fail(field, "byteOffset " + std::to_string(byte_offset) + " + " +
                                   std::to_string(stride) + " x " + std::to_string(count - 1) +
                                   " + " + std::to_string(element_size) + " exceeds " +
                                   indexed("bufferViews", size_t(view_index)) + ".byteLength " +
                                   std::to_string(bv.byteLength));
    }
    const auto& buffer = ctx.model.buffers[size_t(bv.buffer)];
    return ElementRun{buffer.data.data() + bv.byteOffset + byte_offset, stride};
}

template <typename T>
void readRun(const ElementRun& run, const Layout& layout, size_t count, T* out) {
    for (size_t e = 0; e < count; ++e) {
        const uint8_t* element = run.first + e * run.stride;
        for (uint32_t c = 0; c < layout.components; ++c) {
            out[e * layout.components + c] = static_cast<T>(readComponent(
                element + c * layout.component_size, layout.component_type, layout.normalized));
        }
    }
}

// "accessors[3].count (POSITION of ...)" from "accessors[3] (POSITION of ...)".
std::string memberField(int index, std::string_view member, const std::string& label) {
    const std::string name = indexed("accessors", size_t(index));
    return name + "." + std::string(member) + label.substr(std::min(name.size(), label.size()));
}

// Every count a file gives is bounded before anything is sized by it.
Result<void> checkCounts(const LoadContext& ctx, int index, const std::string& label) {
    const auto& accessor = ctx.model.accessors[size_t(index)];
    const uint64_t limit = ctx.limits.max_accessor_elements;
    if (accessor.count > limit) {
        return ctx.fail(memberField(index, "count", label),
                        std::to_string(accessor.count) + " elements exceed the limit of " +
                            std::to_string(limit) + " per accessor");
    }
    if (!accessor.sparse.isSparse) return {};
    const int sparse_count = accessor.sparse.count;
    if (sparse_count < 1 || uint64_t(sparse_count) > accessor.count) {
        return ctx.fail(memberField(index, "sparse.count", label),
                        std::to_string(sparse_count) + " is not in [1, count " +
                            std::to_string(accessor.count) + "]");
    }
    return {};  // <= count, so <= the limit too
}

// Sparse accessors replace some elements of the dense (or all-zero) base.
template <typename T>
Result<void> applySparse(const LoadContext& ctx, const tinygltf::Accessor& accessor,
                         const std::string& label, const Layout& layout, std::vector<T>& values) {
    const auto& sparse = accessor.sparse;
    const size_t sparse_count = size_t(std::max(sparse.count, 0));
    const uint32_t index_size = componentSize(sparse.indices.componentType);
    if (index_size == 0 || sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
        sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT ||
        sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
        return ctx.fail(label, "sparse.indices.componentType " +
                                   std::to_string(sparse.indices.componentType) +
                                   " is not an unsigned integer type");
    }
    auto index_run =
        checkedRun(ctx, label + " sparse.indices", sparse.indices.bufferView,
                   size_t(std::max(sparse.indices.byteOffset, 0)), sparse_count, index_size, true);
    if (!index_run) return makeError(index_run.error());
    auto value_run = checkedRun(ctx, label + " sparse.values", sparse.values.bufferView,
                                size_t(std::max(sparse.values.byteOffset, 0)), sparse_count,
                                layout.elementSize(), true);
    if (!value_run) return makeError(value_run.error());
    const Layout index_layout{sparse.indices.componentType, 1, index_size, false};
    std::vector<uint32_t> targets(sparse_count);
    readRun(*index_run, index_layout, sparse_count, targets.data());
    for (size_t i = 0; i < sparse_count; ++i) {
        if (targets[i] >= accessor.count) {
            return ctx.fail(label, "sparse.indices[" + std::to_string(i) +
                                       "] = " + std::to_string(targets[i]) + " is >= count " +
                                       std::to_string(accessor.count));
        }
        readRun(ElementRun{value_run->first + i * value_run->stride, 0}, layout, 1,
                values.data() + size_t(targets[i]) * layout.components);
    }
    return {};
}

// Without a bufferView an accessor is all zeros, so only the element cap
// (checkCounts) keeps a bogus count from allocating the machine away.
template <typename T>
Result<std::vector<T>> readAccessor(const LoadContext& ctx, int index, const std::string& label,
                                    const Layout& layout) {
    const auto& accessor = ctx.model.accessors[size_t(index)];
    if (auto r = checkCounts(ctx, index, label); !r) return makeError(r.error());
    std::vector<T> values;
    if (accessor.bufferView >= 0) {
        auto run = checkedRun(ctx, label, accessor.bufferView, accessor.byteOffset, accessor.count,
                              layout.elementSize(), false);
        if (!run) return makeError(run.error());
        values.resize(accessor.count * layout.components);
        readRun(*run, layout, accessor.count, values.data());
    } else {
        values.assign(accessor.count * layout.components, T{});
    }
    if (accessor.sparse.isSparse) {
        if (auto applied = applySparse(ctx, accessor, label, layout, values); !applied) {
            return makeError(applied.error());
        }
    }
    return values;
}

// Type and component checks shared by both public readers.
Result<Layout> layoutOf(const LoadContext& ctx, int index, const std::string& label,
                        uint32_t allowed_components) {
    const auto& accessor = ctx.model.accessors[size_t(index)];
    Layout layout{accessor.componentType, componentCount(accessor.type),
                  componentSize(accessor.componentType), accessor.normalized};
    if (layout.component_size == 0) {
        return ctx.fail(label, "componentType " + std::to_string(accessor.componentType) +
                                   " is not a glTF component type");
    }
    if (layout.components == 0 || (allowed_components & (1u << layout.components)) == 0) {
        return ctx.fail(label, "type " + typeName(accessor.type) + ", expected " +
                                   allowedTypes(allowed_components));
    }
    return layout;
}

}  // namespace

Result<FloatAccessor> readFloatAccessor(const LoadContext& ctx, int index, std::string_view usage,
                                        uint32_t allowed_components, bool force_normalized) {
    if (auto problem = rangeProblem(index, ctx.model.accessors.size(), "accessors");
        !problem.empty()) {
        return ctx.fail(usage, "accessor " + problem);
    }
    const std::string label = accessorLabel(index, usage);
    auto layout = layoutOf(ctx, index, label, allowed_components);
    if (!layout) return makeError(layout.error());
    if (force_normalized && layout->component_type != TINYGLTF_COMPONENT_TYPE_FLOAT) {
        layout->normalized = true;
    }
    auto values = readAccessor<float>(ctx, index, label, *layout);
    if (!values) return makeError(values.error());
    FloatAccessor result;
    result.components = layout->components;
    result.count = ctx.model.accessors[size_t(index)].count;
    result.values = std::move(*values);
    return result;
}

Result<ByteSpan> bufferViewBytes(const LoadContext& ctx, int view_index, std::string_view field) {
    auto view = checkedView(ctx, view_index, std::string(field));
    if (!view) return makeError(view.error());
    const auto& buffer = ctx.model.buffers[size_t((*view)->buffer)];
    return ByteSpan{buffer.data.data() + (*view)->byteOffset, (*view)->byteLength};
}

Result<std::vector<uint32_t>> readIndexAccessor(const LoadContext& ctx, int index,
                                                std::string_view usage, size_t vertex_count) {
    if (auto problem = rangeProblem(index, ctx.model.accessors.size(), "accessors");
        !problem.empty()) {
        return ctx.fail(usage, "accessor " + problem);
    }
    const std::string label = accessorLabel(index, usage);
    auto layout = layoutOf(ctx, index, label, 1u << 1);
    if (!layout) return makeError(layout.error());
    const int type = layout->component_type;
    if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
        return ctx.fail(label, "componentType " + std::to_string(type) +
                                   " is not an index type (5121, 5123 or 5125)");
    }
    layout->normalized = false;  // indices are never normalised
    auto indices = readAccessor<uint32_t>(ctx, index, label, *layout);
    if (!indices) return makeError(indices.error());
    for (size_t i = 0; i < indices->size(); ++i) {
        if ((*indices)[i] >= vertex_count) {
            return ctx.fail(label, "index " + std::to_string((*indices)[i]) + " at position " +
                                       std::to_string(i) + " is >= vertex count " +
                                       std::to_string(vertex_count));
        }
    }
    return indices;
}

}  // namespace lantern::gltf
