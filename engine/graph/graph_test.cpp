// CPU tests of the render graph: every phase runs without a device.
#include "engine/graph/graph.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "engine/graph/graph_verify.h"
#include "tests/graph_testing.h"

namespace shafts {
namespace {

constexpr VkFormat kHdr = VK_FORMAT_R16G16B16A16_SFLOAT;
constexpr VkFormat kLdr = VK_FORMAT_R8G8B8A8_UNORM;

VkFormatFeatureFlags2 all_features(VkFormat) { return ~VkFormatFeatureFlags2(0); }

CompiledGraph compile_ok(const Graph& g, uint32_t w = 640, uint32_t h = 480) {
  CompileResult r = g.compile(w, h, all_features);
  EXPECT_TRUE(r.ok()) << r.error_text();
  return r.ok() ? *r.graph : CompiledGraph{};
}

std::string errors_of(const Graph& g, const FormatFeatureQuery& f = all_features) {
  CompileResult r = g.compile(640, 480, f);
  EXPECT_FALSE(r.ok());
  return r.error_text();
}

std::vector<std::string> pass_names(const Graph& g, const CompiledGraph& c) {
  std::vector<std::string> out;
  for (const auto& pp : c.order) out.push_back(g.passes()[pp.pass].name);
  return out;
}

// The shape of the foundation's sky frame, plus a debug pass nobody reads.
struct SkyFrame {
  Graph g{"sky-frame"};
  ImageHandle gsun, dome, hdr, ldr, debug;
  PassId p_gsun, p_integrate, p_sky, p_debug, p_output;
  SkyFrame() {
    gsun = g.create_image({"gsun_table", kHdr, ImageExtent::absolute(256, 64)});
    dome = g.create_image({"sky_dome", kHdr, ImageExtent::absolute(256, 128)});
    hdr = g.create_image({"hdr", kHdr, ImageExtent::relative()});
    ldr = g.create_image({"ldr", kLdr, ImageExtent::relative()});
    debug = g.create_image({"debug_view", kHdr, ImageExtent::relative(0.5f)});
    p_gsun = g.add_pass("gsun", PassType::Compute);
    gsun = g.write(p_gsun, gsun, Access::StorageWriteCompute);
    p_integrate = g.add_pass("sky_integrate", PassType::Graphics);
    g.read(p_integrate, gsun, Access::SampledFragment);
    dome = g.write(p_integrate, dome, Access::ColorAttachmentWrite);
    p_sky = g.add_pass("sky", PassType::Graphics);
    g.read(p_sky, dome, Access::SampledFragment);
    hdr = g.write(p_sky, hdr, Access::ColorAttachmentWrite);
    p_debug = g.add_pass("debug", PassType::Compute);
    g.read(p_debug, hdr, Access::SampledCompute);
    debug = g.write(p_debug, debug, Access::StorageWriteCompute);
    p_output = g.add_pass("output", PassType::Compute);
    g.read(p_output, hdr, Access::SampledCompute);
    ldr = g.write(p_output, ldr, Access::StorageWriteCompute);
    g.export_image(hdr, Access::TransferSrc);
    g.export_image(ldr, Access::TransferSrc);
  }
};

const Barrier* barrier_on(const Graph& g, const CompiledGraph& c, const std::string& pass,
                          const std::string& image) {
  for (const auto& pp : c.order)
    if (g.passes()[pp.pass].name == pass)
      for (const Barrier& b : pp.barriers)
        if (g.images()[b.image].desc.name == image) return &b;
  return nullptr;
}

TEST(GraphCull, PassWhoseOutputNobodyNeedsIsCulledWithReason) {
  SkyFrame f;
  CompiledGraph c = compile_ok(f.g);
  EXPECT_EQ(pass_names(f.g, c),
            (std::vector<std::string>{"gsun", "sky_integrate", "sky", "output"}));
  ASSERT_EQ(c.culled.size(), 1u);
  EXPECT_EQ(f.g.passes()[c.culled[0].pass].name, "debug");
  EXPECT_NE(c.culled[0].reason.find("'debug_view' v1"), std::string::npos) << c.culled[0].reason;
  ASSERT_EQ(c.culled_images.size(), 1u);
  EXPECT_EQ(f.g.images()[c.culled_images[0]].desc.name, "debug_view");
  EXPECT_EQ(c.physical(f.debug.id), nullptr);
}

TEST(GraphCull, ChainsAreCulledTransitivelyAndSideEffectsKept) {
  Graph g;
  ImageHandle a = g.create_image({"a", kHdr});
  ImageHandle b = g.create_image({"b", kHdr});
  PassId pa = g.add_pass("make_a", PassType::Compute);
  a = g.write(pa, a, Access::StorageWriteCompute);
  PassId pb = g.add_pass("make_b", PassType::Compute);
  g.read(pb, a, Access::SampledCompute);
  b = g.write(pb, b, Access::StorageWriteCompute);
  PassId ps = g.add_pass("host_log", PassType::Compute);
  g.read(ps, a, Access::SampledCompute);
  CompiledGraph none = compile_ok(g);
  EXPECT_TRUE(none.order.empty());
  EXPECT_EQ(none.culled.size(), 3u);
  g.set_side_effect(ps);
  CompiledGraph c = compile_ok(g);
  EXPECT_EQ(pass_names(g, c), (std::vector<std::string>{"make_a", "host_log"}));
}

TEST(GraphOrder, FollowsDataFlowNotDeclarationOrder) {
  Graph g;
  ImageHandle x = g.create_image({"x", kHdr});
  ImageHandle y = g.create_image({"y", kHdr});
  PassId consumer = g.add_pass("consumer", PassType::Compute);  // declared first
  PassId producer = g.add_pass("producer", PassType::Compute);
  x = g.write(producer, x, Access::StorageWriteCompute);
  g.read(consumer, x, Access::SampledCompute);
  y = g.write(consumer, y, Access::StorageWriteCompute);
  g.export_image(y, Access::TransferSrc);
  CompiledGraph c = compile_ok(g);
  EXPECT_EQ(pass_names(g, c), (std::vector<std::string>{"producer", "consumer"}));
}

TEST(GraphOrder, WriteWaitsForEveryReaderOfTheVersionItOverwrites) {
  Graph g;
  ImageHandle x = g.create_image({"x", kHdr});
  ImageHandle r1 = g.create_image({"r1", kHdr});
  PassId p0 = g.add_pass("write1", PassType::Compute);
  x = g.write(p0, x, Access::StorageWriteCompute);
  PassId overwrite = g.add_pass("write2", PassType::Compute);  // declared before the reader
  PassId reader = g.add_pass("reader", PassType::Compute);
  g.read(reader, x, Access::SampledCompute);
  r1 = g.write(reader, r1, Access::StorageWriteCompute);
  x = g.write(overwrite, x, Access::StorageWriteCompute);
  g.export_image(x, Access::TransferSrc);
  g.export_image(r1, Access::TransferSrc);
  CompiledGraph c = compile_ok(g);
  EXPECT_EQ(pass_names(g, c), (std::vector<std::string>{"write1", "reader", "write2"}));
}

TEST(GraphBarriers, FirstUseComesFromUndefinedWithNoSource) {
  SkyFrame f;
  CompiledGraph c = compile_ok(f.g);
  const Barrier* b = barrier_on(f.g, c, "gsun", "gsun_table");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->old_layout, VK_IMAGE_LAYOUT_UNDEFINED);
  EXPECT_EQ(b->new_layout, VK_IMAGE_LAYOUT_GENERAL);
  EXPECT_EQ(b->src_stages, VK_PIPELINE_STAGE_2_NONE);
  EXPECT_EQ(b->src_access, VK_ACCESS_2_NONE);
  EXPECT_EQ(b->dst_stages, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT);
  EXPECT_EQ(b->dst_access, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
}

TEST(GraphBarriers, WriteThenSampleTransitionsWithNarrowMasks) {
  SkyFrame f;
  CompiledGraph c = compile_ok(f.g);
  const Barrier* b = barrier_on(f.g, c, "sky", "sky_dome");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->old_layout, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
  EXPECT_EQ(b->new_layout, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  EXPECT_EQ(b->src_stages, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT);
  EXPECT_EQ(b->src_access, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
  EXPECT_EQ(b->dst_stages, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT);
  EXPECT_EQ(b->dst_access, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
}

TEST(GraphBarriers, SampleThenSampleInTheSameLayoutNeedsNone) {
  Graph g;
  ImageHandle x = g.create_image({"x", kHdr});
  ImageHandle a = g.create_image({"a", kHdr});
  ImageHandle b = g.create_image({"b", kHdr});
  PassId w = g.add_pass("w", PassType::Compute);
  x = g.write(w, x, Access::StorageWriteCompute);
  PassId r1 = g.add_pass("r1", PassType::Compute);
  g.read(r1, x, Access::SampledCompute);
  a = g.write(r1, a, Access::StorageWriteCompute);
  PassId r2 = g.add_pass("r2", PassType::Compute);
  g.read(r2, x, Access::SampledCompute);
  b = g.write(r2, b, Access::StorageWriteCompute);
  g.export_image(a, Access::TransferSrc);
  g.export_image(b, Access::TransferSrc);
  CompiledGraph c = compile_ok(g);
  EXPECT_NE(barrier_on(g, c, "r1", "x"), nullptr);
  EXPECT_EQ(barrier_on(g, c, "r2", "x"), nullptr);
}

TEST(GraphBarriers, ReadFromANewStageGetsAVisibilityBarrierWithoutTransition) {
  Graph g;
  ImageHandle x = g.create_image({"x", kHdr});
  ImageHandle a = g.create_image({"a", kHdr});
  ImageHandle b = g.create_image({"b", kHdr});
  PassId w = g.add_pass("w", PassType::Compute);
  x = g.write(w, x, Access::StorageWriteCompute);
  PassId r1 = g.add_pass("r1", PassType::Compute);
  g.read(r1, x, Access::SampledCompute);
  a = g.write(r1, a, Access::StorageWriteCompute);
  PassId r2 = g.add_pass("r2", PassType::Graphics);
  g.read(r2, x, Access::SampledFragment);
  b = g.write(r2, b, Access::ColorAttachmentWrite);
  g.export_image(a, Access::TransferSrc);
  g.export_image(b, Access::TransferSrc);
  CompiledGraph c = compile_ok(g);
  const Barrier* bar = barrier_on(g, c, "r2", "x");
  ASSERT_NE(bar, nullptr);
  EXPECT_EQ(bar->old_layout, bar->new_layout);
  EXPECT_EQ(bar->dst_stages, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT);
  EXPECT_TRUE(verify_plan(g, c).empty());
}

TEST(GraphBarriers, SampleThenWriteWaitsForTheReadsAndDiscards) {
  Graph g;
  ImageHandle x = g.create_image({"x", kHdr});
  ImageHandle a = g.create_image({"a", kHdr});
  PassId w = g.add_pass("w", PassType::Graphics);
  x = g.write(w, x, Access::ColorAttachmentWrite);
  PassId r = g.add_pass("r", PassType::Graphics);
  g.read(r, x, Access::SampledFragment);
  a = g.write(r, a, Access::ColorAttachmentWrite);
  PassId w2 = g.add_pass("w2", PassType::Compute);
  x = g.write(w2, x, Access::StorageWriteCompute);
  g.export_image(a, Access::TransferSrc);
  g.export_image(x, Access::TransferSrc);
  CompiledGraph c = compile_ok(g);
  const Barrier* bar = barrier_on(g, c, "w2", "x");
  ASSERT_NE(bar, nullptr);
  EXPECT_TRUE(bar->src_stages & VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT);
  EXPECT_EQ(bar->old_layout, VK_IMAGE_LAYOUT_UNDEFINED) << "a full overwrite discards";
  EXPECT_EQ(bar->new_layout, VK_IMAGE_LAYOUT_GENERAL);
  EXPECT_TRUE(verify_plan(g, c).empty());
}

TEST(GraphBarriers, ReadModifyWriteKeepsContentsAndOrdersAfterTheWrite) {
  Graph g;
  ImageHandle x = g.create_image({"x", kHdr});
  PassId a = g.add_pass("draw", PassType::Graphics);
  x = g.write(a, x, Access::ColorAttachmentWrite);
  PassId b = g.add_pass("blend", PassType::Graphics);
  x = g.write(b, x, Access::ColorAttachmentBlend);
  g.export_image(x, Access::TransferSrc);
  CompiledGraph c = compile_ok(g);
  const Barrier* bar = barrier_on(g, c, "blend", "x");
  ASSERT_NE(bar, nullptr);
  EXPECT_EQ(bar->old_layout, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
  EXPECT_EQ(bar->new_layout, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
  EXPECT_EQ(bar->src_access, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
  EXPECT_EQ(bar->dst_access,
            VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
}

TEST(GraphBarriers, ExportGoesToTheReadbackLayout) {
  SkyFrame f;
  CompiledGraph c = compile_ok(f.g);
  ASSERT_EQ(c.final_barriers.size(), 2u);
  for (const Barrier& b : c.final_barriers) {
    EXPECT_EQ(b.new_layout, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    EXPECT_EQ(b.dst_stages, VK_PIPELINE_STAGE_2_TRANSFER_BIT);
    EXPECT_EQ(b.dst_access, VK_ACCESS_2_TRANSFER_READ_BIT);
  }
  EXPECT_TRUE(c.physical(f.hdr.id)->usage & VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  EXPECT_TRUE(c.physical(f.hdr.id)->usage & VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT);
  EXPECT_TRUE(c.physical(f.hdr.id)->usage & VK_IMAGE_USAGE_SAMPLED_BIT);
}

TEST(GraphBarriers, ImportedPersistentImageInItsLayoutIsReadWithoutBarrier) {
  Graph g;
  ImageHandle dome = g.import_image({"sky_dome", kHdr, ImageExtent::absolute(256, 128)},
                                    {Access::SampledFragment, true});
  ImageHandle hdr = g.create_image({"hdr", kHdr});
  PassId p = g.add_pass("sky", PassType::Graphics);
  g.read(p, dome, Access::SampledFragment);
  hdr = g.write(p, hdr, Access::ColorAttachmentWrite);
  g.export_image(hdr, Access::TransferSrc);
  CompiledGraph c = compile_ok(g);
  EXPECT_EQ(barrier_on(g, c, "sky", "sky_dome"), nullptr);
  EXPECT_TRUE(verify_plan(g, c).empty());
}

TEST(GraphBarriers, RelativeExtentsResolveAgainstTheOutput) {
  SkyFrame f;
  CompiledGraph c = compile_ok(f.g, 1000, 500);
  EXPECT_EQ(c.physical(f.hdr.id)->width, 1000u);
  EXPECT_EQ(c.physical(f.hdr.id)->height, 500u);
  EXPECT_EQ(c.physical(f.gsun.id)->width, 256u);
}

// ---- every validation error -------------------------------------------------

TEST(GraphValidate, ReadOfSomethingNobodyWrote) {
  Graph g;
  ImageHandle x = g.create_image({"x", kHdr});
  ImageHandle y = g.create_image({"y", kHdr});
  PassId p = g.add_pass("reader", PassType::Compute);
  g.read(p, x, Access::SampledCompute);
  y = g.write(p, y, Access::StorageWriteCompute);
  g.export_image(y, Access::TransferSrc);
  std::string e = errors_of(g);
  EXPECT_NE(e.find("pass 'reader' reads 'x', which no pass wrote"), std::string::npos) << e;
}

TEST(GraphValidate, Cycle) {
  Graph g;
  ImageHandle x = g.create_image({"x", kHdr});
  ImageHandle y = g.create_image({"y", kHdr});
  PassId a = g.add_pass("a", PassType::Compute);
  PassId b = g.add_pass("b", PassType::Compute);
  x = g.write(b, x, Access::StorageWriteCompute);
  g.read(a, x, Access::SampledCompute);
  y = g.write(a, y, Access::StorageWriteCompute);
  g.read(b, y, Access::SampledCompute);
  g.export_image(x, Access::TransferSrc);
  std::string e = errors_of(g);
  EXPECT_NE(e.find("cycle between passes 'a', 'b'"), std::string::npos) << e;
}

TEST(GraphValidate, StaleHandleOnReadWriteAndExport) {
  Graph g;
  ImageHandle v0 = g.create_image({"x", kHdr});
  PassId a = g.add_pass("a", PassType::Compute);
  ImageHandle v1 = g.write(a, v0, Access::StorageWriteCompute);
  PassId b = g.add_pass("b", PassType::Compute);
  (void)g.write(b, v1, Access::StorageReadWriteCompute);
  PassId c = g.add_pass("c", PassType::Compute);
  (void)g.write(c, v1, Access::StorageWriteCompute);  // v1 is stale: b made v2
  PassId d = g.add_pass("d", PassType::Compute);
  g.read(d, v1, Access::SampledCompute);
  g.export_image(v1, Access::TransferSrc);
  std::string e = errors_of(g);
  EXPECT_NE(e.find("pass 'c' writes 'x' v1 through a stale handle (latest is v2)"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("pass 'd' reads 'x' v1 through a stale handle"), std::string::npos) << e;
  EXPECT_NE(e.find("export of 'x' uses stale handle v1"), std::string::npos) << e;
}

TEST(GraphValidate, FormatThatLacksTheUsageOnThisDevice) {
  SkyFrame f;
  auto no_storage_rgba16f = [](VkFormat fmt) -> VkFormatFeatureFlags2 {
    VkFormatFeatureFlags2 all = ~VkFormatFeatureFlags2(0);
    return fmt == kHdr ? all & ~VK_FORMAT_FEATURE_2_STORAGE_IMAGE_BIT : all;
  };
  std::string e = errors_of(f.g, no_storage_rgba16f);
  EXPECT_NE(e.find("pass 'gsun' uses 'gsun_table' as StorageWriteCompute but the device does not "
                   "support that for R16G16B16A16_SFLOAT"),
            std::string::npos)
      << e;
}

TEST(GraphValidate, AccessThatDoesNotFitThePassOrTheFormat) {
  Graph g;
  ImageHandle x = g.create_image({"x", kHdr});
  ImageHandle d = g.create_image({"depth", VK_FORMAT_D32_SFLOAT});
  PassId p = g.add_pass("p", PassType::Compute);
  x = g.write(p, x, Access::ColorAttachmentWrite);
  PassId q = g.add_pass("q", PassType::Graphics);
  d = g.write(q, d, Access::ColorAttachmentWrite);
  g.export_image(x, Access::TransferSrc);
  g.export_image(d, Access::TransferSrc);
  std::string e = errors_of(g);
  EXPECT_NE(e.find("pass 'p' uses 'x' as ColorAttachmentWrite, which a compute pass cannot do"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("pass 'q' uses 'depth' as ColorAttachmentWrite but its format D32_SFLOAT is a "
                   "depth format"),
            std::string::npos)
      << e;
}

TEST(GraphValidate, SameImageTwiceInAPassAndReadDeclaredAsWrite) {
  Graph g;
  ImageHandle x = g.create_image({"x", kHdr});
  PassId p = g.add_pass("p", PassType::Compute);
  ImageHandle x1 = g.write(p, x, Access::StorageWriteCompute);
  PassId q = g.add_pass("q", PassType::Compute);
  g.read(q, x1, Access::StorageReadCompute);
  (void)g.write(q, x1, Access::StorageWriteCompute);
  g.read(q, x1, Access::StorageWriteCompute);
  std::string e = errors_of(g);
  EXPECT_NE(e.find("pass 'q' uses 'x' twice"), std::string::npos) << e;
  EXPECT_NE(e.find("declares StorageWriteCompute of 'x' v1 as a read"), std::string::npos) << e;
}

TEST(GraphValidate, ExportOfAnImageNobodyWritesAndZeroExtent) {
  Graph g;
  ImageHandle x = g.create_image({"x", kHdr, ImageExtent::absolute(0, 4)});
  g.export_image(x, Access::TransferSrc);
  std::string e = errors_of(g);
  EXPECT_NE(e.find("image 'x' is exported but no pass writes it"), std::string::npos) << e;
  EXPECT_NE(e.find("image 'x' has a zero extent"), std::string::npos) << e;
}

// ---- the verifier ------------------------------------------------------------

// Imported buffers (the terrain's mesh) are read by graphics passes' draws
// only: an image access on a buffer, a buffer access on an image and a buffer
// read outside a graphics pass are refused; they keep no pass alive and get
// no barriers (the caller's upload made them visible), and the dumps list them.
TEST(GraphValidate, ImportedBuffersAreReadByDrawsOnly) {
  Graph g;
  BufferHandle vertices = g.import_buffer("vertices", 4096);
  BufferHandle indices = g.import_buffer("indices", 1024);
  ImageHandle hdr = g.create_image({"hdr", kHdr});
  PassId draw = g.add_pass("draw", PassType::Graphics);
  EXPECT_EQ(g.read(draw, vertices, Access::VertexBufferRead), vertices);
  g.read(draw, indices, Access::IndexBufferRead);
  hdr = g.write(draw, hdr, Access::ColorAttachmentWrite);
  g.export_image(hdr, Access::TransferSrc);
  PassId unused = g.add_pass("unused", PassType::Graphics);
  g.read(unused, vertices, Access::VertexBufferRead);
  (void)g.write(unused, g.create_image({"debug", kHdr}), Access::ColorAttachmentWrite);
  CompiledGraph c = compile_ok(g);
  EXPECT_EQ(pass_names(g, c), std::vector<std::string>{"draw"});
  for (const PlannedPass& pp : c.order)
    for (const Barrier& b : pp.barriers) EXPECT_EQ(b.image, hdr.id);
  const std::string text = dump_text(g, c);
  EXPECT_NE(text.find("buffers (2, imported, read only):"), std::string::npos) << text;
  EXPECT_NE(text.find("reads  buffer 'indices' as IndexBufferRead"), std::string::npos) << text;
  const std::string dot = dump_dot(g, c);
  EXPECT_NE(dot.find("b1 [shape=cylinder"), std::string::npos) << dot;
  EXPECT_NE(dot.find("b1 -> p0;"), std::string::npos) << dot;
  EXPECT_NE(dump_json(g, c).find("\"buffer_reads\": [{\"buffer\": \"vertices\""),
            std::string::npos);

  Graph bad;
  BufferHandle b = bad.import_buffer("vertices", 64);
  ImageHandle img = bad.create_image({"img", kHdr});
  PassId compute = bad.add_pass("compute", PassType::Compute);
  bad.read(compute, b, Access::VertexBufferRead);
  img = bad.write(compute, img, Access::StorageWriteCompute);
  PassId gfx = bad.add_pass("gfx", PassType::Graphics);
  bad.read(gfx, b, Access::SampledFragment);
  bad.read(gfx, img, Access::IndexBufferRead);
  bad.read(gfx, BufferHandle{7}, Access::IndexBufferRead);
  const std::string e = errors_of(bad);
  EXPECT_NE(e.find("'compute' reads buffer 'vertices' as VertexBufferRead, which only a graphics"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("'gfx' reads buffer 'vertices' as SampledFragment, an image access"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("as IndexBufferRead, a buffer access"), std::string::npos) << e;
  EXPECT_NE(e.find("'gfx' reads an invalid buffer handle"), std::string::npos) << e;
}

TEST(GraphVerify, DerivedPlansAreCovered) {
  SkyFrame f;
  CompiledGraph c = compile_ok(f.g);
  std::vector<std::string> problems = verify_plan(f.g, c);
  EXPECT_TRUE(problems.empty()) << problems.front();
}

TEST(GraphVerify, RemovingAnyDerivedBarrierIsCaught) {
  SkyFrame f;
  CompiledGraph c = compile_ok(f.g);
  size_t checked = 0;
  for (size_t p = 0; p < c.order.size(); ++p) {
    for (size_t i = 0; i < c.order[p].barriers.size(); ++i) {
      CompiledGraph broken = c;
      broken.order[p].barriers.erase(broken.order[p].barriers.begin() + long(i));
      EXPECT_FALSE(verify_plan(f.g, broken).empty())
          << "dropping barrier " << i << " before pass " << f.g.passes()[c.order[p].pass].name
          << " went unnoticed";
      ++checked;
    }
  }
  for (size_t i = 0; i < c.final_barriers.size(); ++i) {
    CompiledGraph broken = c;
    broken.final_barriers.erase(broken.final_barriers.begin() + long(i));
    EXPECT_FALSE(verify_plan(f.g, broken).empty());
    ++checked;
  }
  EXPECT_GE(checked, 6u);
}

TEST(GraphVerify, TooNarrowABarrierIsCaught) {
  SkyFrame f;
  CompiledGraph c = compile_ok(f.g);
  for (auto& pp : c.order)
    for (Barrier& b : pp.barriers)
      if (f.g.images()[b.image].desc.name == "sky_dome") b.src_access = VK_ACCESS_2_NONE;
  std::vector<std::string> problems = verify_plan(f.g, c);
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems[0].find("'sky_dome'"), std::string::npos) << problems[0];
}

// ---- lifetimes and aliasing --------------------------------------------------

// A chain of full-screen compute passes: a -> b -> c -> out, plus `late`,
// written first and read by the last pass. a lives over passes 0-1, b 1-2,
// c 2-3, late 0-3.
struct ChainFrame {
  Graph g{"chain"};
  ImageHandle a, b, c, late, out;
  explicit ChainFrame(bool with_late = false) {
    a = g.create_image({"a", kHdr});
    b = g.create_image({"b", kHdr});
    c = g.create_image({"c", kHdr});
    late = g.create_image({"late", kHdr});
    out = g.create_image({"out", kHdr});
    PassId p0 = g.add_pass("make_a", PassType::Compute);
    a = g.write(p0, a, Access::StorageWriteCompute);
    if (with_late) late = g.write(p0, late, Access::StorageWriteCompute);
    PassId p1 = g.add_pass("a_to_b", PassType::Compute);
    g.read(p1, a, Access::SampledCompute);
    b = g.write(p1, b, Access::StorageWriteCompute);
    PassId p2 = g.add_pass("b_to_c", PassType::Compute);
    g.read(p2, b, Access::SampledCompute);
    c = g.write(p2, c, Access::StorageWriteCompute);
    PassId p3 = g.add_pass("c_to_out", PassType::Compute);
    g.read(p3, c, Access::SampledCompute);
    if (with_late) g.read(p3, late, Access::SampledCompute);
    out = g.write(p3, out, Access::StorageWriteCompute);
    g.export_image(out, Access::TransferSrc);
  }
};

// A copy (a few numbers): the name is usually a temporary string.
PhysicalImage ph_of(const Graph& g, const CompiledGraph& c, const std::string& name) {
  for (const PhysicalImage& ph : c.images)
    if (g.images()[ph.image].desc.name == name) return ph;
  throw std::runtime_error("no image " + name);
}

bool share_bytes(const PhysicalImage& x, const PhysicalImage& y) {
  return x.block != UINT32_MAX && x.block == y.block && x.offset < y.offset + y.memory.size &&
         y.offset < x.offset + x.memory.size;
}

TEST(GraphAlias, LifetimesArePositionsOfFirstAndLastUse) {
  ChainFrame f(true);
  CompiledGraph c = compile_ok(f.g);
  EXPECT_EQ(ph_of(f.g, c, "a").first_use, 0u);
  EXPECT_EQ(ph_of(f.g, c, "a").last_use, 1u);
  EXPECT_EQ(ph_of(f.g, c, "c").first_use, 2u);
  EXPECT_EQ(ph_of(f.g, c, "c").last_use, 3u);
  EXPECT_EQ(ph_of(f.g, c, "late").first_use, 0u);
  EXPECT_EQ(ph_of(f.g, c, "late").last_use, 3u);
  EXPECT_EQ(ph_of(f.g, c, "out").last_use, 4u);  // the export barrier, after the last pass
}

TEST(GraphAlias, DisjointLifetimesShareMemoryOverlappingOnesDoNot) {
  ChainFrame f;
  CompiledGraph c = compile_ok(f.g);
  const PhysicalImage &a = ph_of(f.g, c, "a"), &b = ph_of(f.g, c, "b"), &cc = ph_of(f.g, c, "c");
  EXPECT_TRUE(share_bytes(a, cc)) << "a (0-1) and c (2-3) never live together";
  EXPECT_FALSE(share_bytes(a, b));
  EXPECT_FALSE(share_bytes(b, cc));
  ASSERT_EQ(c.blocks.size(), 1u);
  EXPECT_EQ(c.blocks[0].size, 2 * a.memory.size);  // two images' worth holds three
  EXPECT_EQ(c.transient_bytes, 3 * a.memory.size);
  EXPECT_EQ(c.aliased_transient_bytes, 2 * a.memory.size);
  EXPECT_TRUE(verify_plan(f.g, c).empty());
}

TEST(GraphAlias, AnImageReadByALatePassKeepsItsMemory) {
  ChainFrame f(true);
  CompiledGraph c = compile_ok(f.g);
  const PhysicalImage& late = ph_of(f.g, c, "late");
  for (const char* other : {"a", "b", "c"})
    EXPECT_FALSE(share_bytes(late, ph_of(f.g, c, other))) << other;
  EXPECT_TRUE(share_bytes(ph_of(f.g, c, "a"), ph_of(f.g, c, "c")));
  EXPECT_TRUE(verify_plan(f.g, c).empty());
}

TEST(GraphAlias, ImportedAndExportedImagesNeverAlias) {
  Graph g;
  ImageHandle table = g.import_image({"table", kHdr, ImageExtent::absolute(64, 64)},
                                     {Access::SampledCompute, true});
  ImageHandle t = g.create_image({"t", kHdr, ImageExtent::absolute(64, 64)});
  ImageHandle out = g.create_image({"out", kHdr, ImageExtent::absolute(64, 64)});
  PassId p0 = g.add_pass("p0", PassType::Compute);
  g.read(p0, table, Access::SampledCompute);
  t = g.write(p0, t, Access::StorageWriteCompute);
  PassId p1 = g.add_pass("p1", PassType::Compute);
  g.read(p1, t, Access::SampledCompute);
  out = g.write(p1, out, Access::StorageWriteCompute);
  g.export_image(out, Access::TransferSrc);
  CompiledGraph c = compile_ok(g);
  EXPECT_EQ(ph_of(g, c, "table").block, UINT32_MAX);
  EXPECT_EQ(ph_of(g, c, "out").block, UINT32_MAX);
  EXPECT_FALSE(ph_of(g, c, "table").transient);
  EXPECT_FALSE(ph_of(g, c, "out").transient);
  EXPECT_TRUE(ph_of(g, c, "t").transient);
}

TEST(GraphAlias, TheHandOverBarrierWaitsOnTheOldImagesLastAccess) {
  ChainFrame f;
  CompiledGraph c = compile_ok(f.g);
  const Barrier* b = barrier_on(f.g, c, "b_to_c", "c");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->old_layout, VK_IMAGE_LAYOUT_UNDEFINED);
  // a was last read (sampled) by a compute shader in a_to_b.
  EXPECT_NE(b->src_stages & VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, 0u);
  // Without aliasing c's first barrier waits on nothing.
  CompileOptions off;
  off.formats = all_features;
  off.aliasing = false;
  CompileResult r = f.g.compile(640, 480, off);
  ASSERT_TRUE(r.ok());
  const Barrier* alone = barrier_on(f.g, *r.graph, "b_to_c", "c");
  ASSERT_NE(alone, nullptr);
  EXPECT_EQ(alone->src_stages, VK_PIPELINE_STAGE_2_NONE);
  EXPECT_TRUE(r.graph->blocks.empty());
  EXPECT_FALSE(r.graph->aliasing);
  EXPECT_EQ(r.graph->aliased_transient_bytes, c.aliased_transient_bytes);  // reported either way
  EXPECT_TRUE(verify_plan(f.g, *r.graph).empty());
}

TEST(GraphAlias, DroppingTheHandOverIsCaughtByTheVerifier) {
  ChainFrame f;
  CompiledGraph c = compile_ok(f.g);
  ASSERT_TRUE(verify_plan(f.g, c).empty());
  for (PlannedPass& pp : c.order)
    for (Barrier& b : pp.barriers)
      if (f.g.images()[b.image].desc.name == "c" && b.old_layout == VK_IMAGE_LAYOUT_UNDEFINED) {
        b.src_stages = VK_PIPELINE_STAGE_2_NONE;  // what c's first barrier is without the hand-over
        b.src_access = 0;
      }
  std::vector<std::string> problems = verify_plan(f.g, c);
  ASSERT_EQ(problems.size(), 1u) << ::testing::PrintToString(problems);
  EXPECT_NE(problems[0].find("'c' takes over the memory of 'a'"), std::string::npos) << problems[0];
}

TEST(GraphAlias, TheVerifierCatchesImagesLiveTogetherInTheSameBytes) {
  ChainFrame f;
  CompiledGraph c = compile_ok(f.g);
  PhysicalImage* b = nullptr;
  for (PhysicalImage& ph : c.images)
    if (f.g.images()[ph.image].desc.name == "b") b = &ph;
  ASSERT_NE(b, nullptr);
  b->offset = ph_of(f.g, c, "a").offset;  // a and b are both live in pass a_to_b
  std::vector<std::string> problems = verify_plan(f.g, c);
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems[0].find("'a' and 'b' share bytes"), std::string::npos) << problems[0];
}

TEST(GraphAlias, ImagesOfDifferentMemoryTypesGetDifferentBlocks) {
  ChainFrame f;
  CompileOptions o;
  o.formats = all_features;
  o.memory = [](const ImageDesc& d, const PhysicalImage& ph) {
    ImageMemory m = estimated_image_memory(d, ph);
    m.memory_type = d.name == "c" ? 1 : 0;
    return m;
  };
  CompileResult r = f.g.compile(640, 480, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.graph->blocks.size(), 2u);
  EXPECT_FALSE(share_bytes(ph_of(f.g, *r.graph, "a"), ph_of(f.g, *r.graph, "c")));
  EXPECT_TRUE(r.graph->device_memory);
  EXPECT_TRUE(verify_plan(f.g, *r.graph).empty());
}

TEST(GraphAlias, OffsetsKeepTheAlignmentTheDeviceAsks) {
  ChainFrame f;
  CompileOptions o;
  o.memory = [](const ImageDesc& d, const PhysicalImage&) {
    return ImageMemory{d.name == "a" ? 1000u : 3000u, 65536, 0};
  };
  CompileResult r = f.g.compile(64, 64, o);
  ASSERT_TRUE(r.ok());
  for (const PhysicalImage& ph : r.graph->images)
    if (ph.block != UINT32_MAX) {
      EXPECT_EQ(ph.offset % 65536, 0u);
    }
  EXPECT_TRUE(verify_plan(f.g, *r.graph).empty());
}

// ---- format overrides --------------------------------------------------------

TEST(GraphFormatOverride, ReplacesTheFormatOfTheNamedImage) {
  Graph g;
  g.set_format_overrides({{"sum", "R32G32B32A32_SFLOAT"}});
  ImageHandle sum = g.create_image({"sum", kHdr});
  ImageHandle other = g.create_image({"other", kHdr});
  EXPECT_EQ(g.image(sum).desc.format, VK_FORMAT_R32G32B32A32_SFLOAT);
  EXPECT_EQ(g.image(sum).declared_format, kHdr);
  EXPECT_EQ(g.image(other).desc.format, kHdr);
  PassId p = g.add_pass("draw", PassType::Graphics);
  sum = g.write(p, sum, Access::ColorAttachmentWrite);
  g.export_image(sum, Access::TransferSrc);
  CompiledGraph c = compile_ok(g);
  EXPECT_NE(dump_text(g, c).find("(format overridden, declared R16G16B16A16_SFLOAT)"),
            std::string::npos);
}

TEST(GraphFormatOverride, ValidateRefusesWhatTheAccessesDoNotAllowInOneLine) {
  auto frame = [](std::vector<FormatOverride> o) {
    auto g = std::make_unique<Graph>();
    g->set_format_overrides(std::move(o));
    ImageHandle sum = g->create_image({"sum", kHdr});
    ImageHandle st = g->create_image({"stored", kHdr});
    PassId p = g->add_pass("draw", PassType::Graphics);
    sum = g->write(p, sum, Access::ColorAttachmentWrite);
    PassId q = g->add_pass("resolve", PassType::Compute);
    g->read(q, sum, Access::SampledCompute);
    st = g->write(q, st, Access::StorageWriteCompute);
    g->export_image(st, Access::TransferSrc);
    return g;
  };
  auto expect_one_line = [](const std::string& text) {
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
    return text;
  };
  {
    auto g = frame({{"stored", "R32G32B32A32_SFLOAT"}});
    std::string e = expect_one_line(errors_of(*g));
    EXPECT_NE(e.find("image 'stored' cannot be R32G32B32A32_SFLOAT: pass 'resolve' uses it as "
                     "StorageWriteCompute, whose shader declares the storage format"),
              std::string::npos)
        << e;
  }
  {
    auto g = frame({{"nothing", "R32G32B32A32_SFLOAT"}});
    EXPECT_NE(expect_one_line(errors_of(*g)).find("no image named 'nothing'"), std::string::npos);
  }
  {
    auto g = frame({{"stored", "RGBA32F"}});
    EXPECT_NE(expect_one_line(errors_of(*g)).find("'RGBA32F' is not a Vulkan format name"),
              std::string::npos);
  }
  {
    auto no_r8_blend = [](VkFormat f) -> VkFormatFeatureFlags2 {
      return f == VK_FORMAT_R8_UNORM ? VK_FORMAT_FEATURE_2_SAMPLED_IMAGE_BIT
                                     : ~VkFormatFeatureFlags2(0);
    };
    auto g = frame({{"stored", "R16G16B16A16_SFLOAT"}, {"sum", "R8_UNORM"}});
    std::string e = errors_of(*g, no_r8_blend);
    EXPECT_NE(e.find("image 'sum' cannot be R8_UNORM: pass 'draw' uses it as "
                     "ColorAttachmentWrite, which the device does not support for R8_UNORM"),
              std::string::npos)
        << e;
  }
  {
    auto g = frame({{"sum", "R32G32B32A32_UINT"}});
    EXPECT_NE(expect_one_line(errors_of(*g)).find("whose shader takes it as float"),
              std::string::npos);
  }
  {
    auto g = frame({{"sum", "D32_SFLOAT"}});
    EXPECT_NE(expect_one_line(errors_of(*g)).find("which needs a colour format"),
              std::string::npos);
  }
}

// ---- printing ------------------------------------------------------------------

TEST(GraphPrint, GoldenDump) {
  SkyFrame f;
  CompiledGraph c = compile_ok(f.g);
  const char* golden = R"(graph 'sky-frame' output 640x480
images (4 of 5):
  gsun_table  R16G16B16A16_SFLOAT  256x64  128.0 KiB  life 1-2  block 0 @ 256.0 KiB
  sky_dome  R16G16B16A16_SFLOAT  256x128  256.0 KiB  life 2-3  block 0 @ 0 B
  hdr  R16G16B16A16_SFLOAT  640x480 (output x1)  exported as TransferSrc  2.3 MiB  life 3-end
  ldr  R8G8B8A8_UNORM  640x480 (output x1)  exported as TransferSrc  1.2 MiB  life 4-end
passes (4 of 5):
  1. gsun (compute)
       barrier 'gsun_table' UNDEFINED -> GENERAL  NONE/NONE -> COMPUTE_SHADER/SHADER_STORAGE_WRITE
       writes 'gsun_table' v0->v1 as StorageWriteCompute
  2. sky_integrate (graphics)
       barrier 'gsun_table' GENERAL -> SHADER_READ_ONLY_OPTIMAL  COMPUTE_SHADER/SHADER_STORAGE_WRITE -> FRAGMENT_SHADER/SHADER_SAMPLED_READ
       barrier 'sky_dome' UNDEFINED -> COLOR_ATTACHMENT_OPTIMAL  NONE/NONE -> COLOR_ATTACHMENT_OUTPUT/COLOR_ATTACHMENT_WRITE
       reads  'gsun_table' v1 as SampledFragment
       writes 'sky_dome' v0->v1 as ColorAttachmentWrite
  3. sky (graphics)
       barrier 'sky_dome' COLOR_ATTACHMENT_OPTIMAL -> SHADER_READ_ONLY_OPTIMAL  COLOR_ATTACHMENT_OUTPUT/COLOR_ATTACHMENT_WRITE -> FRAGMENT_SHADER/SHADER_SAMPLED_READ
       barrier 'hdr' UNDEFINED -> COLOR_ATTACHMENT_OPTIMAL  NONE/NONE -> COLOR_ATTACHMENT_OUTPUT/COLOR_ATTACHMENT_WRITE
       reads  'sky_dome' v1 as SampledFragment
       writes 'hdr' v0->v1 as ColorAttachmentWrite
  4. output (compute)
       barrier 'hdr' COLOR_ATTACHMENT_OPTIMAL -> SHADER_READ_ONLY_OPTIMAL  COLOR_ATTACHMENT_OUTPUT/COLOR_ATTACHMENT_WRITE -> COMPUTE_SHADER/SHADER_SAMPLED_READ
       barrier 'ldr' UNDEFINED -> GENERAL  NONE/NONE -> COMPUTE_SHADER/SHADER_STORAGE_WRITE
       reads  'hdr' v1 as SampledCompute
       writes 'ldr' v0->v1 as StorageWriteCompute
end of frame:
       barrier 'hdr' SHADER_READ_ONLY_OPTIMAL -> TRANSFER_SRC_OPTIMAL  COMPUTE_SHADER/NONE -> TRANSFER/TRANSFER_READ
       barrier 'ldr' GENERAL -> TRANSFER_SRC_OPTIMAL  COMPUTE_SHADER/SHADER_STORAGE_WRITE -> TRANSFER/TRANSFER_READ
barriers: 9
memory (sizes estimated from format x extent; a device may need more):
  block 0: 384.0 KiB (memory type 0), holds sky_dome @ 0 B (2-3), gsun_table @ 256.0 KiB (1-2)
  transient: 384.0 KiB without aliasing, 384.0 KiB with (saves 0.0%)
culled passes:
  debug: nothing kept reads or exports what it writes ('debug_view' v1)
culled images: debug_view
)";
  EXPECT_EQ(dump_text(f.g, c), golden);
}

TEST(GraphPrint, DotGreysCulledPasses) {
  SkyFrame f;
  CompiledGraph c = compile_ok(f.g);
  std::string dot = dump_dot(f.g, c);
  EXPECT_EQ(dot.rfind("digraph \"sky-frame\" {", 0), 0u);
  EXPECT_NE(dot.find("p3 [shape=box, style=\"dashed\", color=gray"), std::string::npos) << dot;
  EXPECT_NE(dot.find("p0 -> i0_1;"), std::string::npos);
  EXPECT_NE(dot.find("i0_1 -> p1;"), std::string::npos);
}

// A write-only use replaces a version nothing wrote (a transient image's v0):
// it has no edge, and the dump leaves it out instead of drawing it alone.
TEST(GraphPrint, DotHasNoNodeWithoutAnEdge) {
  SkyFrame f;
  std::string dot = dump_dot(f.g, compile_ok(f.g));
  EXPECT_EQ(test::unconnected_dot_nodes(dot), std::vector<std::string>{}) << dot;
  EXPECT_EQ(dot.find("i0_0 "), std::string::npos) << dot;  // gsun_table before its first write
  EXPECT_NE(dot.find("i0_1 [shape=ellipse"), std::string::npos) << dot;
  ChainFrame chain;
  dot = dump_dot(chain.g, compile_ok(chain.g));
  EXPECT_EQ(test::unconnected_dot_nodes(dot), std::vector<std::string>{}) << dot;
}

TEST(GraphPrint, JsonHasPassesBarriersAndCulledPasses) {
  SkyFrame f;
  CompiledGraph c = compile_ok(f.g);
  std::string js = dump_json(f.g, c);
  EXPECT_NE(js.find("\"name\": \"sky_integrate\", \"type\": \"graphics\""), std::string::npos)
      << js;
  EXPECT_NE(js.find("\"old_layout\": \"COLOR_ATTACHMENT_OPTIMAL\", \"new_layout\": "
                    "\"SHADER_READ_ONLY_OPTIMAL\""),
            std::string::npos);
  EXPECT_NE(js.find("\"culled_passes\": [{\"name\": \"debug\""), std::string::npos);
  EXPECT_NE(js.find("\"culled_images\": [\"debug_view\"]"), std::string::npos);
  EXPECT_NE(
      js.find("{\"name\": \"sky_dome\", \"format\": \"R16G16B16A16_SFLOAT\", \"extent\": [256, "
              "128, 1], \"layers\": 1, \"imported\": false, \"exported_as\": null, "
              "\"declared_format\": null, \"bytes\": 262144, \"alignment\": 4096, "
              "\"first_pass\": 1, \"last_pass\": 2, \"transient\": true, \"block\": 0, "
              "\"offset\": 0}"),
      std::string::npos)
      << js;
  EXPECT_NE(js.find("\"memory\": {\"aliasing\": true, \"device_sizes\": false, "
                    "\"transient_bytes\": 393216, \"aliased_transient_bytes\": 393216, "
                    "\"blocks\": [{\"memory_type\": 0, \"bytes\": 393216, \"images\": "
                    "[\"sky_dome\", \"gsun_table\"]}]}"),
            std::string::npos);
  // Balanced brackets: a cheap well-formedness check (the CLI test parses it).
  EXPECT_EQ(std::count(js.begin(), js.end(), '{'), std::count(js.begin(), js.end(), '}'));
  EXPECT_EQ(std::count(js.begin(), js.end(), '['), std::count(js.begin(), js.end(), ']'));
}

// The dump and the error messages name every format, the project's and any
// other the headers define, and a name parses back to its format.
TEST(GraphFormats, EveryFormatHasANameThatParsesBack) {
  EXPECT_EQ(format_name(VK_FORMAT_R32G32_SFLOAT), "R32G32_SFLOAT");
  EXPECT_EQ(format_name(VK_FORMAT_B10G11R11_UFLOAT_PACK32), "B10G11R11_UFLOAT_PACK32");
  EXPECT_EQ(format_name(VK_FORMAT_D32_SFLOAT), "D32_SFLOAT");
  EXPECT_EQ(format_name(VkFormat(123456789)), "UNKNOWN_FORMAT");
  for (int f = int(VK_FORMAT_R4G4_UNORM_PACK8); f <= int(VK_FORMAT_ASTC_12x12_SRGB_BLOCK); ++f) {
    const std::string_view name = format_name(VkFormat(f));
    ASSERT_NE(name, "UNKNOWN_FORMAT") << f;
    EXPECT_EQ(parse_format(name), VkFormat(f)) << name;
  }
  EXPECT_EQ(parse_format("VK_FORMAT_R16G16B16A16_SFLOAT"), VK_FORMAT_R16G16B16A16_SFLOAT);
  EXPECT_EQ(parse_format("R16G16B16A16_SFLOAT"), VK_FORMAT_R16G16B16A16_SFLOAT);
  EXPECT_EQ(parse_format("RGBA16F"), std::nullopt);
}

// One table of texel sizes: the memory estimate counts every aspect, a copy
// reads a depth-stencil format's depth only; both from the format's own
// component sizes (a 4-component 32-bit float is 16 bytes, and so on).
TEST(GraphFormats, TexelSizesInMemoryAndAsCopied) {
  EXPECT_EQ(format_texel_bytes(VK_FORMAT_R8_UNORM), 1u);
  EXPECT_EQ(format_texel_bytes(VK_FORMAT_R16_SFLOAT), 2u);
  EXPECT_EQ(format_texel_bytes(VK_FORMAT_R8G8B8A8_SRGB), 4u);
  EXPECT_EQ(format_texel_bytes(VK_FORMAT_R32G32_UINT), 8u);  // the cull ranges
  EXPECT_EQ(format_texel_bytes(VK_FORMAT_R16G16B16A16_SFLOAT), 8u);
  EXPECT_EQ(format_texel_bytes(VK_FORMAT_R32G32B32A32_SFLOAT), 16u);
  EXPECT_EQ(format_texel_bytes(VK_FORMAT_D32_SFLOAT_S8_UINT), 8u);
  EXPECT_EQ(format_copy_texel_bytes(VK_FORMAT_D32_SFLOAT_S8_UINT), 4u);
  EXPECT_EQ(format_texel_bytes(VK_FORMAT_BC1_RGB_UNORM_BLOCK), std::nullopt);
  EXPECT_EQ(estimated_texel_bytes(VK_FORMAT_BC1_RGB_UNORM_BLOCK), 16u);  // the largest here
  for (int f = int(VK_FORMAT_R4G4_UNORM_PACK8); f <= int(VK_FORMAT_ASTC_12x12_SRGB_BLOCK); ++f) {
    const VkFormat format = VkFormat(f);
    if (!format_texel_bytes(format)) continue;
    EXPECT_EQ(estimated_texel_bytes(format), *format_texel_bytes(format)) << format_name(format);
    if (!has_stencil_format(format)) {
      EXPECT_EQ(format_copy_texel_bytes(format), format_texel_bytes(format)) << format_name(format);
    }
  }
}

// What PassContext::image checks before it hands a record function an image.
TEST(GraphDeclare, APassDeclaresTheVersionsItReadsWritesAndProducesOnly) {
  Graph g;
  ImageHandle a0 = g.create_image({"a", kHdr});
  ImageHandle b0 = g.create_image({"b", kHdr});
  ImageHandle c0 = g.create_image({"c", kHdr});
  PassId p = g.add_pass("p", PassType::Compute);
  ImageHandle a1 = g.write(p, a0, Access::StorageWriteCompute);
  PassId q = g.add_pass("q", PassType::Compute);
  g.read(q, a1, Access::SampledCompute);
  ImageHandle b1 = g.write(q, b0, Access::StorageWriteCompute);
  const Pass& pq = g.passes()[q.index];
  EXPECT_TRUE(pq.declares(a1));   // read
  EXPECT_TRUE(pq.declares(b0));   // written over
  EXPECT_TRUE(pq.declares(b1));   // produced
  EXPECT_FALSE(pq.declares(a0));  // another version of a read image
  EXPECT_FALSE(pq.declares(c0));  // never named
  EXPECT_FALSE(g.passes()[p.index].declares(b1));
}

}  // namespace
}  // namespace shafts
