// SceneGpu on the real device (lavapipe): a scene the device cannot hold ends in an
// error that names the asset, not in a VK_CHECK abort. Out-of-memory is provoked with
// DeviceDesc::simulated_allocation_limit (lavapipe has the machine's memory behind it).
#include <doctest/doctest.h>

#include "GltfTestAssets.h"
#include "GpuTestUtil.h"
#include "render/SceneGpu.h"
#include "vk/Commands.h"
#include "vk/Device.h"

using namespace lantern;
using namespace lantern::test;

namespace {

std::string sessionError(const fs::path& scene, uint64_t allocation_limit) {
    session::RenderSessionDesc desc = sessionDesc(scene, 1, 64, 64);
    desc.device.simulated_allocation_limit = allocation_limit;
    auto session = session::RenderSession::create(desc);
    REQUIRE_FALSE(session.ok());
    MESSAGE(session.error());
    return session.error();
}

}  // namespace

TEST_CASE("scene upload: an image the device cannot allocate is an error naming it") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    addTexturedMaterial(asset, dir.path());  // a 256x256 image: 256 KiB and its mips
    const fs::path file = asset.writeGltf(dir.path(), "textured");
    const std::string error = sessionError(file, 64 * 1024);
    CHECK(error.find(file.string() + ": images[0] ('logo.png'): cannot allocate ") == 0);
    CHECK(error.find("KiB of device memory: VK_ERROR_OUT_OF_DEVICE_MEMORY") != std::string::npos);
}

TEST_CASE("scene upload: geometry the device cannot allocate is an error naming it") {
    TempDir dir;
    const fs::path file = quadAsset(true).writeGltf(dir.path(), "quad");
    const std::string error = sessionError(file, 128);  // 4 vertices are 288 bytes
    CHECK(error.find(file.string() + ": meshes: vertex buffer of 4 vertices: cannot allocate") ==
          0);
    CHECK(error.find("VK_ERROR_OUT_OF_DEVICE_MEMORY") != std::string::npos);
}

TEST_CASE("scene upload: an image over maxImageDimension2D is refused, nothing left behind") {
    vk::DeviceDesc desc;
    desc.validation = true;
    desc.quiet = true;
    auto device = vk::Device::create(desc);
    REQUIRE_MESSAGE(device.ok(), (device.ok() ? "" : device.error()));
    vk::ImmediateCommands commands(**device);
    const uint32_t side = (*device)->info().max_image_dimension_2d;
    SceneData scene;
    scene.source = "wide.gltf";
    ImageData image;
    image.source = "wide.gltf";
    image.field = "images[0] ('wide.png')";
    image.width = side + 1;
    image.height = 1;
    image.rgba.assign(size_t(image.width) * 4, 255);
    scene.images.push_back(image);
    auto gpu = render::SceneGpu::create(**device, commands, scene);
    REQUIRE_FALSE(gpu.ok());
    MESSAGE(gpu.error());
    CHECK(gpu.error() == "wide.gltf: images[0] ('wide.png'): " + std::to_string(side + 1) +
                             "x1 exceeds the device's largest image side (maxImageDimension2D " +
                             std::to_string(side) + ")");
    // What was uploaded before the refusal (buffers, the default texture) is freed
    // without a validation message, and the device still works.
    CHECK((*device)->validationErrorCount() == 0);
    scene.images.clear();
    auto fine = render::SceneGpu::create(**device, commands, scene);
    CHECK(fine.ok());
    CHECK((*device)->validationErrorCount() == 0);
}
