// The compiled graph holds only what each scene needs (issue 3 §4): the exact
// passes and images of every sample scene, read from the stable text dump.
// Building and compiling a frame needs no device; formats are taken as
// supported.
#include <gtest/gtest.h>

#include <sstream>

#include "engine/frame/frame.h"
#include "tests/gpu_fixture.h"
#include "tests/readme_example.h"

namespace shafts {
namespace {

struct Lists {
  std::vector<std::string> passes;
  // "name  FORMAT  extent[  imported ...][  exported as ...]", as the dump
  // prints each image.
  std::vector<std::string> images;
};

// Parses the "passes" and "images" sections of dump_text.
Lists lists_of(const std::string& dump) {
  Lists l;
  std::istringstream in(dump);
  std::string line, section;
  while (std::getline(in, line)) {
    if (line.rfind("images (", 0) == 0)
      section = "images";
    else if (line.rfind("passes (", 0) == 0)
      section = "passes";
    else if (line.rfind("end of frame", 0) == 0)
      section = "";
    else if (section == "images" && line.rfind("  ", 0) == 0)
      l.images.push_back(line.substr(2));
    else if (section == "passes" && line.size() > 4 && line[2] >= '0' && line[2] <= '9')
      l.passes.push_back(line.substr(line.find(". ") + 2, line.find(" (") - line.find(". ") - 2));
  }
  return l;
}

Lists frame_of(const FrameSpec& spec, bool steady) {
  std::array<bool, kPersistentCount> valid{};
  valid.fill(steady);
  FrameGraph f = build_frame(spec, valid);
  CompileResult r =
      f.graph.compile(spec.width, spec.height, [](VkFormat) { return ~VkFormatFeatureFlags2(0); });
  EXPECT_TRUE(r.ok()) << r.error_text();
  if (!r.ok()) return {};
  return lists_of(dump_text(f.graph, *r.graph));
}

Lists frame_of(const std::string& scene_file, bool steady,
               std::optional<ShaftMethod> method = std::nullopt) {
  FrameSpec spec;
  if (!scene_file.empty())
    spec = spec_from_scene(std::make_shared<const Scene>(
        load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/" + scene_file)));
  if (method) spec.shaft_method = *method;
  return frame_of(spec, steady);
}

using V = std::vector<std::string>;

V concat(std::initializer_list<V> parts) {
  V out;
  for (const V& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

// The images every sample scene shares (960 x 540), as the dump prints them.
const std::string kGsun = "gsun_table  R32G32B32A32_SFLOAT  256x128  imported (contents kept)";
const V kDomes = {"sky_dome_rayleigh  R16G16B16A16_SFLOAT  128x256  imported (contents kept)",
                  "sky_dome_mie  R16G16B16A16_SFLOAT  128x256  imported (contents kept)"};
const std::string kHdr = "hdr  R16G16B16A16_SFLOAT  960x540 (output x1)  exported as TransferSrc";
const std::string kLdr = "ldr  R8G8B8A8_UNORM  960x540 (output x1)  exported as TransferSrc";
const V kTerrainImages = {"shadow_map  D32_SFLOAT  2048x2048",
                          "depth  D32_SFLOAT  960x540 (output x1)"};
const std::string kRayEnd = "shafts_ray_end  OTHER_FORMAT  960x540 (output x1)";  // R32G32_SFLOAT
const std::string kShaftStats = "shaft_stats  R32_SFLOAT  120x68  exported as TransferSrc";
const std::string kShaftAccum = "shafts_accum  R32G32B32A32_SFLOAT  960x540 (output x1)";
const std::string kShaftShielded = "shafts_shielded  R16G16B16A16_SFLOAT  960x540 (output x1)";
const V kCloudImages = {"cloud_density  R32_SFLOAT  130x66x130  imported (contents kept)",
                        "cloud_attenuation  R16G16B16A16_SFLOAT  128x128 [83 layers]",
                        "cloud_accum  R32G32B32A32_SFLOAT  960x540 (output x1)"};
// The clouds' view moments, which only the slice-based shaft methods read.
const std::string kCloudMoments = "cloud_view_moments  R32G32B32A32_SFLOAT  960x540 (output x1)";

// Each method's passes after the sky (and the clouds), and the images it adds
// after shafts_ray_end's statistics.
struct MethodPasses {
  ShaftMethod method;
  V passes;
  V images;
  bool cloud_moments;  // reads the clouds' view moments
};
const MethodPasses kMethods[] = {
    {ShaftMethod::Subtract, {"shafts_subtract", "shafts_resolve"}, {kShaftShielded}, true},
    {ShaftMethod::Subtract32, {"shafts_subtract32", "shafts_resolve"}, {kShaftAccum}, true},
    {ShaftMethod::FullVolume,
     {"shafts_fullvolume", "shafts_fullvolume_resolve"},
     {kShaftAccum},
     true},
    {ShaftMethod::SubtractInPlace, {"shafts_subtract_inplace", "shafts_clamp"}, {}, true},
    {ShaftMethod::RayMarch, {"shafts_raymarch"}, {}, false},
};

TEST(FrameGraph, SkySceneHasNoTerrainShadowMapOrDepth) {
  Lists l = frame_of("sky.gltf", false);
  EXPECT_EQ(l.passes, (V{"gsun", "sky_integrate", "sky", "output"}));
  // The first frame writes the persistent tables and hands them on.
  EXPECT_EQ(l.images,
            (V{"gsun_table  R32G32B32A32_SFLOAT  256x128  imported  exported as SampledFragment",
               "sky_dome_rayleigh  R16G16B16A16_SFLOAT  128x256  imported  exported as "
               "SampledFragment",
               "sky_dome_mie  R16G16B16A16_SFLOAT  128x256  imported  exported as SampledFragment",
               kHdr, kLdr}));
}

TEST(FrameGraph, SteadyFrameReusesTheTables) {
  Lists l = frame_of("sky.gltf", true);
  EXPECT_EQ(l.passes, (V{"sky", "output"}));
  EXPECT_EQ(l.images, concat({kDomes, {kHdr, kLdr}}));
}

// No occluder, no shafts: every method gives the same sky frame.
TEST(FrameGraph, SkySceneHasNoShaftsWithAnyMethod) {
  for (ShaftMethod m :
       {ShaftMethod::Subtract, ShaftMethod::Subtract32, ShaftMethod::SubtractInPlace,
        ShaftMethod::FullVolume, ShaftMethod::RayMarch, ShaftMethod::None}) {
    Lists l = frame_of("sky.gltf", true, m);
    EXPECT_EQ(l.passes, (V{"sky", "output"})) << shaft_method_name(m);
    EXPECT_EQ(l.images, concat({kDomes, {kHdr, kLdr}})) << shaft_method_name(m);
  }
}

TEST(FrameGraph, TerrainScenesHaveShadowMapTerrainAndDepth) {
  for (const char* scene : {"valley.gltf", "noon.gltf"}) {
    Lists l = frame_of(scene, true, ShaftMethod::None);
    EXPECT_EQ(l.passes, (V{"shadow_map", "terrain", "sky", "output"})) << scene;
    EXPECT_EQ(l.images, concat({{kGsun}, kDomes, {kHdr}, kTerrainImages, {kLdr}})) << scene;
  }
}

// The frames a terrain scene (valley, noon) and cumulus make with method m.
Lists terrain_frame(const MethodPasses& m) {
  return {
      concat({{"shadow_map", "terrain", "shafts_ray_end", "sky"}, m.passes, {"output"}}),
      concat({{kGsun}, kDomes, {kHdr}, kTerrainImages, {kRayEnd, kShaftStats}, m.images, {kLdr}})};
}

Lists cumulus_frame(const MethodPasses& m) {
  return {concat({{"shadow_map", "terrain", "shafts_ray_end", "sky", "cloud_attenuation",
                   "cloud_slices", "cloud_composite"},
                  m.passes,
                  {"output"}}),
          concat({{kGsun},
                  kDomes,
                  {kHdr},
                  kTerrainImages,
                  {kRayEnd},
                  kCloudImages,
                  m.cloud_moments ? V{kCloudMoments} : V{},
                  {kShaftStats},
                  m.images,
                  {kLdr}})};
}

void expect_lists(const Lists& got, const Lists& want, const std::string& what) {
  EXPECT_EQ(got.passes, want.passes) << what;
  EXPECT_EQ(got.images, want.images) << what;
}

// The scenes' default method is subtract (kMethods[0]).
TEST(FrameGraph, TerrainScenesWithShaftsAddTheSubtraction) {
  ASSERT_EQ(kMethods[0].method, ShaftMethod::Subtract);
  for (const char* scene : {"valley.gltf", "noon.gltf"})
    expect_lists(frame_of(scene, true), terrain_frame(kMethods[0]), scene);
}

TEST(FrameGraph, TerrainScenesWithEachShaftMethod) {
  for (const char* scene : {"valley.gltf", "noon.gltf"})
    for (const MethodPasses& m : kMethods)
      expect_lists(frame_of(scene, true, m.method), terrain_frame(m),
                   std::string(scene) + " " + shaft_method_name(m.method));
}

TEST(FrameGraph, CumulusHasTerrainAndItsClouds) {
  ASSERT_EQ(kMethods[0].method, ShaftMethod::Subtract);
  expect_lists(frame_of("cumulus.gltf", true), cumulus_frame(kMethods[0]), "cumulus");
}

TEST(FrameGraph, CumulusWithEachShaftMethod) {
  for (const MethodPasses& m : kMethods)
    expect_lists(frame_of("cumulus.gltf", true, m.method), cumulus_frame(m),
                 shaft_method_name(m.method));
  Lists none = frame_of("cumulus.gltf", true, ShaftMethod::None);
  EXPECT_EQ(none.passes, (V{"shadow_map", "terrain", "sky", "cloud_attenuation", "cloud_slices",
                            "cloud_composite", "output"}));
  EXPECT_EQ(none.images, concat({{kGsun}, kDomes, {kHdr}, kTerrainImages, kCloudImages, {kLdr}}));
}

// scenes/README.md's complete example makes a frame (spec_from_scene refuses
// a method the renderer does not have) whose graph compiles: terrain, clouds
// and the shafts of its method.
TEST(FrameGraph, ReadmeExampleMakesAFrame) {
  test::TempDir dir;
  test::ReadmeExample ex = test::write_readme_example(
      dir.path, std::filesystem::path(SHAFTS_SOURCE_DIR) / "scenes" / "README.md");
  FrameSpec spec = spec_from_scene(std::make_shared<const Scene>(load_scene(ex.gltf)));
  EXPECT_EQ(spec.shaft_method, ShaftMethod::Subtract32);
  EXPECT_EQ(spec.width, 960u);
  EXPECT_EQ(spec.shaft_slices, 83u);
  EXPECT_EQ(spec.cloud_ambient, 0.1);
  Lists l = frame_of(spec, true);
  EXPECT_EQ(l.passes, concat({{"shadow_map", "terrain", "shafts_ray_end", "sky",
                               "cloud_attenuation", "cloud_slices", "cloud_composite"},
                              kMethods[1].passes,
                              {"output"}}));
}

}  // namespace
}  // namespace shafts
