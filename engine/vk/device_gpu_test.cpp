// Device, resources, pipelines and timer on a real Vulkan device (lavapipe in
// CI), always with the validation layer and synchronization validation on.
// Clean tests must leave the process-wide validation message count unchanged;
// the negative tests break a rule on purpose and must see it rise, which
// proves the check can fail.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <utility>

#include "engine/core/image_io.h"  // half_to_float
#include "engine/vk/barrier.h"
#include "engine/vk/device.h"
#include "engine/vk/gpu_timer.h"
#include "engine/vk/pass_builder.h"
#include "engine/vk/pipelines.h"
#include "engine/vk/resources.h"
#include "engine/vk/vk_check.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

constexpr VkFormat kRgba16f = VK_FORMAT_R16G16B16A16_SFLOAT;

void barrier(VkCommandBuffer cmd, const Image& image, VkImageLayout old_layout,
             VkImageLayout new_layout, VkPipelineStageFlags2 src_stages, VkAccessFlags2 src_access,
             VkPipelineStageFlags2 dst_stages, VkAccessFlags2 dst_access) {
  VkImageMemoryBarrier2 b =
      image_barrier(image.image, image_layers(image.aspect, 0, VK_REMAINING_ARRAY_LAYERS),
                    old_layout, new_layout, src_stages, src_access, dst_stages, dst_access);
  pipeline_barrier(cmd, {&b, 1});
}

constexpr VkPipelineStageFlags2 kCompute = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
constexpr VkAccessFlags2 kStorageWrite = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
constexpr VkPipelineStageFlags2 kColorOut = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;

// Which lavapipe this is: the driver's id, and the major version of the Mesa
// its driverInfo names ("Mesa 25.0.7"; 0 where it names none).
struct MesaDriver {
  bool lavapipe = false;
  int major = 0;
};
MesaDriver mesa_driver(const Device& d) {
  VkPhysicalDeviceDriverProperties driver = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 props = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &driver;
  vkGetPhysicalDeviceProperties2(d.physical, &props);
  MesaDriver m;
  m.lavapipe = driver.driverID == VK_DRIVER_ID_MESA_LLVMPIPE;
  const std::string info = driver.driverInfo;
  if (size_t at = info.find("Mesa "); at != std::string::npos)
    m.major = std::atoi(info.c_str() + at + 5);
  return m;
}

class DeviceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    DeviceOptions options;
    options.validate = true;  // the counter assertions mean nothing without it
    device_ = create_device(options);
  }
  static void TearDownTestSuite() {
    int before = validation_message_count();
    device_.reset();  // leaks and instance-level messages are reported here
    EXPECT_EQ(validation_message_count(), before);
  }
  void SetUp() override {
    ASSERT_TRUE(device_);
    messages_before_ = validation_message_count();
  }
  void TearDown() override {
    vkDeviceWaitIdle(device_->device);
    set_validation_messages_expected(false);
    if (!expect_messages_) {
      EXPECT_EQ(validation_message_count(), messages_before_);
    }
  }
  void expect_messages() {
    expect_messages_ = true;
    set_validation_messages_expected(true);
  }
  // For the negative tests: the messages seen since the test began.
  int new_messages() const { return validation_message_count() - messages_before_; }

  Image storage_image(const char* name, uint32_t w, uint32_t h) {
    return create_image(*device_, {name,
                                   kRgba16f,
                                   VK_IMAGE_TYPE_2D,
                                   {w, h, 1},
                                   1,
                                   VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                       VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT});
  }
  void dispatch_fill(VkCommandBuffer cmd, const Pipeline& p, const Image& image, float a, float b) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
    DescriptorWriter().storage(0, image.view).push(*device_, cmd, p);
    float value[4] = {a, b, 0, 0};
    vkCmdPushConstants(cmd, p.layout, p.push_constant_stages, 0, sizeof value, value);
    vkCmdDispatch(cmd, (image.extent.width + 7) / 8, (image.extent.height + 7) / 8, 1);
  }
  Pipeline fill_pipeline() {
    return create_compute_pipeline(
        *device_, "test fill", "test_fill.comp",
        {{0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}}, 16);
  }

  Pipeline copy_pipeline() {
    return create_compute_pipeline(
        *device_, "test copy", "test_copy.comp",
        {{0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT},
         {1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}},
        0);
  }
  void dispatch_copy(VkCommandBuffer cmd, const Pipeline& p, const Image& src, const Image& dst) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
    DescriptorWriter().storage(0, src.view).storage(1, dst.view).push(*device_, cmd, p);
    vkCmdDispatch(cmd, (dst.extent.width + 7) / 8, (dst.extent.height + 7) / 8, 1);
  }

  static std::unique_ptr<Device> device_;
  int messages_before_ = 0;
  bool expect_messages_ = false;
};
std::unique_ptr<Device> DeviceTest::device_;

TEST(VkCheck, MessageNamesCallResultAndProjectRelativePlace) {
  auto fake_call = [](int) { return VK_ERROR_OUT_OF_DEVICE_MEMORY; };
  try {
    VK_CHECK(fake_call(42));
    FAIL() << "no throw";
  } catch (const VulkanError& e) {
    EXPECT_EQ(e.result, VK_ERROR_OUT_OF_DEVICE_MEMORY);
    std::string what = e.what();
    EXPECT_EQ(
        what.rfind(
            "fake_call failed: VK_ERROR_OUT_OF_DEVICE_MEMORY (engine/vk/device_gpu_test.cpp:", 0),
        0u)
        << what;
  }
  EXPECT_NO_THROW(VK_CHECK(VK_SUCCESS));
  EXPECT_STREQ(vk_result_name(VK_ERROR_DEVICE_LOST), "VK_ERROR_DEVICE_LOST");
  EXPECT_STREQ(vk_result_name(VK_PIPELINE_COMPILE_REQUIRED), "VK_PIPELINE_COMPILE_REQUIRED");
}

TEST(Devices, ListAndSelect) {
  std::vector<std::string> lines = list_devices();
  ASSERT_FALSE(lines.empty());
  for (size_t i = 0; i < lines.size(); ++i) {
    std::cout << lines[i] << "\n";
    EXPECT_EQ(lines[i].rfind(std::to_string(i) + ": ", 0), 0u) << lines[i];
    EXPECT_NE(lines[i].find("] Vulkan "), std::string::npos) << lines[i];
  }
  DeviceOptions bad;
  bad.selector = "no such device anywhere";
  try {
    create_device(bad);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no device name contains"), std::string::npos) << e.what();
  }
  bad.selector = "99";
  EXPECT_THROW(create_device(bad), std::runtime_error);
}

TEST(Devices, CreateDestroyIsClean) {
  int before = validation_message_count();
  {
    DeviceOptions options;
    options.validate = true;
    options.selector = "0";
    std::unique_ptr<Device> d = create_device(options);
    EXPECT_TRUE(d->validation);
    EXPECT_NE(d->messenger, VK_NULL_HANDLE);
    EXPECT_NE(d->vkCmdPushDescriptorSetKHR, nullptr);
    EXPECT_NE(d->shadow_compare, VK_NULL_HANDLE);
    EXPECT_NE(format_features(*d, kRgba16f) & VK_FORMAT_FEATURE_2_STORAGE_IMAGE_BIT, 0u);
    EXPECT_NE(format_features(*d, VK_FORMAT_D32_SFLOAT) &
                  VK_FORMAT_FEATURE_2_SAMPLED_IMAGE_DEPTH_COMPARISON_BIT,
              0u);
  }
  EXPECT_EQ(validation_message_count(), before);
}

// Negative: a resource left alive at vkDestroyDevice is reported, so messages
// from teardown reach the counter too.
TEST(Devices, LeakAtDestroyIsReported) {
  int before = validation_message_count();
  bool named = false;
  {
    DeviceOptions options;
    options.validate = true;
    std::unique_ptr<Device> d = create_device(options);
    named = d->debug_utils;
    set_validation_messages_expected(true);
    Buffer leaked =
        create_buffer(*d, "leaked on purpose", 256, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
    (void)leaked;
  }
  set_validation_messages_expected(false);
  EXPECT_TRUE(
      test::reported(before, "VUID-vkDestroyDevice-device-", {named ? "leaked on purpose" : ""}))
      << "the leaked buffer was not reported at vkDestroyDevice (" << test::reported_ids(before)
      << ")";
}

TEST(Shaders, EmbeddedAndOverride) {
  std::span<const uint32_t> fill = shader_code("test_fill.comp");
  ASSERT_GT(fill.size(), 5u);
  EXPECT_EQ(fill[0], 0x07230203u);
  EXPECT_THROW(shader_code("no_such.comp"), std::runtime_error);

  // SHAFTS_SHADER_DIR/NAME.spv wins over the embedded code.
  std::filesystem::path dir = std::filesystem::temp_directory_path() / "shafts_shader_override";
  std::filesystem::create_directories(dir);
  std::span<const uint32_t> other = shader_code("test_color.frag");
  {
    std::ofstream f(dir / "test_fill.comp.spv", std::ios::binary);
    f.write(reinterpret_cast<const char*>(other.data()), other.size_bytes());
    std::ofstream g(dir / "test_fullscreen.vert.spv", std::ios::binary);
    g << "not spir-v";
  }
  setenv("SHAFTS_SHADER_DIR", dir.c_str(), 1);
  std::vector<uint32_t> loaded = load_shader_code("test_fill.comp");
  EXPECT_TRUE(std::equal(loaded.begin(), loaded.end(), other.begin(), other.end()));
  EXPECT_THROW(load_shader_code("test_fullscreen.vert"), std::runtime_error);
  std::vector<uint32_t> embedded = load_shader_code("test_color.frag");  // no file: embedded
  EXPECT_EQ(embedded.size(), other.size());
  unsetenv("SHAFTS_SHADER_DIR");
  std::filesystem::remove_all(dir);
}

TEST_F(DeviceTest, UploadReadbackRgba16f) {
  Device& d = *device_;
  MemoryStats before = device_memory_stats(d);
  const uint32_t w = 37, h = 23, layers = 3;  // odd sizes: no hidden row padding
  Image image = create_image(d, {"upload test",
                                 kRgba16f,
                                 VK_IMAGE_TYPE_2D,
                                 {w, h, 1},
                                 layers,
                                 VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                     VK_IMAGE_USAGE_SAMPLED_BIT});
  EXPECT_EQ(image.layer_views.size(), layers);
  EXPECT_GT(device_memory_stats(d).current, before.current);
  // Finite halves in [1, 2): 0x3c00 + mantissa.
  std::vector<uint16_t> texels(size_t(w) * h * layers * 4);
  for (size_t i = 0; i < texels.size(); ++i) texels[i] = uint16_t(0x3c00 + (i * 7) % 1024);
  upload_image(d, image, texels.data(), texels.size() * 2, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
               VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  for (uint32_t layer = 0; layer < layers; ++layer) {
    std::vector<uint8_t> back = readback_image(d, image, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                                               VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                                               VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, layer);
    size_t layer_bytes = size_t(w) * h * 8;
    ASSERT_EQ(back.size(), layer_bytes);
    EXPECT_EQ(std::memcmp(back.data(),
                          reinterpret_cast<const uint8_t*>(texels.data()) + layer * layer_bytes,
                          layer_bytes),
              0)
        << "layer " << layer;
    std::vector<float> rgba = to_rgba32f(back, kRgba16f);
    ASSERT_EQ(rgba.size(), size_t(w) * h * 4);
    size_t first = size_t(layer) * w * h * 4;
    EXPECT_EQ(rgba[0], half_to_float(texels[first]));
    EXPECT_GE(rgba[5], 1.f);
    EXPECT_LT(rgba[5], 2.f);
  }
  EXPECT_THROW(upload_image(d, image, texels.data(), 10, VK_IMAGE_LAYOUT_GENERAL, kCompute, 0),
               std::runtime_error);
  destroy_image(d, image);
  EXPECT_EQ(device_memory_stats(d).current, before.current);
  EXPECT_GT(device_memory_stats(d).peak, before.current);
}

TEST_F(DeviceTest, Upload3dAndDepth) {
  Device& d = *device_;
  Image volume =
      create_image(d, {"volume test",
                       VK_FORMAT_R32_SFLOAT,
                       VK_IMAGE_TYPE_3D,
                       {5, 4, 3},
                       1,
                       VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                           VK_IMAGE_USAGE_SAMPLED_BIT});
  std::vector<float> values(5 * 4 * 3);
  for (size_t i = 0; i < values.size(); ++i) values[i] = float(i) * 0.25f;
  upload_image(d, volume, values.data(), values.size() * 4,
               VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, kCompute,
               VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  std::vector<float> rgba =
      to_rgba32f(readback_image(d, volume, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, kCompute,
                                VK_ACCESS_2_SHADER_SAMPLED_READ_BIT),
                 VK_FORMAT_R32_SFLOAT);
  ASSERT_EQ(rgba.size(), values.size() * 4);
  for (size_t i = 0; i < values.size(); ++i) EXPECT_EQ(rgba[i * 4], values[i]);
  destroy_image(d, volume);

  Image depth = create_image(
      d, {"depth test",
          VK_FORMAT_D32_SFLOAT,
          VK_IMAGE_TYPE_2D,
          {8, 8, 1},
          1,
          VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
              VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT});
  EXPECT_EQ(depth.aspect, VkImageAspectFlags(VK_IMAGE_ASPECT_DEPTH_BIT));
  std::vector<float> depths(64);
  for (size_t i = 0; i < depths.size(); ++i) depths[i] = float(i) / 64.f;
  upload_image(d, depth, depths.data(), depths.size() * 4, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL,
               VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  rgba = to_rgba32f(
      readback_image(d, depth, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL,
                     VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT),
      VK_FORMAT_D32_SFLOAT);
  for (size_t i = 0; i < depths.size(); ++i) EXPECT_EQ(rgba[i * 4], depths[i]);
  destroy_image(d, depth);

  // Device-local buffer through staging.
  Buffer buffer =
      create_buffer(d, "upload buffer test", 256,
                    VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, false);
  upload_buffer(d, buffer, values.data(), values.size() * 4, kCompute,
                VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
  destroy_buffer(d, buffer);
}

TEST_F(DeviceTest, ComputeFillThroughPushDescriptors) {
  Device& d = *device_;
  Pipeline fill = fill_pipeline();
  Pipeline copy = copy_pipeline();
  Image a = storage_image("fill test", 40, 30);  // not a multiple of the 8x8 group
  Image b = storage_image("copy test", 40, 30);
  VkCommandBuffer cmd = begin_commands(d);
  barrier(cmd, a, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_NONE, 0,
          kCompute, kStorageWrite);
  barrier(cmd, b, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_NONE, 0,
          kCompute, kStorageWrite);
  dispatch_fill(cmd, fill, a, 0.5f, 7.f);
  // The barrier a render graph plans between a storage write and a storage read.
  barrier(cmd, a, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL, kCompute, kStorageWrite,
          kCompute, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
  dispatch_copy(cmd, copy, a, b);
  submit_and_wait(d, cmd);
  std::vector<float> fa = to_rgba32f(
      readback_image(d, a, VK_IMAGE_LAYOUT_GENERAL, kCompute, VK_ACCESS_2_SHADER_STORAGE_READ_BIT),
      kRgba16f);
  std::vector<float> fb =
      to_rgba32f(readback_image(d, b, VK_IMAGE_LAYOUT_GENERAL, kCompute, kStorageWrite), kRgba16f);
  ASSERT_EQ(fa.size(), 40u * 30u * 4u);
  ASSERT_EQ(fb.size(), fa.size());
  int wrong = 0;
  for (uint32_t y = 0; y < 30; ++y)
    for (uint32_t x = 0; x < 40; ++x) {
      const float* t = &fa[(y * 40 + x) * 4];
      const float* u = &fb[(y * 40 + x) * 4];
      wrong += t[0] != float(x) || t[1] != float(y) || t[2] != 0.5f || t[3] != 7.f;
      wrong += u[0] != t[0] || u[1] != t[1] || u[2] != t[2] || u[3] != t[3];
    }
  EXPECT_EQ(wrong, 0);
  // A write that does not match the pipeline's bindings is refused before Vulkan sees it.
  VkCommandBuffer cmd2 = begin_commands(d);
  EXPECT_THROW(DescriptorWriter().storage(3, a.view).push(d, cmd2, fill), std::runtime_error);
  EXPECT_THROW(DescriptorWriter().uniform(0, VK_NULL_HANDLE, 0, 16).push(d, cmd2, fill),
               std::runtime_error);
  EXPECT_THROW(DescriptorWriter().storage(0, a.view).push(d, cmd2, copy), std::runtime_error);
  submit_and_wait(d, cmd2);
  destroy_image(d, a);
  destroy_image(d, b);
  destroy_pipeline(d, fill);
  destroy_pipeline(d, copy);
}

TEST_F(DeviceTest, FullScreenTriangleThroughRenderPass) {
  Device& d = *device_;
  const uint32_t w = 33, h = 17;
  Image target =
      create_image(d, {"triangle target",
                       kRgba16f,
                       VK_IMAGE_TYPE_2D,
                       {w, h, 1},
                       1,
                       VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT});
  GraphicsPipelineDesc desc;
  desc.name = "test triangle";
  desc.vertex_shader = "test_fullscreen.vert";
  desc.fragment_shader = "test_color.frag";
  desc.push_constant_size = 16;
  desc.color_formats = {kRgba16f};
  Pipeline opaque = create_graphics_pipeline(d, desc);
  desc.name = "test triangle additive";
  desc.blend = Blend::Additive;
  Pipeline additive = create_graphics_pipeline(d, desc);

  VkRenderPass clear_pass = get_render_pass(
      d, {{kRgba16f, VK_ATTACHMENT_LOAD_OP_CLEAR, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}}, {});
  VkRenderPass load_pass = get_render_pass(
      d, {{kRgba16f, VK_ATTACHMENT_LOAD_OP_LOAD, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}}, {});
  EXPECT_EQ(clear_pass, get_render_pass(d,
                                        {{kRgba16f, VK_ATTACHMENT_LOAD_OP_CLEAR,
                                          VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}},
                                        {}));  // cached
  EXPECT_NE(clear_pass, load_pass);
  VkFramebuffer fb = get_framebuffer(d, clear_pass, {target.view}, w, h);
  EXPECT_EQ(fb, get_framebuffer(d, clear_pass, {target.view}, w, h));

  auto draw = [&](VkCommandBuffer cmd, VkRenderPass pass, const Pipeline& p, const float color[4]) {
    VkClearValue clear = {};
    VkRenderPassBeginInfo begin = {VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = pass;
    begin.framebuffer = get_framebuffer(d, pass, {target.view}, w, h);
    begin.renderArea = {{0, 0}, {w, h}};
    begin.clearValueCount = 1;
    begin.pClearValues = &clear;
    vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p.pipeline);
    VkViewport viewport = {0, 0, float(w), float(h), 0, 1};
    VkRect2D scissor = {{0, 0}, {w, h}};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    vkCmdPushConstants(cmd, p.layout, p.push_constant_stages, 0, 16, color);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRenderPass(cmd);
  };

  VkCommandBuffer cmd = begin_commands(d);
  begin_label(d, cmd, "triangle test");
  // The barriers a render graph would plan: discard into the attachment
  // layout, then write -> blend (read + write) between the two passes.
  barrier(cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
          VK_PIPELINE_STAGE_2_NONE, 0, kColorOut, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
  const float first[4] = {1.f, 1.f, 0.25f, 1.f};
  draw(cmd, clear_pass, opaque, first);
  barrier(cmd, target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
          VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, kColorOut,
          VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, kColorOut,
          VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
  const float second[4] = {0.f, 0.f, 0.5f, 2.f};
  draw(cmd, load_pass, additive, second);
  end_label(d, cmd);
  submit_and_wait(d, cmd);

  std::vector<float> rgba =
      to_rgba32f(readback_image(d, target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, kColorOut,
                                VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT),
                 kRgba16f);
  int wrong = 0;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const float* t = &rgba[(y * w + x) * 4];
      wrong += t[0] != float(x) || t[1] != float(y) || t[2] != 0.75f || t[3] != 3.f;
    }
  EXPECT_EQ(wrong, 0) << "texel 0: " << rgba[0] << " " << rgba[1] << " " << rgba[2] << " "
                      << rgba[3];

  size_t framebuffers = d.framebuffers.size();
  destroy_image(d, target);  // drops its framebuffers
  EXPECT_EQ(d.framebuffers.size(), framebuffers - 2);
  destroy_pipeline(d, opaque);
  destroy_pipeline(d, additive);
}

// GraphicsPipelineDesc::specialization reaches both stages; an id a stage
// does not declare is ignored, one given twice is refused.
TEST_F(DeviceTest, SpecializationConstantsReachBothStages) {
  Device& d = *device_;
  const uint32_t w = 4, h = 4;
  Image target =
      create_image(d, {"specialization target",
                       kRgba16f,
                       VK_IMAGE_TYPE_2D,
                       {w, h, 1},
                       1,
                       VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT});
  VkRenderPass pass = get_render_pass(
      d, {{kRgba16f, VK_ATTACHMENT_LOAD_OP_CLEAR, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}}, {});
  // Draws with the constants and returns texel (0, 0)'s red and green.
  auto render = [&](std::vector<SpecializationConstant> constants) {
    GraphicsPipelineDesc desc;
    desc.name = "test specialization";
    desc.vertex_shader = "test_specialized.vert";
    desc.fragment_shader = "test_specialized.frag";
    desc.color_formats = {kRgba16f};
    desc.specialization = std::move(constants);
    Pipeline p = create_graphics_pipeline(d, desc);
    VkCommandBuffer cmd = begin_commands(d);
    barrier(cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
            VK_PIPELINE_STAGE_2_NONE, 0, kColorOut, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
    VkClearValue clear = {};
    VkRenderPassBeginInfo begin = {VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = pass;
    begin.framebuffer = get_framebuffer(d, pass, {target.view}, w, h);
    begin.renderArea = {{0, 0}, {w, h}};
    begin.clearValueCount = 1;
    begin.pClearValues = &clear;
    vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p.pipeline);
    VkViewport viewport = {0, 0, float(w), float(h), 0, 1};
    VkRect2D scissor = {{0, 0}, {w, h}};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRenderPass(cmd);
    submit_and_wait(d, cmd);
    std::vector<float> rgba =
        to_rgba32f(readback_image(d, target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, kColorOut,
                                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT),
                   kRgba16f);
    destroy_pipeline(d, p);
    return std::pair<float, float>(rgba[0], rgba[1]);
  };
  EXPECT_EQ(render({}), std::pair(1.f, 2.f));                  // the shaders' defaults
  EXPECT_EQ(render({{0, 7}, {1, 11}}), std::pair(7.f, 11.f));  // each stage reads its own
  EXPECT_EQ(render({{1, 5}, {9, 3}}), std::pair(1.f, 5.f));    // 0 left at its default; 9 unused
  EXPECT_THROW(render({{0, 7}, {0, 8}}), std::runtime_error);
  destroy_image(d, target);
}

TEST_F(DeviceTest, GpuTimerGivesFiniteTimes) {
  Device& d = *device_;
  Pipeline p = fill_pipeline();
  Image image = storage_image("timer test", 256, 256);
  if (!has_capability(d, Capability::Timestamps))
    GTEST_SKIP() << "no timestamps (SHAFTS_DEVICE_WITHOUT): tests/capabilities_test.cpp "
                    "checks the timer without them";
  GpuTimer timer = create_gpu_timer(d, "test timer", 4);
  ASSERT_TRUE(timer.supported()) << "lavapipe has timestamps";
  VkCommandBuffer cmd = begin_commands(d);
  timer.reset(cmd);
  timer.begin(cmd, "fill");
  barrier(cmd, image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_NONE,
          0, kCompute, kStorageWrite);
  dispatch_fill(cmd, p, image, 1.f, 2.f);
  timer.end(cmd);
  timer.begin(cmd, "empty");
  timer.end(cmd);
  submit_and_wait(d, cmd);
  auto times = timer.read_ms(d);
  ASSERT_EQ(times.size(), 2u);
  EXPECT_EQ(times[0].first, "fill");
  for (auto& [name, ms] : times) {
    std::cout << "gpu time " << name << ": " << ms << " ms\n";
    EXPECT_TRUE(std::isfinite(ms)) << name;
    EXPECT_GE(ms, 0.0) << name;
  }
  timer.reset_host(d);
  EXPECT_TRUE(timer.read_ms(d).empty());
  destroy_gpu_timer(d, timer);
  destroy_image(d, image);
  destroy_pipeline(d, p);
}

// The per-pass counters against draws of known size, through record_graph
// (the renderer's path): a full-screen triangle writes every pixel once; the
// same drawn twice, twice; a shader that discards every other column writes
// half. Without RecordOptions::counters nothing is counted.
//
// What the Vulkan spec guarantees is asserted on any driver: written (precise
// occlusion) is exact; every written fragment was shaded (shaded >= written);
// shaded grows with coverage (twice the draws, at least as many; half
// discarded, at most as many). How many more than written an implementation
// shades is its own affair, so those facts are stated per driver version:
// - lavapipe runs the fragment shader on 4x4-pixel blocks and counts 16 per
//   block a triangle touches, and it clips the full-screen triangle into
//   triangles_clipped = 3 whose shared edges cross the screen, so a block on
//   such an edge is shaded once per triangle (measured on Mesa 22.3: 64x36
//   shades 2592 for 2304 pixels, 640x480 311040 for 307200, 33x17 848 for
//   561); an edge crosses at most w/4 + h/4 blocks.
// - Mesa 22.3's lavapipe counts a discarded invocation as shaded (the
//   half-discarded pass shades as much as the full one, 2592); Mesa 25's
//   counts only those that survive (1152, the written count).

TEST_F(DeviceTest, GpuTimerCountsFragmentsOfGraphicsPasses) {
  Device& d = *device_;
  if (!d.pipeline_statistics || !d.occlusion_precise || !has_capability(d, Capability::Timestamps))
    GTEST_SKIP() << "no queries or timestamps (SHAFTS_DEVICE_WITHOUT): "
                    "tests/capabilities_test.cpp checks the counters without them";
  ASSERT_TRUE(d.pipeline_statistics && d.occlusion_precise) << "lavapipe has both queries";
  const uint32_t w = 64, h = 36;  // even width: exactly half the columns are odd
  Graph g("counters");
  ImageHandle target = g.create_image({"target", kRgba16f, ImageExtent::absolute(w, h)});
  auto full_screen = [&](const char* name, const char* frag, uint32_t draws, ImageHandle in,
                         Access access) {
    PassBuilder b(g, name, PassType::Graphics);
    ImageHandle out = b.attach(in, access);
    b.record([name, frag, draws](PassContext& ctx, const PassBindings& bind) {
      const Pipeline& p = ctx.pipeline(name, [&](Device& dev) {
        GraphicsPipelineDesc desc;
        desc.name = name;
        desc.vertex_shader = "test_fullscreen.vert";
        desc.fragment_shader = frag;
        desc.push_constant_size = 16;
        desc.color_formats = {kRgba16f};
        desc.blend = Blend::Additive;
        return create_graphics_pipeline(dev, desc);
      });
      bind.push(ctx, p);
      const float color[4] = {0.f, 0.f, 1.f, 1.f};
      vkCmdPushConstants(ctx.cmd, p.layout, p.push_constant_stages, 0, 16, color);
      for (uint32_t i = 0; i < draws; ++i) vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
    });
    return out;
  };
  ImageHandle a = full_screen("once", "test_color.frag", 1, target, Access::ColorAttachmentWrite);
  ImageHandle b2 = full_screen("twice", "test_color.frag", 2, a, Access::ColorAttachmentBlend);
  ImageHandle c2 =
      full_screen("half", "test_discard_half.frag", 1, b2, Access::ColorAttachmentBlend);
  g.export_image(c2, Access::TransferSrc);
  CompileResult r = g.compile(w, h, [&](VkFormat f) { return format_features(d, f); });
  ASSERT_TRUE(r.ok()) << r.error_text();

  GpuTimer timer = create_gpu_timer(d, "counter test", 8);
  ASSERT_TRUE(timer.supported() && timer.can_count());
  ImagePool pool;
  PipelineCache pipelines;
  Buffer ubo = create_buffer(d, "ubo", 256, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
  prepare_images(d, g, *r.graph, pool, {});
  auto run = [&](bool counters) {
    VkCommandBuffer cmd = begin_commands(d);
    timer.reset(cmd);
    RecordOptions o;
    o.timer = &timer;
    o.counters = counters;
    record_graph(d, pipelines, ubo, g, *r.graph, pool, cmd, o);
    submit_and_wait(d, cmd);
    return timer.read_counters(d);
  };
  std::vector<PassCounters> n = run(true);
  ASSERT_EQ(n.size(), 3u);
  const int64_t px = int64_t(w) * h;
  // The spec's guarantees.
  EXPECT_EQ(n[0].triangles, 1);
  EXPECT_EQ(n[1].triangles, 2);
  EXPECT_EQ(n[0].fragments_written, px);
  EXPECT_EQ(n[1].fragments_written, 2 * px);
  EXPECT_EQ(n[2].fragments_written, px / 2);
  for (const PassCounters& k : n) EXPECT_GE(k.fragments_shaded, k.fragments_written);
  EXPECT_GE(n[1].fragments_shaded, n[0].fragments_shaded);
  EXPECT_LE(n[2].fragments_shaded, n[0].fragments_shaded);
  // lavapipe's, by Mesa version (the comment above).
  const MesaDriver mesa = mesa_driver(d);
  if (mesa.lavapipe) {
    const int64_t shared_edges = std::max<int64_t>(n[0].triangles_clipped - 1, 0);
    EXPECT_LE(n[0].fragments_shaded, px + shared_edges * 16 * (w / 4 + h / 4));
    EXPECT_EQ(n[1].fragments_shaded, 2 * n[0].fragments_shaded);
    if (mesa.major == 22) {
      EXPECT_EQ(n[2].fragments_shaded, n[0].fragments_shaded);
    } else if (mesa.major == 25) {
      EXPECT_EQ(n[2].fragments_shaded, n[2].fragments_written);
    }
  }
  for (const PassCounters& k : run(false)) EXPECT_FALSE(k.counted());
  destroy_pool(d, pool);
  destroy_pipelines(d, pipelines);
  destroy_buffer(d, ubo);
  destroy_gpu_timer(d, timer);
}

// Negative: a dispatch reads (readonly) what the dispatch before it wrote,
// with no barrier between them: read-after-write. (Write-after-write between
// two dispatches would not do: the 1.3.239 layer suppresses WAW hazards
// between descriptor accesses, and counts a read-write storage image as a
// write only.)
TEST_F(DeviceTest, MissingBarrierBetweenDispatchesIsReported) {
  expect_messages();
  Device& d = *device_;
  Pipeline fill = fill_pipeline();
  Pipeline copy = copy_pipeline();
  Image a = storage_image("raw test src", 16, 16);
  Image b = storage_image("raw test dst", 16, 16);
  VkCommandBuffer cmd = begin_commands(d);
  barrier(cmd, a, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_NONE, 0,
          kCompute, kStorageWrite);
  barrier(cmd, b, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_NONE, 0,
          kCompute, kStorageWrite);
  dispatch_fill(cmd, fill, a, 1.f, 0.f);
  int before = validation_message_count();
  dispatch_copy(cmd, copy, a, b);  // no barrier: RAW hazard on a
  EXPECT_TRUE(test::reported(before, "SYNC-HAZARD-READ-AFTER-WRITE",
                             {test::debug_name(d, "raw test src"), "vkCmdDispatch"}))
      << "synchronization validation missed a compute->compute RAW hazard on the source ("
      << test::reported_ids(before) << ")";
  submit_and_wait(d, cmd);
  destroy_image(d, a);
  destroy_image(d, b);
  destroy_pipeline(d, fill);
  destroy_pipeline(d, copy);
}

// Negative: the same RAW hazard split over two submissions with no wait
// between them (as consecutive frames are): only submit-time synchronization
// validation sees it, which create_device turns on.
TEST_F(DeviceTest, MissingBarrierBetweenSubmitsIsReported) {
  expect_messages();
  Device& d = *device_;
  Pipeline fill = fill_pipeline();
  Pipeline copy = copy_pipeline();
  Image a = storage_image("submit test src", 16, 16);
  Image b = storage_image("submit test dst", 16, 16);
  VkCommandBuffer cmds[2];
  VkCommandBufferAllocateInfo alloc = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = d.command_pool;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 2;
  VK_CHECK(vkAllocateCommandBuffers(d.device, &alloc, cmds));
  set_debug_name(d, cmds[0], "submit test writer");
  set_debug_name(d, cmds[1], "submit test reader");
  VkCommandBufferBeginInfo begin = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  VK_CHECK(vkBeginCommandBuffer(cmds[0], &begin));
  barrier(cmds[0], a, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_NONE,
          0, kCompute, kStorageWrite);
  barrier(cmds[0], b, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_NONE,
          0, kCompute, kStorageWrite);
  dispatch_fill(cmds[0], fill, a, 1.f, 0.f);
  VK_CHECK(vkEndCommandBuffer(cmds[0]));
  VK_CHECK(vkBeginCommandBuffer(cmds[1], &begin));
  dispatch_copy(cmds[1], copy, a, b);  // no barrier: RAW hazard on a, across submits
  VK_CHECK(vkEndCommandBuffer(cmds[1]));
  int before = validation_message_count();
  for (VkCommandBuffer c : cmds) {
    VkCommandBufferSubmitInfo info = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
    info.commandBuffer = c;
    VkSubmitInfo2 submit = {VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
    submit.commandBufferInfoCount = 1;
    submit.pCommandBufferInfos = &info;
    VK_CHECK(vkQueueSubmit2(d.queue, 1, &submit, VK_NULL_HANDLE));
  }
  VK_CHECK(vkQueueWaitIdle(d.queue));
  EXPECT_TRUE(
      test::reported(before, "SYNC-HAZARD-READ-AFTER-WRITE", {test::debug_name(d, "submit test")}))
      << "submit-time synchronization validation missed a RAW hazard between submits ("
      << test::reported_ids(before) << ")";
  vkFreeCommandBuffers(d.device, d.command_pool, 2, cmds);
  destroy_image(d, a);
  destroy_image(d, b);
  destroy_pipeline(d, fill);
  destroy_pipeline(d, copy);
}

// Negative: a compute write followed by a render pass that loads the same
// image, with no barrier. The render pass has no synchronizing subpass
// dependencies, so the hazard must be reported inside it (this is why graphics
// passes use VkRenderPass rather than dynamic rendering).
TEST_F(DeviceTest, MissingBarrierBeforeRenderPassIsReported) {
  expect_messages();
  Device& d = *device_;
  Pipeline fill = fill_pipeline();
  Image image = storage_image("render pass hazard test", 16, 16);
  GraphicsPipelineDesc desc;
  desc.name = "hazard triangle";
  desc.vertex_shader = "test_fullscreen.vert";
  desc.fragment_shader = "test_color.frag";
  desc.push_constant_size = 16;
  desc.color_formats = {kRgba16f};
  desc.blend = Blend::PremultipliedOver;
  Pipeline draw = create_graphics_pipeline(d, desc);
  // GENERAL throughout, so no layout transition is needed anywhere and the
  // only thing missing is the execution and memory dependency.
  VkRenderPass pass =
      get_render_pass(d, {{kRgba16f, VK_ATTACHMENT_LOAD_OP_LOAD, VK_IMAGE_LAYOUT_GENERAL}}, {});
  VkCommandBuffer cmd = begin_commands(d);
  barrier(cmd, image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_NONE,
          0, kCompute, kStorageWrite);
  dispatch_fill(cmd, fill, image, 1.f, 0.f);
  int before_pass = validation_message_count();
  VkRenderPassBeginInfo begin = {VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  begin.renderPass = pass;
  begin.framebuffer = get_framebuffer(d, pass, {image.view}, 16, 16);
  begin.renderArea = {{0, 0}, {16, 16}};
  vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, draw.pipeline);
  VkViewport viewport = {0, 0, 16, 16, 0, 1};
  VkRect2D scissor = {{0, 0}, {16, 16}};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &scissor);
  const float color[4] = {0, 0, 0, 0};
  vkCmdPushConstants(cmd, draw.layout, draw.push_constant_stages, 0, 16, color);
  vkCmdDraw(cmd, 3, 1, 0, 0);
  vkCmdEndRenderPass(cmd);
  EXPECT_TRUE(test::reported(before_pass, "SYNC-HAZARD-READ-AFTER-WRITE",
                             {"LOAD_OP_LOAD", "vkCmdDispatch"}))
      << "no RAW hazard reported for the render pass's load of a compute-written image ("
      << test::reported_ids(before_pass) << ")";
  submit_and_wait(d, cmd);
  destroy_image(d, image);
  destroy_pipeline(d, fill);
  destroy_pipeline(d, draw);
}

}  // namespace
}  // namespace shafts
