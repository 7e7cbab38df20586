// The optional device capabilities (engine/vk/device.h, capability_table):
// every flag of Device has a row, each mask turns off its capability and no
// other, and each fallback runs here on lavapipe, which has them all. Where
// the fallback must give the same image (the cull mask without stencil
// export, rendering without timestamps, queries or names) the bytes are
// compared; where it degrades (no timestamps, no counts) it reports nothing
// rather than something false.
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "engine/frame/renderer.h"
#include "engine/vk/gpu_timer.h"
#include "passes/shafts_cull.h"
#include "tests/gpu_fixture.h"
#include "tests/sample_scenes.h"

namespace shafts {
namespace {

using test::GpuTest;
using test::sample_scene;
using test::small;

DeviceOptions validated_without(CapabilityMask mask) {
  DeviceOptions o;
  o.validate = true;
  o.without = mask;
  return o;
}

std::string file_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The members of `struct Device` in engine/vk/device.h of type bool.
std::set<std::string> device_bool_members() {
  const std::string h = file_text(std::string(SHAFTS_SOURCE_DIR) + "/engine/vk/device.h");
  const size_t begin = h.find("\nstruct Device {");
  const size_t end = h.find("\n};", begin);
  if (begin == std::string::npos || end == std::string::npos)
    throw std::runtime_error("engine/vk/device.h: no struct Device");
  const std::string body = h.substr(begin, end - begin);
  std::set<std::string> out;
  static const std::regex member(R"(\n\s*bool\s+(\w+)\s*[=;{])");
  for (auto it = std::sregex_iterator(body.begin(), body.end(), member);
       it != std::sregex_iterator(); ++it)
    out.insert((*it)[1]);
  return out;
}

// A flag that says whether an optional capability is there and has no row
// would have a fallback no mask can run: every bool of Device but
// `validation` (asked for, not optional) must be a row's field, and every
// row's field a member.
TEST(Capabilities, EveryFlagOfTheDeviceHasARowInTheTable) {
  const std::set<std::string> flags = device_bool_members();
  ASSERT_TRUE(flags.count("validation")) << "the parse of struct Device found no flags";
  std::set<std::string> rows;
  const std::string h = file_text(std::string(SHAFTS_SOURCE_DIR) + "/engine/vk/device.h");
  for (const CapabilityInfo& c : capability_table()) {
    rows.insert(c.device_field);
    EXPECT_NE(h.find(std::string(" ") + c.device_field + " = "), std::string::npos)
        << c.name << ": no member " << c.device_field << " in struct Device";
    EXPECT_NE(std::string(c.gates), "") << c.name;
    EXPECT_NE(std::string(c.masked), "") << c.name;
  }
  for (const std::string& f : flags)
    if (f != "validation") {
      EXPECT_TRUE(rows.count(f)) << "Device::" << f
                                 << " has no row in capability_table() (engine/vk/device.cpp)";
    }
  EXPECT_EQ(capability_table().size(), size_t(Capability::Count));
}

TEST(Capabilities, NamesParseAllIsEveryOneAndAnUnknownNameListsTheKnownOnes) {
  EXPECT_EQ(parse_capability_mask("", "test"), 0u);
  EXPECT_EQ(parse_capability_mask("depth_clamp,timestamps", "test"),
            capability_bit(Capability::DepthClamp) | capability_bit(Capability::Timestamps));
  EXPECT_EQ(parse_capability_mask("all", "test"), kAllCapabilities);
  EXPECT_EQ(capability_names(kAllCapabilities),
            "shader_stencil_export,depth_clamp,pipeline_statistics,occlusion_precise,debug_utils,"
            "timestamps");
  for (const CapabilityInfo& c : capability_table())
    EXPECT_EQ(parse_capability_mask(c.name, "test"), capability_bit(c.capability)) << c.name;
  try {
    parse_capability_mask("depth_clamp,stencil", "--device-without");
    ADD_FAILURE() << "an unknown name was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind("--device-without: unknown capability \"stencil\"", 0), 0u) << what;
    for (const CapabilityInfo& c : capability_table())
      EXPECT_NE(what.find(c.name), std::string::npos) << what;
    EXPECT_NE(what.find("all"), std::string::npos) << what;
  }
}

// What a user meets: the option's error is a usage error (exit 2), the
// environment's a device error (exit 1), each one line.
TEST(Capabilities, TheOptionAndTheEnvironmentRefuseAnUnknownNameInOneLine) {
  test::TempDir dir;
  const std::string render = std::string("'") + SHAFTS_BINARY + "' render '" + SHAFTS_SOURCE_DIR +
                             "/scenes/valley.gltf' --width 16 --height 9 -o x.exr";
  const std::string bench = std::string("'") + SHAFTS_BINARY + "' bench --only '" +
                            SHAFTS_SOURCE_DIR + "/scenes/sky.gltf' --methods none --frames 1";
  for (const std::string& how :
       {render + " --device-without stencil", "SHAFTS_DEVICE_WITHOUT=stencil " + render,
        bench + " --device-without stencil"}) {
    const std::string log = (dir / "log").string();
    const int rc =
        std::system(("cd '" + dir.path.string() + "' && " + how + " >'" + log + "' 2>&1").c_str());
    const std::string out = file_text(log);
    EXPECT_EQ(WEXITSTATUS(rc), how.rfind("SHAFTS", 0) == 0 ? 1 : 2) << how << "\n" << out;
    const size_t line = out.find("unknown capability");
    ASSERT_NE(line, std::string::npos) << out;
    const std::string message = out.substr(line, out.find('\n', line) - line);
    EXPECT_TRUE(message.ends_with(", timestamps, all)")) << "not one line: " << out;
    EXPECT_NE(out.find("unknown capability \"stencil\" (known: shader_stencil_export,"),
              std::string::npos)
        << out;
    EXPECT_EQ(out.find("unknown capability"), out.rfind("unknown capability")) << out;
    EXPECT_FALSE(std::filesystem::exists(dir / "x.exr")) << how;
  }
}

// What this device has, one line each (bench/gpu-check puts them in its
// device.txt): "capability NAME: yes", "no", or "no (masked)".
TEST(Capabilities, OfThisDevice) {
  std::unique_ptr<Device> d = create_device({});
  for (const CapabilityInfo& c : capability_table())
    std::cout << "capability " << c.name << ": "
              << (has_capability(*d, c.capability)           ? "yes"
                  : d->masked & capability_bit(c.capability) ? "no (masked)"
                                                             : "no")
              << "\n";
}

// Each mask turns off its own capability and leaves the others as the
// device has them.
TEST_F(GpuTest, EachMaskTurnsItsCapabilityOffAndNoOther) {
  std::unique_ptr<Device> full = create_device(validated());
  for (const CapabilityInfo& c : capability_table()) {
    std::unique_ptr<Device> d = create_device(validated_without(capability_bit(c.capability)));
    EXPECT_FALSE(has_capability(*d, c.capability)) << c.name;
    for (const CapabilityInfo& other : capability_table())
      if (other.capability != c.capability) {
        EXPECT_EQ(has_capability(*d, other.capability), has_capability(*full, other.capability))
            << "masking " << c.name << " changed " << other.name;
      }
  }
  std::unique_ptr<Device> none = create_device(validated_without(kAllCapabilities));
  for (const CapabilityInfo& c : capability_table())
    EXPECT_FALSE(has_capability(*none, c.capability)) << c.name;
  EXPECT_EQ(none->vkSetDebugUtilsObjectNameEXT, nullptr);
  EXPECT_EQ(none->vkCmdBeginDebugUtilsLabelEXT, nullptr);
}

// The frame with every capability masked is the same bytes as with all of
// them (valley and cumulus, the default method, subtract with its cull mask)
// and reports no pass times rather than zeros.
TEST_F(GpuTest, TheSmallestDeviceRendersTheSameBytesAndReportsNoTimes) {
  Renderer full(validated());
  Renderer none(validated_without(kAllCapabilities));
  for (const char* scene : {"valley", "cumulus"}) {
    FrameSpec s = small(sample_scene(scene), 96, 54);
    s.shaft_method = ShaftMethod::Subtract;
    RenderResult a = full.render(s), b = none.render(s);
    EXPECT_EQ(a.hdr.rgba, b.hdr.rgba) << scene;
    EXPECT_EQ(a.ldr.rgba, b.ldr.rgba) << scene;
    EXPECT_TRUE(b.pass_ms.empty()) << scene;
    EXPECT_EQ(a.pass_ms.empty(), !has_capability(full.device(), Capability::Timestamps));
  }
}

// Paper §5's cull mask (passes/shafts_cull.h) without stencil export: the
// depth bound alone. Every fragment either mask drops would have discarded,
// so both give the bytes of the stencil mask, on terrain (valley) and with
// clouds over terrain (cumulus), for each subtract method. The depth-only
// mask lets through at least the fragments the stencil mask lets through.
TEST_F(GpuTest, TheDepthOnlyCullMaskGivesTheStencilMasksBytes) {
  Renderer stencil(validated());
  if (!stencil.device().shader_stencil_export)
    GTEST_SKIP() << "the device (or SHAFTS_DEVICE_WITHOUT) has no shader_stencil_export: "
                    "nothing to compare the depth-only mask with";
  Renderer depth_only(validated_without(capability_bit(Capability::ShaderStencilExport)));
  ASSERT_FALSE(depth_only.device().shader_stencil_export);
  RecordOptions counting;
  counting.counters = true;
  for (const char* scene : {"valley", "cumulus"})
    for (ShaftMethod m :
         {ShaftMethod::Subtract, ShaftMethod::Subtract32, ShaftMethod::SubtractInPlace}) {
      FrameSpec s = small(sample_scene(scene), 96, 54);
      s.shaft_method = m;
      const std::string what = std::string(scene) + " " + shaft_method_name(m);
      ASSERT_TRUE(shafts_cull_applies(s)) << what;
      RenderResult a = stencil.render(s), b = depth_only.render(s);
      EXPECT_EQ(a.hdr.rgba, b.hdr.rgba) << what;
      EXPECT_EQ(a.ldr.rgba, b.ldr.rgba) << what;
      if (m != ShaftMethod::Subtract) continue;
      RenderResult ca = stencil.render(s, counting), cb = depth_only.render(s, counting);
      auto slice_fragments = [](const RenderResult& r) {
        int64_t n = -1;
        for (const PassTime& p : r.pass_ms)
          if (p.pass.rfind("shafts", 0) == 0 && p.pass.rfind("shafts_cull", 0) != 0 &&
              p.counters.fragments_written >= 0)
            n = std::max<int64_t>(n, 0) + p.counters.fragments_written;
        return n;
      };
      const int64_t fa = slice_fragments(ca), fb = slice_fragments(cb);
      std::cout << what << " 96x54: slice fragments past the mask, stencil " << fa
                << ", depth only " << fb << "\n";
      if (fa >= 0 && fb >= 0) {
        EXPECT_GE(fb, fa) << what;
      }
    }
}

// The shadow map without depth clamp (passes/shadow_map.cpp): casters
// beyond the fitted depth range are clipped instead of clamped.
TEST_F(GpuTest, TheShadowMapWithoutDepthClamp) {
  Renderer clamp(validated());
  if (!clamp.device().depth_clamp)
    GTEST_SKIP() << "the device (or SHAFTS_DEVICE_WITHOUT) has no depth_clamp";
  Renderer clip(validated_without(capability_bit(Capability::DepthClamp)));
  ASSERT_FALSE(clip.device().depth_clamp);
  for (const char* scene : {"valley", "noon", "cumulus"}) {
    FrameSpec s = small(sample_scene(scene), 96, 54);
    RenderResult a = clamp.render(s), b = clip.render(s);
    double max_abs = 0;
    for (size_t i = 0; i < a.hdr.rgba.size(); ++i)
      max_abs = std::max(max_abs, std::abs(double(a.hdr.rgba[i]) - b.hdr.rgba[i]));
    std::cout << scene << " 96x54 without depth clamp: max abs difference " << max_abs << "\n";
    EXPECT_EQ(a.hdr.rgba, b.hdr.rgba) << scene;
  }
}

// The timer without timestamps records and reports nothing; without either
// query the counts read -1 and the times stay.
TEST_F(GpuTest, TheTimerWithoutTimestampsOrQueriesReportsNothingItCannotMeasure) {
  FrameSpec s = small(sample_scene("valley"), 64, 36);
  s.shaft_method = ShaftMethod::Subtract;
  RecordOptions counting;
  counting.counters = true;
  {
    std::unique_ptr<Device> d =
        create_device(validated_without(capability_bit(Capability::Timestamps)));
    GpuTimer t = create_gpu_timer(*d, "masked timer", 4);
    EXPECT_FALSE(t.supported());
    EXPECT_FALSE(t.can_count());
    VkCommandBuffer cmd = begin_commands(*d);
    t.reset(cmd);
    t.begin(cmd, "nothing");
    t.end(cmd);
    submit_and_wait(*d, cmd);
    EXPECT_TRUE(t.read_ms(*d).empty());
    EXPECT_TRUE(t.read_counters(*d).empty());
    destroy_gpu_timer(*d, t);
  }
  Renderer full(validated());
  if (!full.device().pipeline_statistics || !full.device().occlusion_precise ||
      !has_capability(full.device(), Capability::Timestamps))
    GTEST_SKIP() << "the device (or SHAFTS_DEVICE_WITHOUT) lacks timestamps or a query";
  const RenderResult reference = full.render(s, counting);
  struct Case {
    CapabilityMask mask;
    bool shaded, written;  // which counts remain
  };
  for (const Case& c : {Case{capability_bit(Capability::PipelineStatistics), false, true},
                        Case{capability_bit(Capability::OcclusionPrecise), true, false},
                        Case{capability_bit(Capability::PipelineStatistics) |
                                 capability_bit(Capability::OcclusionPrecise),
                             false, false}}) {
    Renderer r(validated_without(c.mask));
    RenderResult res = r.render(s, counting);
    const std::string what = capability_names(c.mask);
    EXPECT_EQ(res.hdr.rgba, reference.hdr.rgba) << what;
    ASSERT_EQ(res.pass_ms.size(), reference.pass_ms.size()) << what;
    int counted = 0;
    for (const PassTime& p : res.pass_ms) {
      EXPECT_GE(p.ms, 0.0) << what << " " << p.pass;
      if (!c.shaded) {
        EXPECT_EQ(p.counters.fragments_shaded, -1) << what << " " << p.pass;
        EXPECT_EQ(p.counters.triangles, -1) << what << " " << p.pass;
      }
      if (!c.written) {
        EXPECT_EQ(p.counters.fragments_written, -1) << what << " " << p.pass;
      }
      counted += p.counters.fragments_shaded >= 0 || p.counters.fragments_written >= 0;
    }
    EXPECT_EQ(counted > 0, c.shaded || c.written) << what;
  }
}

// Without debug utils the objects go unnamed and nothing else changes: the
// frame is the same bytes and validation (which keeps the extension for its
// messenger) stays clean.
TEST_F(GpuTest, WithoutDebugUtilsObjectsAreUnnamedAndTheFrameIsTheSame) {
  Renderer named(validated());
  Renderer unnamed(validated_without(capability_bit(Capability::DebugUtils)));
  EXPECT_FALSE(unnamed.device().debug_utils);
  EXPECT_EQ(unnamed.device().vkSetDebugUtilsObjectNameEXT, nullptr);
  FrameSpec s = small(sample_scene("valley"), 64, 36);
  EXPECT_EQ(named.render(s).hdr.rgba, unnamed.render(s).hdr.rgba);
}

}  // namespace
}  // namespace shafts
