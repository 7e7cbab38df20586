// The compiled graph holds only what each scene needs: the exact passes and
// images of every sample scene, read from the compiled plan.
// Building and compiling a frame needs no device; formats are taken as
// supported.
#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>

#include "engine/frame/frame.h"
#include "engine/graph/graph_verify.h"
#include "passes/epipolar.h"
#include "passes/froxel.h"
#include "tests/gpu_fixture.h"
#include "tests/graph_testing.h"
#include "tests/readme_example.h"

namespace shafts {
namespace {

using test::KeptImage;
using Lists = test::KeptFrame;

Lists frame_of(const FrameSpec& spec, const std::array<bool, kPersistentCount>& valid) {
  FrameGraph f = build_frame(spec, valid);
  CompileResult r =
      f.graph.compile(spec.width, spec.height, [](VkFormat) { return ~VkFormatFeatureFlags2(0); });
  EXPECT_TRUE(r.ok()) << r.error_text();
  if (!r.ok()) return {};
  return test::kept_of(f.graph, *r.graph);
}

// steady: every persistent image valid (a later frame of the same view).
Lists frame_of(const FrameSpec& spec, bool steady) {
  std::array<bool, kPersistentCount> valid{};
  valid.fill(steady);
  return frame_of(spec, valid);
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

using V = std::vector<KeptImage>;
using P = std::vector<std::string>;

template <class T>
std::vector<T> joined(std::initializer_list<std::vector<T>> parts) {
  std::vector<T> out;
  for (const std::vector<T>& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}
V concat(std::initializer_list<V> parts) { return joined(parts); }
P concat_passes(std::initializer_list<P> parts) { return joined(parts); }

// The images every sample scene shares (960 x 540).
constexpr VkFormat kRGBA16F = VK_FORMAT_R16G16B16A16_SFLOAT,
                   kRGBA32F = VK_FORMAT_R32G32B32A32_SFLOAT;
KeptImage output_image(std::string name, VkFormat format, std::optional<Access> exported = {}) {
  return {.name = std::move(name),
          .format = format,
          .width = 960,
          .height = 540,
          .output_relative = true,
          .exported = exported};
}
const KeptImage kGsun = {.name = "gsun_table",
                         .format = kRGBA32F,
                         .width = 256,
                         .height = 128,
                         .import = KeptImage::ImportedKept};
const V kDomes = {{.name = "sky_dome_rayleigh",
                   .format = kRGBA16F,
                   .width = 128,
                   .height = 256,
                   .import = KeptImage::ImportedKept},
                  {.name = "sky_dome_mie",
                   .format = kRGBA16F,
                   .width = 128,
                   .height = 256,
                   .import = KeptImage::ImportedKept}};
const KeptImage kHdr = output_image("hdr", kRGBA16F, Access::TransferSrc);
const KeptImage kLdr = output_image("ldr", VK_FORMAT_R8G8B8A8_UNORM, Access::TransferSrc);
// The shadow map is persistent (fitted to the terrain, not to the camera): a
// steady frame imports it with its contents and hands it on in the state it
// imports it in.
const KeptImage kShadowMap = {.name = "shadow_map",
                              .format = VK_FORMAT_D32_SFLOAT,
                              .width = 2048,
                              .height = 2048,
                              .import = KeptImage::ImportedKept,
                              .exported = Access::DepthSampledFragment};
// The camera's scattering volume (passes/scatter_volume.h), declared after
// the shadow map for the terrain's aerial perspective.
KeptImage scatter_image(const char* name) {
  return {.name = name,
          .format = kRGBA32F,
          .width = SHAFTS_SCATTER_VOLUME_WIDTH,
          .height = SHAFTS_SCATTER_VOLUME_HEIGHT,
          .depth = SHAFTS_SCATTER_VOLUME_DEPTH};
}
const V kTerrainImages = {
    kShadowMap, scatter_image("scatter_rayleigh"), scatter_image("scatter_mie"),
    scatter_image("scatter_extinction"), output_image("depth", VK_FORMAT_D32_SFLOAT),
    // The terrain's surface buffers (passes/terrain.h).
    output_image("terrain_surface", kRGBA32F), output_image("terrain_face", kRGBA32F)};
const KeptImage kRayEnd = output_image("shafts_ray_end", VK_FORMAT_R32G32_SFLOAT);
const KeptImage kShaftStats = {.name = "shaft_stats",
                               .format = VK_FORMAT_R32_SFLOAT,
                               .width = 120,
                               .height = 68,
                               .exported = Access::TransferSrc};
const KeptImage kShaftAccum = output_image("shafts_accum", kRGBA32F);
const KeptImage kShaftShielded = output_image("shafts_shielded", kRGBA16F);
// The blur of the interleaved slices' sum (passes/shafts_blur.h), in the sum's format.
const V kShaftBlur16 = {output_image("shafts_blur_x", kRGBA16F),
                        output_image("shafts_shielded_blurred", kRGBA16F)};
const V kShaftBlur32 = {output_image("shafts_blur_x", kRGBA32F),
                        output_image("shafts_accum_blurred", kRGBA32F)};
const V kCloudImages = {{.name = "cloud_density",  // cumulus: 144 x 72 x 144 voxels and a border
                         .format = VK_FORMAT_R32_SFLOAT,
                         .width = 146,
                         .height = 74,
                         .depth = 146,
                         .import = KeptImage::ImportedKept},
                        {.name = "cloud_attenuation",
                         .format = VK_FORMAT_R16_SFLOAT,
                         .width = 128,
                         .height = 128,
                         .layers = 83}};
// Declared before the terrain (which reads the attenuation) with terrain,
// the accumulation with the slices.
const KeptImage kCloudAccum = output_image("cloud_accum", kRGBA32F);
// The clouds' view moments, which only the slice-based shaft methods read.
const KeptImage kCloudMoments = output_image("cloud_view_moments", kRGBA32F);

// The subtract methods' cull mask (passes/shafts_cull.h): the shadow map's
// min maps, kept with it (a steady frame imports them with their contents),
// the tiles' shadowed ranges and the depth-stencil mask.
KeptImage min_map(const char* name, uint32_t size) {
  return {.name = name,
          .format = VK_FORMAT_R32_SFLOAT,
          .width = size,
          .height = size,
          .import = KeptImage::ImportedKept,
          .exported = Access::SampledCompute};
}
const V kCullMinMaps = {min_map("shafts_cull_min1", 256), min_map("shafts_cull_min2", 32)};
const KeptImage kCullRanges = {
    .name = "shafts_cull_ranges", .format = VK_FORMAT_R32G32_UINT, .width = 120, .height = 68};
const KeptImage kCullMask = output_image("shafts_cull_mask", VK_FORMAT_D32_SFLOAT_S8_UINT);
const P kCullPasses = {"shafts_cull_ranges", "shafts_cull_mask"};
// The froxel grid at the default depth (passes/froxel.h): nodes every
// kFroxelTile pixels of the 960 x 540 output, edges included.
KeptImage froxel_image(const char* name, uint32_t depth) {
  return {.name = name,
          .format = kRGBA32F,
          .width = 960 / kFroxelTile + 1,
          .height = (540 + kFroxelTile - 1) / kFroxelTile + 1,
          .depth = depth};
}
const uint32_t kFroxelDepth = FrameSpec{}.froxel_depth;
const V kFroxelImages = {froxel_image("froxel_cell_rayleigh", kFroxelDepth),
                         froxel_image("froxel_cell_mie", kFroxelDepth),
                         froxel_image("froxel_cell_extinction", kFroxelDepth),
                         froxel_image("froxel_rayleigh", kFroxelDepth + 1),
                         froxel_image("froxel_mie", kFroxelDepth + 1)};
// The epipolar method's samples (passes/epipolar.h): kEpipolarLines lines
// across, the default samples along each down, whatever the output's size.
KeptImage epipolar_image(const char* name) {
  return {.name = name,
          .format = kRGBA32F,
          .width = kEpipolarLines,
          .height = FrameSpec{}.epipolar_samples};
}
const V kEpipolarImages = {
    epipolar_image("epipolar_coords"),         epipolar_image("epipolar_sources"),
    epipolar_image("epipolar_march_rayleigh"), epipolar_image("epipolar_march_mie"),
    epipolar_image("epipolar_rayleigh"),       epipolar_image("epipolar_mie")};

// Each method's passes after the sky (and the clouds), and the images it adds
// after shafts_ray_end's statistics.
struct MethodPasses {
  ShaftMethod method;
  P passes;
  V images;
  bool cloud_moments;   // reads the clouds' view moments
  bool culled = false;  // the slices are tested against the cull mask
};
const MethodPasses kMethods[] = {
    {ShaftMethod::Subtract,
     concat_passes(
         {kCullPasses, {"shafts_subtract", "shafts_blur_x", "shafts_blur_y", "shafts_resolve"}}),
     {kCullRanges, kCullMask, kShaftShielded, kShaftBlur16[0], kShaftBlur16[1]},
     true,
     true},
    {ShaftMethod::Subtract32,
     concat_passes(
         {kCullPasses, {"shafts_subtract32", "shafts_blur_x", "shafts_blur_y", "shafts_resolve"}}),
     {kCullRanges, kCullMask, kShaftAccum, kShaftBlur32[0], kShaftBlur32[1]},
     true,
     true},
    {ShaftMethod::FullVolume,
     {"shafts_fullvolume", "shafts_fullvolume_resolve"},
     {kShaftAccum},
     true},
    {ShaftMethod::SubtractInPlace,
     concat_passes({kCullPasses, {"shafts_subtract_inplace", "shafts_clamp"}}),
     {kCullRanges, kCullMask},
     true,
     true},
    {ShaftMethod::RayMarch, {"shafts_raymarch"}, {}, false},
    {ShaftMethod::Froxel,
     {"shafts_froxel_scatter", "shafts_froxel_integrate", "shafts_froxel_apply"},
     kFroxelImages,
     false},
    {ShaftMethod::Epipolar,
     {"shafts_epipolar_coords", "shafts_epipolar_refine", "shafts_epipolar_march",
      "shafts_epipolar_interpolate", "shafts_epipolar_apply"},
     kEpipolarImages,
     false},
};

TEST(FrameGraph, SkySceneHasNoTerrainShadowMapOrDepth) {
  Lists l = frame_of("sky.gltf", false);
  EXPECT_EQ(l.passes, (P{"gsun", "sky_integrate", "sky", "output"}));
  // The first frame writes the persistent tables and hands them on.
  EXPECT_EQ(l.images, (V{{.name = "gsun_table",
                          .format = kRGBA32F,
                          .width = 256,
                          .height = 128,
                          .import = KeptImage::Imported,
                          .exported = Access::SampledFragment},
                         {.name = "sky_dome_rayleigh",
                          .format = kRGBA16F,
                          .width = 128,
                          .height = 256,
                          .import = KeptImage::Imported,
                          .exported = Access::SampledFragment},
                         {.name = "sky_dome_mie",
                          .format = kRGBA16F,
                          .width = 128,
                          .height = 256,
                          .import = KeptImage::Imported,
                          .exported = Access::SampledFragment},
                         kHdr,
                         kLdr}));
}

TEST(FrameGraph, SteadyFrameReusesTheTables) {
  Lists l = frame_of("sky.gltf", true);
  EXPECT_EQ(l.passes, (P{"sky", "output"}));
  // The g_sun table too: the sky pass reads it for the sun's disc.
  EXPECT_EQ(l.images, concat({{kGsun}, kDomes, {kHdr, kLdr}}));
}

// No occluder, no shafts: every method gives the same sky frame.
TEST(FrameGraph, SkySceneHasNoShaftsWithAnyMethod) {
  for (ShaftMethod m :
       {ShaftMethod::Subtract, ShaftMethod::Subtract32, ShaftMethod::SubtractInPlace,
        ShaftMethod::FullVolume, ShaftMethod::RayMarch, ShaftMethod::Froxel, ShaftMethod::Epipolar,
        ShaftMethod::None}) {
    Lists l = frame_of("sky.gltf", true, m);
    EXPECT_EQ(l.passes, (P{"sky", "output"})) << shaft_method_name(m);
    EXPECT_EQ(l.images, concat({{kGsun}, kDomes, {kHdr, kLdr}})) << shaft_method_name(m);
  }
}

// The first frame of a terrain scene draws every persistent image: the sky's
// tables and the shadow map, which it hands on to the next frame.
TEST(FrameGraph, FirstTerrainFrameDrawsTheShadowMapAndTheSky) {
  Lists l = frame_of("valley.gltf", false);
  EXPECT_EQ(l.passes,
            (P{"gsun", "sky_integrate", "shadow_map", "scatter_volume", "terrain", "terrain_shade",
               "shafts_ray_end", "sky", "shafts_cull_min1", "shafts_cull_min2",
               "shafts_cull_ranges", "shafts_cull_mask", "shafts_subtract", "shafts_blur_x",
               "shafts_blur_y", "shafts_resolve", "output"}));
  KeptImage shadow = kShadowMap;
  shadow.import = KeptImage::Imported;
  ASSERT_GE(l.images.size(), 5u);
  EXPECT_EQ(l.images[4], shadow);
}

// A steady frame (every persistent image valid): the shadow map and the sky's
// passes are left out, and what is left is the camera's work.
TEST(FrameGraph, SteadyTerrainFrameLeavesOutTheShadowMapAndSkyPasses) {
  Lists l = frame_of("valley.gltf", true);
  EXPECT_EQ(l.passes, (P{"scatter_volume", "terrain", "terrain_shade", "shafts_ray_end", "sky",
                         "shafts_cull_ranges", "shafts_cull_mask", "shafts_subtract",
                         "shafts_blur_x", "shafts_blur_y", "shafts_resolve", "output"}));
  ASSERT_GE(l.images.size(), 5u);
  EXPECT_EQ(l.images[4], kShadowMap);
}

// Each persistent image is kept or redrawn on its own key (the renderer's
// keys; that a moved camera keeps the shadow map is tested on the device in
// tests/terrain_test.cpp): here the shadow map alone stale, then alone kept.
TEST(FrameGraph, TheShadowMapIsKeptOrDrawnOnItsOwn) {
  FrameSpec spec = spec_from_scene(std::make_shared<const Scene>(
      load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf")));
  spec.shaft_method = ShaftMethod::None;
  std::array<bool, kPersistentCount> valid{};
  valid.fill(true);
  valid[size_t(Persistent::ShadowMap)] = false;
  EXPECT_EQ(frame_of(spec, valid).passes,
            (P{"shadow_map", "scatter_volume", "terrain", "terrain_shade", "sky", "output"}));
  valid.fill(false);
  valid[size_t(Persistent::ShadowMap)] = true;
  EXPECT_EQ(frame_of(spec, valid).passes, (P{"gsun", "sky_integrate", "scatter_volume", "terrain",
                                             "terrain_shade", "sky", "output"}));
}

// Each persistent image as declared once (persistent_image): made after what
// it is made from (the renderer decides validity in that order), and imported
// by the frame that makes it with its description, then left in its state.
TEST(FrameGraph, PersistentImagesAreImportedAndLeftAsDeclared) {
  for (size_t p = 0; p < kPersistentCount; ++p)
    for (Persistent from : persistent_image(Persistent(p)).made_from)
      EXPECT_LT(size_t(from), p) << persistent_image(Persistent(p)).desc({}).name;
  FrameSpec spec = spec_from_scene(std::make_shared<const Scene>(
      load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf")));
  spec.shaft_method = ShaftMethod::Epipolar;
  spec.epipolar_trees = true;
  std::array<bool, kPersistentCount> stale{};
  const FrameGraph f = build_frame(spec, stale);
  for (Persistent p : {Persistent::GsunTable, Persistent::DomeRayleigh, Persistent::DomeMie,
                       Persistent::ShadowMap, Persistent::EpipolarMinMax}) {
    const PersistentImage& decl = persistent_image(p);
    ASSERT_NE(f.persistent_ids[size_t(p)], UINT32_MAX) << decl.desc(spec).name;
    const ImageNode& img = f.graph.images()[f.persistent_ids[size_t(p)]];
    EXPECT_EQ(img.desc.name, decl.desc(spec).name);
    EXPECT_TRUE(img.imported && !img.import_state.contents_valid) << img.desc.name;
    EXPECT_EQ(img.import_state.last_access, decl.state) << img.desc.name;
    EXPECT_EQ(img.export_access, std::optional<Access>(decl.state)) << img.desc.name;
  }
}

TEST(FrameGraph, TerrainScenesHaveShadowMapTerrainAndDepth) {
  for (const char* scene : {"valley.gltf", "noon.gltf"}) {
    Lists l = frame_of(scene, true, ShaftMethod::None);
    EXPECT_EQ(l.passes, (P{"scatter_volume", "terrain", "terrain_shade", "sky", "output"}))
        << scene;
    EXPECT_EQ(l.images, concat({{kGsun}, kDomes, {kHdr}, kTerrainImages, {kLdr}})) << scene;
  }
}

// The frames a terrain scene (valley, noon) and cumulus make with method m.
Lists terrain_frame(const MethodPasses& m) {
  return {concat_passes({{"scatter_volume", "terrain", "terrain_shade", "shafts_ray_end", "sky"},
                         m.passes,
                         {"output"}}),
          concat({{kGsun},
                  kDomes,
                  {kHdr},
                  kTerrainImages,
                  {kRayEnd},
                  m.culled ? kCullMinMaps : V{},
                  {kShaftStats},
                  m.images,
                  {kLdr}})};
}

Lists cumulus_frame(const MethodPasses& m) {
  return {concat_passes({{"cloud_attenuation", "scatter_volume", "terrain", "terrain_shade",
                          "shafts_ray_end", "sky", "cloud_slices", "cloud_composite"},
                         m.passes,
                         {"output"}}),
          concat({{kGsun},
                  kDomes,
                  {kHdr},
                  kCloudImages,
                  kTerrainImages,
                  {kRayEnd},
                  m.culled ? kCullMinMaps : V{},
                  {kCloudAccum},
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

// At a reduced shaft scale (FrameSpec::shaft_scale) the subtract methods
// reduce the ray ends, draw their slices into a sum at the reduced size and
// upsample it in place of the resolve; at scale 1 the frame is the full-scale
// one above.
TEST(FrameGraph, ReducedShaftScaleDrawsTheSlicesIntoReducedImages) {
  FrameSpec spec = spec_from_scene(std::make_shared<const Scene>(
      load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf")));
  spec.shaft_scale = 1.0;
  expect_lists(frame_of(spec, true), terrain_frame(kMethods[0]), "valley at scale 1");
  spec.shaft_scale = 0.5;
  auto reduced = [](const char* name, VkFormat format) {
    return KeptImage{
        .name = name, .format = format, .width = 480, .height = 270, .output_relative = true};
  };
  for (auto [method, slices, sum, format] :
       {std::tuple{ShaftMethod::Subtract, "shafts_subtract", "shafts_shielded_reduced", kRGBA16F},
        std::tuple{ShaftMethod::Subtract32, "shafts_subtract32", "shafts_accum_reduced",
                   kRGBA32F}}) {
    spec.shaft_method = method;
    MethodPasses m{
        method,
        {"shafts_ray_end_reduce", slices, "shafts_upsample"},
        {reduced("shafts_ray_end_reduced", VK_FORMAT_R32G32_SFLOAT), reduced(sum, format)},
        true};
    expect_lists(frame_of(spec, true), terrain_frame(m),
                 std::string("valley at scale 0.5, ") + shaft_method_name(method));
  }
}

// With `--epipolar-trees on` (FrameSpec::epipolar_trees) the epipolar method
// adds its min/max trees: the shadow map's block min/max map, kept with it
// (a steady frame imports it with its contents; the first writes it), and
// the trees, as many rows as the frame needs (epipolar_layout), declared
// after the samples' coordinates and sources and read by the march.
TEST(FrameGraph, EpipolarTreesAddTheirPassesAndImages) {
  const MethodPasses& plain = kMethods[std::size(kMethods) - 1];
  ASSERT_EQ(plain.method, ShaftMethod::Epipolar);
  for (const char* scene : {"valley.gltf", "cumulus.gltf"}) {
    FrameSpec spec = spec_from_scene(std::make_shared<const Scene>(
        load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/" + scene)));
    spec.shaft_method = ShaftMethod::Epipolar;
    spec.epipolar_trees = true;
    const EpipolarLayout layout = epipolar_layout(spec, shaft_slicing(spec));
    ASSERT_GE(layout.tree_entries, 2u) << scene;
    MethodPasses m = plain;
    m.passes.insert(m.passes.begin() + 2, "shafts_epipolar_tree");
    m.images.insert(m.images.begin() + 2, {.name = "epipolar_tree",
                                           .format = VK_FORMAT_R32G32_SFLOAT,
                                           .width = kEpipolarLines,
                                           .height = 2 * layout.tree_entries - 1});
    const uint32_t blocks = 2048 / kEpipolarTreeBlock;
    const KeptImage minmax = {.name = "shafts_epipolar_minmax",
                              .format = VK_FORMAT_R32G32_SFLOAT,
                              .width = blocks,
                              .height = blocks,
                              .import = KeptImage::ImportedKept,
                              .exported = Access::SampledCompute};
    Lists want = std::string(scene) == "valley.gltf" ? terrain_frame(m) : cumulus_frame(m);
    // After the ray ends (and with clouds the attenuation's images before them).
    auto at = std::find_if(want.images.begin(), want.images.end(),
                           [](const KeptImage& i) { return i.name == "shafts_ray_end"; });
    ASSERT_NE(at, want.images.end());
    want.images.insert(at + 1, minmax);
    expect_lists(frame_of(spec, true), want, scene);
    // The first frame writes the map.
    std::array<bool, kPersistentCount> valid{};
    valid.fill(true);
    valid[size_t(Persistent::EpipolarMinMax)] = false;
    const Lists first = frame_of(spec, valid);
    EXPECT_NE(std::find(first.passes.begin(), first.passes.end(), "shafts_epipolar_minmax"),
              first.passes.end())
        << scene;
  }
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
  EXPECT_EQ(none.passes, (P{"cloud_attenuation", "scatter_volume", "terrain", "terrain_shade",
                            "sky", "cloud_slices", "cloud_composite", "output"}));
  EXPECT_EQ(none.images,
            concat({{kGsun}, kDomes, {kHdr}, kCloudImages, kTerrainImages, {kCloudAccum}, {kLdr}}));
}

// The DOT dump (`shafts graph --dot`, engine/graph/frame-graph.svg) of every
// sample scene's first frame: each node has an edge.
TEST(FrameGraph, DotDumpHasNoNodeWithoutAnEdge) {
  for (const char* file : {"sky.gltf", "noon.gltf", "valley.gltf", "cumulus.gltf"}) {
    FrameSpec spec = spec_from_scene(std::make_shared<const Scene>(
        load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/" + file)));
    FrameGraph f = build_frame(spec, {});
    CompileResult r = f.graph.compile(spec.width, spec.height,
                                      [](VkFormat) { return ~VkFormatFeatureFlags2(0); });
    ASSERT_TRUE(r.ok()) << r.error_text();
    const std::string dot = dump_dot(f.graph, *r.graph);
    EXPECT_EQ(test::unconnected_dot_nodes(dot), std::vector<std::string>{}) << file;
  }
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
  EXPECT_EQ(l.passes,
            concat_passes({{"cloud_attenuation", "scatter_volume", "terrain", "terrain_shade",
                            "shafts_ray_end", "sky", "cloud_slices", "cloud_composite"},
                           kMethods[1].passes,
                           {"output"}}));
}

// Every sample scene with every method, first and steady frame: the aliased
// plan passes the verifier (no two images sharing bytes are live together,
// every hand-over has its barrier), and the frames of the default method
// save memory (its shielded sum is dead once resolved; fullvolume's images
// all live to its last pass, so it saves nothing on the terrain scenes).
TEST(FrameGraphMemory, EverySampleFrameAliasesVerifiably) {
  for (const char* file : {"valley.gltf", "noon.gltf", "sky.gltf", "cumulus.gltf"}) {
    FrameSpec base = spec_from_scene(std::make_shared<const Scene>(
        load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/" + file)));
    for (ShaftMethod m : kShaftMethods)
      for (bool steady : {false, true}) {
        FrameSpec spec = base;
        spec.shaft_method = m;
        std::array<bool, kPersistentCount> valid{};
        valid.fill(steady);
        FrameGraph f = build_frame(spec, valid);
        CompileResult r = f.graph.compile(spec.width, spec.height,
                                          [](VkFormat) { return ~VkFormatFeatureFlags2(0); });
        ASSERT_TRUE(r.ok()) << r.error_text();
        const std::string what = std::string(file) + " " + shaft_method_name(m);
        EXPECT_TRUE(r.graph->aliasing) << what;
        std::vector<std::string> problems = verify_plan(f.graph, *r.graph);
        EXPECT_TRUE(problems.empty()) << what << ": " << problems.front();
        EXPECT_LE(r.graph->aliased_transient_bytes, r.graph->transient_bytes) << what;
        if (spec.has_shafts() && m == ShaftMethod::Subtract) {
          EXPECT_LT(r.graph->aliased_transient_bytes, r.graph->transient_bytes) << what;
        }
      }
  }
}

// The shielded sum of method subtract, overridden, is declared in the new
// format, so its pass (and pipeline) use it; other images keep theirs.
TEST(FrameGraphMemory, AFormatOverrideReachesThePassesThatDeclareTheImage) {
  FrameSpec spec = spec_from_scene(std::make_shared<const Scene>(
      load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf")));
  spec.shaft_method = ShaftMethod::Subtract;
  spec.image_formats = {{"shafts_shielded", "R32G32B32A32_SFLOAT"}};
  std::array<bool, kPersistentCount> valid{};
  FrameGraph f = build_frame(spec, valid);
  bool found = false;
  for (const ImageNode& img : f.graph.images()) {
    if (img.desc.name == "shafts_shielded") {
      found = true;
      EXPECT_EQ(img.desc.format, VK_FORMAT_R32G32B32A32_SFLOAT);
      EXPECT_EQ(img.declared_format, VK_FORMAT_R16G16B16A16_SFLOAT);
    } else {
      EXPECT_FALSE(img.declared_format) << img.desc.name;
    }
  }
  EXPECT_TRUE(found);
  CompileResult r =
      f.graph.compile(spec.width, spec.height, [](VkFormat) { return ~VkFormatFeatureFlags2(0); });
  EXPECT_TRUE(r.ok()) << r.error_text();
  // hdr is a storage image of the resolve pass, whose shader declares rgba16f.
  spec.image_formats = {{"hdr", "R32G32B32A32_SFLOAT"}};
  FrameGraph h = build_frame(spec, valid);
  CompileResult refused =
      h.graph.compile(spec.width, spec.height, [](VkFormat) { return ~VkFormatFeatureFlags2(0); });
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error_text().find("image 'hdr' cannot be R32G32B32A32_SFLOAT"),
            std::string::npos)
      << refused.error_text();
}

}  // namespace
}  // namespace shafts
