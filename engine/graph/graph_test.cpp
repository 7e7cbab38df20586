// CPU tests of the render graph: every phase runs without a device.
#include "engine/graph/graph.h"

#include <gtest/gtest.h>

#include "engine/graph/graph_verify.h"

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

// ---- printing ------------------------------------------------------------------

TEST(GraphPrint, GoldenDump) {
  SkyFrame f;
  CompiledGraph c = compile_ok(f.g);
  const char* golden = R"(graph 'sky-frame' output 640x480
images (4 of 5):
  gsun_table  R16G16B16A16_SFLOAT  256x64
  sky_dome  R16G16B16A16_SFLOAT  256x128
  hdr  R16G16B16A16_SFLOAT  640x480 (output x1)  exported as TransferSrc
  ldr  R8G8B8A8_UNORM  640x480 (output x1)  exported as TransferSrc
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
