// The render graph's memory on a device: transient images aliased by
// lifetime render exactly what they render with memory of their own, with
// validation and synchronization validation clean (the fixture fails a test
// on any message); a format override of the shielded sum changes its
// precision as the method with that precision does; and the device's refusal
// of an override is one line.
#include <algorithm>
#include <cmath>

#include "engine/frame/renderer.h"
#include "engine/graph/graph_verify.h"
#include "engine/vk/record.h"
#include "tests/gpu_fixture.h"
#include "tests/sample_scenes.h"

namespace shafts {
namespace {

using test::GpuTest;

TEST_F(GpuTest, EverySampleSceneAndMethodRendersBitIdenticalWithAliasingOnAndOff) {
  Renderer r(validated());
  for (const char* name : {"valley", "noon", "sky", "cumulus"}) {
    FrameSpec base = test::small(test::sample_scene(name), 64, 36);
    for (ShaftMethod m : kShaftMethods) {
      FrameSpec on = base;
      on.shaft_method = m;
      FrameSpec off = on;
      off.aliasing = false;
      // Aliased first, so the unaliased frame cannot be helped by contents
      // the aliased one left.
      RenderResult a = r.render(on), b = r.render(off);
      const std::string what = std::string(name) + " " + shaft_method_name(m);
      EXPECT_TRUE(a.aliasing) << what;
      EXPECT_FALSE(b.aliasing) << what;
      EXPECT_EQ(a.transient_bytes, b.transient_bytes) << what;
      if (on.has_shafts() && m == ShaftMethod::Subtract) {
        EXPECT_LT(a.aliased_transient_bytes, a.transient_bytes) << what << ": nothing aliased";
      }
      EXPECT_TRUE(a.hdr.rgba == b.hdr.rgba) << what << ": hdr differs";
      EXPECT_TRUE(a.ldr.rgba == b.ldr.rgba) << what << ": ldr differs";
      // A steady frame too (the persistent passes left out, other lifetimes).
      RenderResult a2 = r.render(on);
      EXPECT_TRUE(a2.hdr.rgba == b.hdr.rgba) << what << ": steady hdr differs";
    }
  }
}

// The device's memory peak after a frame is that frame's own: a small frame
// right after a large one of another configuration peaks where it does after
// itself (the bench's peak column; before, the count ran on from the large
// frame, whose blocks were still held when the small one began).
TEST_F(GpuTest, AFramesMemoryPeakIsItsOwnAfterALargerFrame) {
  Renderer r(validated());
  FrameSpec small = test::small(test::sample_scene("valley"), 640, 360);
  small.shaft_method = ShaftMethod::None;
  FrameSpec large = small;
  large.shaft_method = ShaftMethod::Froxel;
  large.froxel_depth = 128;
  r.render(small);
  r.render(small);
  const VkDeviceSize alone = device_memory_stats(r.device()).peak;
  r.render(large);
  const VkDeviceSize large_peak = device_memory_stats(r.device()).peak;
  ASSERT_GT(large_peak, alone) << "the large frame should need more memory";
  r.render(small);
  const VkDeviceSize after = device_memory_stats(r.device()).peak;
  EXPECT_LT(after, large_peak);
  // Within what the large frame leaves held by name (images outside the
  // shared blocks, such as the shafts' per-tile stats: 15 KiB measured).
  EXPECT_LE(after, alone + 64 * 1024);
  EXPECT_GE(after, alone);
}

// A chain a -> b -> c -> out in which c takes over a's memory: clean with the
// planned hand-over barrier; without its source scope, the synchronization
// validation sees c's layout transition race a's last read (the CPU verifier
// catches the same plan: engine/graph/graph_test.cpp).
TEST_F(GpuTest, TheHandOverBarrierIsWhatKeepsAliasedImagesApart) {
  auto d = create_device(validated());
  constexpr VkFormat kHdr = VK_FORMAT_R16G16B16A16_SFLOAT;
  Graph g{"alias-chain"};
  ImageHandle a = g.create_image({"a", kHdr, ImageExtent::absolute(64, 64)});
  ImageHandle b = g.create_image({"b", kHdr, ImageExtent::absolute(64, 64)});
  ImageHandle c = g.create_image({"c", kHdr, ImageExtent::absolute(64, 64)});
  ImageHandle out = g.create_image({"out", kHdr, ImageExtent::absolute(64, 64)});
  auto fill = [&](const char* pass, ImageHandle in, ImageHandle& target) {
    PassId p = g.add_pass(pass, PassType::Compute);
    if (in.valid()) g.read(p, in, Access::StorageReadCompute);
    target = g.write(p, target, Access::StorageWriteCompute);
    ImageHandle w = target;
    g.set_record(p, [w, in](PassContext& ctx) {
      if (in.valid()) {
        const Pipeline& pl = ctx.pipeline("test_copy", [](Device& dev) {
          return create_compute_pipeline(
              dev, "test_copy", "test_copy.comp",
              {{0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT},
               {1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}},
              0);
        });
        vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pl.pipeline);
        DescriptorWriter()
            .storage(0, ctx.image(in).view)
            .storage(1, ctx.image(w).view)
            .push(ctx.device, ctx.cmd, pl);
      } else {
        const Pipeline& pl = ctx.pipeline("test_fill", [](Device& dev) {
          return create_compute_pipeline(
              dev, "test_fill", "test_fill.comp",
              {{0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}}, 16);
        });
        vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pl.pipeline);
        DescriptorWriter().storage(0, ctx.image(w).view).push(ctx.device, ctx.cmd, pl);
        float value[4] = {1, 2, 3, 4};
        vkCmdPushConstants(ctx.cmd, pl.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, 16, value);
      }
      vkCmdDispatch(ctx.cmd, 8, 8, 1);
    });
  };
  fill("make_a", ImageHandle{}, a);
  fill("a_to_b", a, b);
  fill("b_to_c", b, c);
  fill("c_to_out", c, out);
  g.export_image(out, Access::TransferSrc);
  CompileOptions o;
  o.formats = [&](VkFormat f) { return format_features(*d, f); };
  o.memory = device_memory_query(*d);
  CompileResult r = g.compile(64, 64, o);
  ASSERT_TRUE(r.ok()) << r.error_text();
  const CompiledGraph& plan = *r.graph;
  const PhysicalImage *pa = plan.physical(a.id), *pc = plan.physical(c.id);
  ASSERT_NE(pa->block, UINT32_MAX);
  ASSERT_EQ(pa->block, pc->block);
  ASSERT_EQ(pa->offset, pc->offset) << "c is meant to take over a's memory";
  ASSERT_TRUE(verify_plan(g, plan).empty());

  auto run = [&](const CompiledGraph& c_plan) {
    int before = validation_message_count();
    ImagePool pool;
    PipelineCache pipelines;
    Buffer ubo = create_buffer(*d, "ubo", 256, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
    prepare_images(*d, g, c_plan, pool, {});
    EXPECT_EQ(pool.blocks.size(), c_plan.blocks.size());
    EXPECT_EQ(pool.bound.at(a.id)->memory, VkDeviceMemory(VK_NULL_HANDLE)) << "a has own memory";
    VkCommandBuffer cmd = begin_commands(*d);
    record_graph(*d, pipelines, ubo, g, c_plan, pool, cmd);
    submit_and_wait(*d, cmd);
    vkDeviceWaitIdle(d->device);
    destroy_pool(*d, pool);
    destroy_pipelines(*d, pipelines);
    destroy_buffer(*d, ubo);
    return validation_message_count() - before;
  };
  EXPECT_EQ(run(plan), 0);

  CompiledGraph broken = plan;
  for (PlannedPass& pp : broken.order)
    for (Barrier& bar : pp.barriers)
      if (bar.image == c.id && bar.old_layout == VK_IMAGE_LAYOUT_UNDEFINED) {
        bar.src_stages = VK_PIPELINE_STAGE_2_NONE;
        bar.src_access = 0;
      }
  EXPECT_FALSE(verify_plan(g, broken).empty());
  expect_validation_messages_ = true;
  const int before = validation_message_count();
  EXPECT_GT(run(broken), 0) << "synchronization validation missed the hand-over";
  // c's layout transition (a write) races a_to_b's read of a in the memory
  // they share: the layer sees it because both are made with
  // VK_IMAGE_CREATE_ALIAS_BIT and equal create infos (see transient_info).
  EXPECT_TRUE(test::reported(before, "SYNC-HAZARD-WRITE-AFTER-READ",
                             {test::debug_name(*d, "[c]"), "vkCmdDispatch"}))
      << "not c's layout transition after the read of a: " << test::reported_ids(before);
}

// Method subtract with its shielded sum overridden: in RGBA16F (its declared
// format) it is method subtract exactly; in RGBA32F it is method subtract32,
// whose only difference is that format. The two frames run the same shaders
// on the same inputs in the same order, so fp32 rounding leaves nothing
// between them: the same bytes (measured so at 64x36 and 640x360).
TEST_F(GpuTest, TheShieldedSumOverriddenToRgba32fIsMethodSubtract32) {
  Renderer r(validated());
  FrameSpec spec = test::small(test::sample_scene("valley"), 64, 36);
  spec.shaft_method = ShaftMethod::Subtract;
  RenderResult plain = r.render(spec);
  FrameSpec f16 = spec, f32 = spec, m32 = spec;
  f16.image_formats = {{"shafts_shielded", "R16G16B16A16_SFLOAT"}};
  f32.image_formats = {{"shafts_shielded", "R32G32B32A32_SFLOAT"}};
  m32.shaft_method = ShaftMethod::Subtract32;
  RenderResult r16 = r.render(f16), r32 = r.render(f32), s32 = r.render(m32);
  EXPECT_NE(r32.graph_text.find("shafts_shielded  R32G32B32A32_SFLOAT"), std::string::npos)
      << r32.graph_text;
  EXPECT_TRUE(r16.hdr.rgba == plain.hdr.rgba);
  EXPECT_TRUE(r32.hdr.rgba == s32.hdr.rgba);
  EXPECT_FALSE(r32.hdr.rgba == plain.hdr.rgba) << "the override changed nothing";
}

TEST_F(GpuTest, AnOverrideTheDeviceCannotUseIsRefusedInOneLine) {
  Renderer r(validated());
  FrameSpec spec = test::small(test::sample_scene("valley"), 64, 36);
  spec.shaft_method = ShaftMethod::Subtract;
  // A block-compressed format is no colour attachment on any device.
  spec.image_formats = {{"shafts_shielded", "BC1_RGBA_UNORM_BLOCK"}};
  try {
    r.graph_text(spec);
    ADD_FAILURE() << "the override was accepted";
  } catch (const std::runtime_error& e) {
    const std::string text = e.what();
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
    EXPECT_NE(text.find("image 'shafts_shielded' cannot be BC1_RGBA_UNORM_BLOCK: pass "
                        "'shafts_subtract' uses it as ColorAttachmentWrite, which the device "
                        "does not support"),
              std::string::npos)
        << text;
  }
}

}  // namespace
}  // namespace shafts
