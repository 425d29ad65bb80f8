// GltfLoader: parsing, required extensions, the node hierarchy and the
// assembly of SceneData. Geometry, materials and images live in their own
// files (Meshes.cpp, Materials.cpp, Images.cpp); all of them read bytes only
// through Accessors.cpp.
#include "scene/GltfLoader.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "scene/GltfInternal.h"

namespace lantern {
namespace gltf {

Error LoadContext::fail(std::string_view field, std::string_view reason) const {
    return makeError(file + ": " + std::string(field) + ": " + std::string(reason));
}

void LoadContext::warn(std::string_view message) const {
    std::fprintf(stderr, "%s: warning: %.*s\n", file.c_str(), int(message.size()), message.data());
}

std::string indexed(std::string_view name, size_t index) {
    return std::string(name) + "[" + std::to_string(index) + "]";
}

std::string rangeProblem(int index, size_t size, std::string_view name) {
    if (index >= 0 && size_t(index) < size) return {};
    return "index " + std::to_string(index) + " out of range (" + std::to_string(size) + " " +
           std::string(name) + ")";
}

}  // namespace gltf

namespace {

using gltf::indexed;
using gltf::LoadContext;
using gltf::rangeProblem;

// Extensions whose absence would change what is drawn and that we implement.
// KHR_texture_transform is deliberately not here: it is ignored, which is only
// acceptable while a file merely "uses" it.
constexpr std::array<std::string_view, 3> kSupportedRequired = {
    "KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_mesh_quantization"};

struct Parsed {
    tinygltf::Model model;
    std::string warnings;
};

// tinygltf reports problems as newline-separated text; one line reads better.
std::string oneLine(std::string text) {
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    for (size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at)) {
        text.replace(at, 1, "; ");
    }
    return text;
}

std::string describeParseError(const std::string& err, const tinygltf::Model& partial,
                               const std::string& base_dir, const gltf::UriGuard& guard) {
    if (err.rfind("[json.exception", 0) == 0) return "invalid JSON: " + oneLine(err);
    // A required file that is missing can only be a buffer (images are
    // optional to tinygltf); buffers load in order, so the ones before it
    // are already in the partial model.
    const std::string buffer = indexed("buffers", partial.buffers.size());
    const std::string_view not_found = "File not found : ";
    if (err.rfind(not_found, 0) == 0) {
        const std::string name = oneLine(err.substr(not_found.size()));
        if (const std::string why = guard.refusal(name); !why.empty())
            return buffer + ".uri: '" + name + "' refused: " + why;
        return buffer + ": file not found: " + (std::filesystem::path(base_dir) / name).string();
    }
    if (err.rfind("File read error", 0) == 0) return buffer + ": " + oneLine(err);
    return oneLine(err);
}

Result<std::vector<unsigned char>> readWholeFile(const std::filesystem::path& path,
                                                 const std::string& file) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return makeError(file + ": file not found");
    if (!std::filesystem::is_regular_file(path, ec)) {
        return makeError(file + ": not a regular file");
    }
    std::ifstream in(path, std::ios::binary);
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    if (in.bad()) return makeError(file + ": cannot read the file");
    if (bytes.size() > UINT_MAX) return makeError(file + ": larger than 4 GiB");
    return bytes;
}

// tinygltf's JSON parser recurses per nesting level: bound the depth before it runs.
Result<void> checkJsonDepth(const std::vector<unsigned char>& bytes, bool binary,
                            const std::string& file, uint32_t limit) {
    const std::string_view json = gltf::jsonText(bytes, binary);
    const size_t at = gltf::jsonTooDeepAt(json, limit);
    if (at == std::string_view::npos) return {};
    const size_t line = size_t(std::count(json.begin(), json.begin() + long(at), '\n')) + 1;
    return makeError(file + ": JSON nested deeper than " + std::to_string(limit) +
                     " levels (line " + std::to_string(line) + ", byte " + std::to_string(at) +
                     "); refused before parsing");
}

Result<Parsed> parseModel(const std::filesystem::path& path, const std::string& file,
                          const GltfLimits& limits, gltf::UriGuard& guard) {
    auto bytes = readWholeFile(path, file);
    if (!bytes) return makeError(bytes.error());
    // The content decides, not the extension: a .gltf may well be binary.
    const bool binary = bytes->size() >= 4 && std::memcmp(bytes->data(), "glTF", 4) == 0;
    if (auto r = checkJsonDepth(*bytes, binary, file, limits.max_json_depth); !r)
        return makeError(r.error());
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&gltf::keepEncodedImage, nullptr);
    loader.SetFsCallbacks(guard.callbacks());
    Parsed parsed;
    std::string err;
    const std::string& base_dir = gltf::UriGuard::baseDir();
    const auto size = unsigned(bytes->size());
    const bool ok = binary ? loader.LoadBinaryFromMemory(&parsed.model, &err, &parsed.warnings,
                                                         bytes->data(), size, base_dir)
                           : loader.LoadASCIIFromString(
                                 &parsed.model, &err, &parsed.warnings,
                                 reinterpret_cast<const char*>(bytes->data()), size, base_dir);
    if (!ok) {
        return makeError(file + ": " +
                         describeParseError(err, parsed.model, path.parent_path().string(), guard));
    }
    return parsed;
}

Result<void> checkExtensions(const LoadContext& ctx) {
    const auto supported = [](const std::string& name) {
        return std::find(kSupportedRequired.begin(), kSupportedRequired.end(), name) !=
               kSupportedRequired.end();
    };
    for (const auto& name : ctx.model.extensionsRequired) {
        if (!supported(name))
            return ctx.fail("extensionsRequired", "'" + name + "' is not supported");
    }
    for (const auto& name : ctx.model.extensionsUsed) {
        // Transmission is approximated by blending (MaterialData::transmission).
        if (!supported(name) && name != "KHR_materials_transmission") {
            ctx.warn("extensionsUsed: '" + name + "' is ignored");
        }
    }
    if (!ctx.model.skins.empty() || !ctx.model.animations.empty()) {
        ctx.warn("skins and animations are not supported; the rest pose is loaded");
    }
    return {};
}

Result<glm::mat4> localMatrix(const LoadContext& ctx, const tinygltf::Node& node,
                              const std::string& field) {
    for (const auto* values : {&node.matrix, &node.translation, &node.rotation, &node.scale}) {
        // JSON cannot say NaN, but 1e999 parses as infinity and would poison
        // every bound and matrix below this node.
        if (!std::all_of(values->begin(), values->end(),
                         [](double v) { return std::isfinite(v); })) {
            return ctx.fail(field, "transform has a value that is not finite");
        }
    }
    if (!node.matrix.empty()) {
        if (node.matrix.size() != 16) {
            return ctx.fail(field + ".matrix",
                            std::to_string(node.matrix.size()) + " values, expected 16");
        }
        return glm::mat4(glm::make_mat4(node.matrix.data()));  // both column-major
    }
    const auto checkSize = [&](const std::vector<double>& values, size_t expected,
                               const char* name) -> Result<void> {
        if (values.empty() || values.size() == expected) return {};
        return ctx.fail(field + "." + name, std::to_string(values.size()) + " values, expected " +
                                                std::to_string(expected));
    };
    if (auto r = checkSize(node.translation, 3, "translation"); !r) return makeError(r.error());
    if (auto r = checkSize(node.rotation, 4, "rotation"); !r) return makeError(r.error());
    if (auto r = checkSize(node.scale, 3, "scale"); !r) return makeError(r.error());
    glm::mat4 m(1.0f);
    if (!node.translation.empty()) {
        m = glm::translate(glm::mat4(1.0f), glm::vec3(node.translation[0], node.translation[1],
                                                      node.translation[2]));
    }
    if (!node.rotation.empty()) {
        // glTF stores x, y, z, w; glm's constructor takes w first.
        glm::quat q(float(node.rotation[3]), float(node.rotation[0]), float(node.rotation[1]),
                    float(node.rotation[2]));
        const float length = glm::length(q);
        if (std::isfinite(length) && length > 0.0f) m *= glm::mat4_cast(q / length);
    }
    if (!node.scale.empty()) {
        m = glm::scale(m, glm::vec3(node.scale[0], node.scale[1], node.scale[2]));
    }
    return m;
}

std::optional<LightData> makeLight(const LoadContext& ctx, const tinygltf::Light& light,
                                   const glm::mat4& world, const std::string& field) {
    LightData data;
    if (light.type == "directional") {
        data.type = LightType::Directional;
    } else if (light.type == "spot") {
        data.type = LightType::Spot;
    } else if (light.type != "point") {
        ctx.warn(field + ": light type '" + light.type + "' is unknown; light skipped");
        return std::nullopt;
    }
    if (light.color.size() == 3)
        data.color = glm::vec3(light.color[0], light.color[1], light.color[2]);
    data.intensity = float(light.intensity);
    data.range = float(std::max(light.range, 0.0));
    data.inner_cone = float(light.spot.innerConeAngle);
    data.outer_cone = float(light.spot.outerConeAngle);
    data.position = glm::vec3(world[3]);
    // Lights shine down their node's local -Z.
    const glm::vec3 direction = glm::mat3(world) * glm::vec3(0.0f, 0.0f, -1.0f);
    const float length = glm::length(direction);
    if (std::isfinite(length) && length > 0.0f) data.direction = direction / length;
    return data;
}

Result<void> placeLight(const LoadContext& ctx, const tinygltf::Node& node, const glm::mat4& world,
                        const std::string& field, SceneData& scene) {
    auto found = node.extensions.find("KHR_lights_punctual");
    if (found == node.extensions.end() || !found->second.IsObject()) return {};
    const std::string light_field = field + ".extensions.KHR_lights_punctual.light";
    const auto& index = found->second.Get("light");
    if (!index.IsNumber()) return ctx.fail(light_field, "missing or not a number");
    const int light = index.GetNumberAsInt();
    if (auto problem = rangeProblem(light, ctx.model.lights.size(), "lights"); !problem.empty()) {
        return ctx.fail(light_field, problem);
    }
    if (auto data = makeLight(ctx, ctx.model.lights[size_t(light)], world, light_field)) {
        scene.lights.push_back(*data);
    }
    return {};
}

void placeCamera(const LoadContext& ctx, const tinygltf::Camera& camera, const glm::mat4& world,
                 const std::string& field, SceneData& scene) {
    if (camera.type != "perspective") {
        ctx.warn(field + ": camera type '" + camera.type + "' is not supported; camera skipped");
        return;
    }
    CameraData data;
    data.name = camera.name;
    data.world = world;
    if (camera.perspective.yfov > 0.0) data.yfov = float(camera.perspective.yfov);
    if (camera.perspective.znear > 0.0) data.znear = float(camera.perspective.znear);
    data.zfar = float(std::max(camera.perspective.zfar, 0.0));
    scene.cameras.push_back(data);
}

// What one node contributes: a mesh instance, a camera, a light.
Result<void> placeNode(const LoadContext& ctx, int index, const glm::mat4& world,
                       SceneData& scene) {
    const auto& node = ctx.model.nodes[size_t(index)];
    const std::string field = indexed("nodes", size_t(index));
    if (node.mesh >= 0) {
        if (auto problem = rangeProblem(node.mesh, scene.meshes.size(), "meshes");
            !problem.empty()) {
            return ctx.fail(field + ".mesh", problem);
        }
        scene.instances.push_back(InstanceData{uint32_t(node.mesh), world, node.name});
    }
    if (node.camera >= 0) {
        if (auto problem = rangeProblem(node.camera, ctx.model.cameras.size(), "cameras");
            !problem.empty()) {
            return ctx.fail(field + ".camera", problem);
        }
        placeCamera(ctx, ctx.model.cameras[size_t(node.camera)], world,
                    indexed("cameras", size_t(node.camera)), scene);
    }
    return placeLight(ctx, node, world, field, scene);
}

struct RootNode {
    int node;
    std::string field;  // where the reference came from, for messages
};

// The default scene, else scene 0, else every node that is nobody's child.
Result<std::vector<RootNode>> sceneRoots(const LoadContext& ctx) {
    const auto& model = ctx.model;
    std::vector<RootNode> roots;
    if (model.scenes.empty()) {
        std::vector<bool> is_child(model.nodes.size(), false);
        for (const auto& node : model.nodes) {
            for (int child : node.children) {
                if (child >= 0 && size_t(child) < is_child.size()) is_child[size_t(child)] = true;
            }
        }
        for (size_t i = 0; i < model.nodes.size(); ++i) {
            if (!is_child[i]) roots.push_back({int(i), indexed("nodes", i)});
        }
        return roots;
    }
    const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (auto problem = rangeProblem(scene, model.scenes.size(), "scenes"); !problem.empty()) {
        return ctx.fail("scene", problem);
    }
    const auto& nodes = model.scenes[size_t(scene)].nodes;
    for (size_t k = 0; k < nodes.size(); ++k) {
        roots.push_back({nodes[k], indexed("scenes", size_t(scene)) + indexed(".nodes", k)});
    }
    return roots;
}

// Depth-first with an explicit stack: a deep hierarchy cannot overflow ours.
Result<void> placeNodes(const LoadContext& ctx, SceneData& scene) {
    auto roots = sceneRoots(ctx);
    if (!roots) return makeError(roots.error());
    struct Pending {
        RootNode ref;
        glm::mat4 parent;
    };
    std::vector<Pending> stack;
    for (auto it = roots->rbegin(); it != roots->rend(); ++it)
        stack.push_back({*it, glm::mat4(1.0f)});
    std::vector<bool> placed(ctx.model.nodes.size(), false);
    while (!stack.empty()) {
        const Pending pending = std::move(stack.back());
        stack.pop_back();
        const int index = pending.ref.node;
        if (auto problem = rangeProblem(index, ctx.model.nodes.size(), "nodes"); !problem.empty()) {
            return ctx.fail(pending.ref.field, problem);
        }
        // glTF nodes form strict trees; a second visit means a cycle or a
        // shared child, and following a cycle would never end.
        if (placed[size_t(index)]) {
            return ctx.fail(pending.ref.field, "node " + std::to_string(index) +
                                                   " appears twice in the node hierarchy");
        }
        placed[size_t(index)] = true;
        const auto& node = ctx.model.nodes[size_t(index)];
        auto local = localMatrix(ctx, node, indexed("nodes", size_t(index)));
        if (!local) return makeError(local.error());
        const glm::mat4 world = pending.parent * *local;
        if (auto r = placeNode(ctx, index, world, scene); !r) return r;
        for (size_t k = node.children.size(); k-- > 0;) {
            const std::string field = indexed("nodes", size_t(index)) + indexed(".children", k);
            stack.push_back({{node.children[k], field}, world});
        }
    }
    return {};
}

void computeBounds(SceneData& scene) {
    glm::vec3 lo(std::numeric_limits<float>::max());
    glm::vec3 hi(std::numeric_limits<float>::lowest());
    bool any = false;
    for (const auto& instance : scene.instances) {
        for (uint32_t p : scene.meshes[instance.mesh].primitives) {
            const PrimitiveData& primitive = scene.primitives[p];
            for (int corner = 0; corner < 8; ++corner) {
                const glm::vec3 local(
                    (corner & 1) ? primitive.bounds_max.x : primitive.bounds_min.x,
                    (corner & 2) ? primitive.bounds_max.y : primitive.bounds_min.y,
                    (corner & 4) ? primitive.bounds_max.z : primitive.bounds_min.z);
                const glm::vec3 world = glm::vec3(instance.world * glm::vec4(local, 1.0f));
                lo = glm::min(lo, world);
                hi = glm::max(hi, world);
                any = true;
            }
        }
    }
    scene.bounds_min = any ? lo : glm::vec3(0.0f);
    scene.bounds_max = any ? hi : glm::vec3(0.0f);
}

Result<SceneData> buildScene(const LoadContext& ctx, const std::string& base_dir,
                             const gltf::UriGuard& guard) {
    if (auto r = checkExtensions(ctx); !r) return makeError(r.error());
    if (auto r = gltf::checkImagesPresent(ctx, base_dir, guard); !r) return makeError(r.error());
    SceneData scene;
    scene.source = ctx.file;
    gltf::convertSamplers(ctx, scene);
    gltf::ImageTable images(ctx);
    if (auto r = gltf::convertMaterials(ctx, images, scene); !r) return makeError(r.error());
    if (auto r = gltf::convertMeshes(ctx, scene); !r) return makeError(r.error());
    if (auto r = placeNodes(ctx, scene); !r) return makeError(r.error());
    computeBounds(scene);
    return scene;
}

}  // namespace

Result<SceneData> loadGltf(const std::filesystem::path& path, const GltfLimits& limits) {
    const std::string file = path.string();
    gltf::UriGuard guard(path.parent_path());
    auto parsed = parseModel(path, file, limits, guard);
    if (!parsed) return makeError(parsed.error());
    const LoadContext ctx{file, parsed->model, limits};
    auto scene = buildScene(ctx, path.parent_path().string(), guard);
    // tinygltf's warnings are mostly about what buildScene then reports as an
    // error (a missing image); only worth showing for a scene that loaded.
    if (scene && !parsed->warnings.empty()) ctx.warn(oneLine(parsed->warnings));
    return scene;
}

}  // namespace lantern
