// The synchronization checks are shown able to fail: a barrier the graph
// derived is left out of a real plan, and both the CPU verifier
// (engine/graph/graph_verify.h) and the Khronos synchronization validation on the
// GPU report it. Graphics passes are recorded with VkRenderPass because
// Debian 12's layer misses hazards inside dynamic rendering.
#include "engine/graph/graph_verify.h"
#include "engine/vk/record.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

using test::GpuTest;
using test::reported;
using test::reported_ids;
constexpr VkFormat kHdr = VK_FORMAT_R16G16B16A16_SFLOAT;

// compute fill X -> compute copy X into Y: one RAW barrier on X in GENERAL.
struct ComputeChain {
  Graph g{"compute-chain"};
  ImageHandle x, y;
  ComputeChain() {
    x = g.create_image({"x", kHdr, ImageExtent::absolute(64, 64)});
    y = g.create_image({"y", kHdr, ImageExtent::absolute(64, 64)});
    PassId fill = g.add_pass("fill", PassType::Compute);
    x = g.write(fill, x, Access::StorageWriteCompute);
    ImageHandle xw = x;
    g.set_record(fill, [xw](PassContext& ctx) {
      const Pipeline& p = ctx.pipeline("test_fill", [](Device& d) {
        return create_compute_pipeline(
            d, "test_fill", "test_fill.comp",
            {{0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}}, 16);
      });
      vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
      DescriptorWriter().storage(0, ctx.image(xw).view).push(ctx.device, ctx.cmd, p);
      float value[4] = {1, 2, 3, 4};
      vkCmdPushConstants(ctx.cmd, p.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, 16, value);
      vkCmdDispatch(ctx.cmd, 8, 8, 1);
    });
    PassId copy = g.add_pass("copy", PassType::Compute);
    g.read(copy, x, Access::StorageReadCompute);
    y = g.write(copy, y, Access::StorageWriteCompute);
    ImageHandle xr = x, yw = y;
    g.set_record(copy, [xr, yw](PassContext& ctx) {
      const Pipeline& p = ctx.pipeline("test_copy", [](Device& d) {
        return create_compute_pipeline(
            d, "test_copy", "test_copy.comp",
            {{0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT},
             {1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}},
            0);
      });
      vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
      DescriptorWriter()
          .storage(0, ctx.image(xr).view)
          .storage(1, ctx.image(yw).view)
          .push(ctx.device, ctx.cmd, p);
      vkCmdDispatch(ctx.cmd, 8, 8, 1);
    });
    g.export_image(y, Access::TransferSrc);
  }
};

// Runs `g` once; returns the number of validation messages it caused.
int run_graph(Device& d, const Graph& g, const CompiledGraph& c,
              std::optional<std::pair<uint32_t, uint32_t>> drop = std::nullopt) {
  int before = validation_message_count();
  ImagePool pool;
  PipelineCache pipelines;
  Buffer ubo = create_buffer(d, "ubo", 256, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
  prepare_images(d, g, c, pool, {});
  VkCommandBuffer cmd = begin_commands(d);
  RecordOptions o;
  o.drop_barrier = drop;
  record_graph(d, pipelines, ubo, g, c, pool, cmd, o);
  submit_and_wait(d, cmd);
  vkDeviceWaitIdle(d.device);
  destroy_pool(d, pool);
  destroy_pipelines(d, pipelines);
  destroy_buffer(d, ubo);
  return validation_message_count() - before;
}

std::pair<uint32_t, uint32_t> find_barrier(const Graph& g, const CompiledGraph& c,
                                           const std::string& pass, const std::string& image) {
  for (uint32_t pos = 0; pos < c.order.size(); ++pos)
    if (g.passes()[c.order[pos].pass].name == pass)
      for (uint32_t i = 0; i < c.order[pos].barriers.size(); ++i)
        if (g.images()[c.order[pos].barriers[i].image].desc.name == image) return {pos, i};
  ADD_FAILURE() << "no barrier on " << image << " before " << pass;
  return {0, 0};
}

TEST_F(GpuTest, ComputeChainWithAllBarriersIsValidationClean) {
  auto d = create_device(validated());
  ComputeChain f;
  CompileResult r = f.g.compile(64, 64, [&](VkFormat fmt) { return format_features(*d, fmt); });
  ASSERT_TRUE(r.ok()) << r.error_text();
  EXPECT_TRUE(verify_plan(f.g, *r.graph).empty());
  EXPECT_EQ(run_graph(*d, f.g, *r.graph), 0);
}

TEST_F(GpuTest, DroppedComputeBarrierIsCaughtByVerifierAndSynchronizationValidation) {
  expect_validation_messages_ = true;
  auto d = create_device(validated());
  ComputeChain f;
  CompiledGraph c =
      *f.g.compile(64, 64, [&](VkFormat fmt) { return format_features(*d, fmt); }).graph;
  auto which = find_barrier(f.g, c, "copy", "x");
  const Barrier& b = c.order[which.first].barriers[which.second];
  ASSERT_EQ(b.old_layout, b.new_layout) << "a pure memory hazard, no layout change";
  CompiledGraph broken = c;
  broken.order[which.first].barriers.erase(broken.order[which.first].barriers.begin() +
                                           which.second);
  EXPECT_FALSE(verify_plan(f.g, broken).empty());
  set_validation_messages_expected(true);
  const int before = validation_message_count();
  EXPECT_GT(run_graph(*d, f.g, c, which), 0) << "synchronization validation missed the hazard";
  EXPECT_TRUE(reported(before, "SYNC-HAZARD-READ-AFTER-WRITE", {test::debug_name(*d, "[x view]")}))
      << "not the copy's read of x after the fill's write: " << reported_ids(before);
  set_validation_messages_expected(false);
}

// compute fill X, then a render pass that LOADs X and blends onto it: the
// barrier between a compute write and a colour attachment. (Debian 12's layer
// does not report a missing barrier between two successive render passes on
// the same attachment -- measured: a write then a LOAD or CLEAR pass with no
// barrier gave no message -- so that case is covered by the CPU verifier,
// engine/graph/graph_test.cpp, and this test uses the compute -> render pass case the
// layer does see.)
struct ComputeThenBlend {
  Graph g{"compute-then-blend"};
  ImageHandle x;
  ComputeThenBlend() {
    x = g.create_image({"x", kHdr, ImageExtent::absolute(64, 64)});
    PassId fill = g.add_pass("fill", PassType::Compute);
    x = g.write(fill, x, Access::StorageWriteCompute);
    ImageHandle xw = x;
    g.set_record(fill, [xw](PassContext& ctx) {
      const Pipeline& p = ctx.pipeline("test_fill", [](Device& d) {
        return create_compute_pipeline(
            d, "test_fill", "test_fill.comp",
            {{0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}}, 16);
      });
      vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
      DescriptorWriter().storage(0, ctx.image(xw).view).push(ctx.device, ctx.cmd, p);
      float value[4] = {1, 2, 3, 4};
      vkCmdPushConstants(ctx.cmd, p.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, 16, value);
      vkCmdDispatch(ctx.cmd, 8, 8, 1);
    });
    PassId blend = g.add_pass("blend", PassType::Graphics);
    x = g.write(blend, x, Access::ColorAttachmentBlend);
    g.set_record(blend, [](PassContext& ctx) {
      const Pipeline& pipe = ctx.pipeline("test_blend", [](Device& d) {
        GraphicsPipelineDesc desc;
        desc.name = "test_blend";
        desc.vertex_shader = "fullscreen.vert";
        desc.fragment_shader = "test_color.frag";
        desc.push_constant_size = 16;
        desc.color_formats = {kHdr};
        desc.blend = Blend::Additive;
        return create_graphics_pipeline(d, desc);
      });
      vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe.pipeline);
      float color[4] = {0.01f, 0.01f, 0.5f, 1.f};
      vkCmdPushConstants(ctx.cmd, pipe.layout, pipe.push_constant_stages, 0, 16, color);
      vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
    });
    g.export_image(x, Access::TransferSrc);
  }
};

TEST_F(GpuTest, DroppedBarrierBeforeARenderPassIsCaughtByValidation) {
  expect_validation_messages_ = true;
  auto d = create_device(validated());
  ComputeThenBlend f;
  CompiledGraph c =
      *f.g.compile(64, 64, [&](VkFormat fmt) { return format_features(*d, fmt); }).graph;
  EXPECT_TRUE(verify_plan(f.g, c).empty());
  EXPECT_EQ(run_graph(*d, f.g, c), 0) << "the full plan must be clean";
  auto which = find_barrier(f.g, c, "blend", "x");
  CompiledGraph broken = c;
  broken.order[which.first].barriers.erase(broken.order[which.first].barriers.begin() +
                                           which.second);
  EXPECT_FALSE(verify_plan(f.g, broken).empty());
  set_validation_messages_expected(true);
  const int before = validation_message_count();
  EXPECT_GT(run_graph(*d, f.g, c, which), 0) << "validation missed the missing barrier";
  EXPECT_TRUE(reported(before, "SYNC-HAZARD-READ-AFTER-WRITE", {"LOAD_OP_LOAD", "vkCmdDispatch"}))
      << "not the blend's read of x after the fill's write: " << reported_ids(before);
  set_validation_messages_expected(false);
}

}  // namespace
}  // namespace shafts
