// The compiled graph holds only what each scene needs (issue 3 §4): the exact
// passes and images of every sample scene, read from the stable text dump.
// Building and compiling a frame needs no device; formats are taken as
// supported.
#include <gtest/gtest.h>

#include <sstream>

#include "engine/frame.h"

namespace shafts {
namespace {

struct Lists {
  std::vector<std::string> passes, images;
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
      l.images.push_back(line.substr(2, line.find("  ", 2) - 2));
    else if (section == "passes" && line.size() > 4 && line[2] >= '0' && line[2] <= '9')
      l.passes.push_back(line.substr(line.find(". ") + 2, line.find(" (") - line.find(". ") - 2));
  }
  return l;
}

Lists frame_of(const std::string& scene_file, bool steady,
               std::optional<ShaftMethod> method = std::nullopt) {
  FrameSpec spec;
  if (!scene_file.empty())
    spec = spec_from_scene(std::make_shared<const Scene>(
        load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/" + scene_file)));
  if (method) spec.shaft_method = *method;
  std::array<bool, kPersistentCount> valid{};
  valid.fill(steady);
  FrameGraph f = build_frame(spec, valid);
  CompileResult r =
      f.graph.compile(spec.width, spec.height, [](VkFormat) { return ~VkFormatFeatureFlags2(0); });
  EXPECT_TRUE(r.ok()) << r.error_text();
  return lists_of(dump_text(f.graph, *r.graph));
}

using V = std::vector<std::string>;

TEST(FrameGraph, SkySceneHasNoTerrainShadowMapOrDepth) {
  Lists l = frame_of("sky.gltf", false);
  EXPECT_EQ(l.passes, (V{"gsun", "sky_integrate", "sky", "output"}));
  EXPECT_EQ(l.images, (V{"gsun_table", "sky_dome_rayleigh", "sky_dome_mie", "hdr", "ldr"}));
}

TEST(FrameGraph, SteadyFrameReusesTheTables) {
  Lists l = frame_of("sky.gltf", true);
  EXPECT_EQ(l.passes, (V{"sky", "output"}));
  EXPECT_EQ(l.images, (V{"sky_dome_rayleigh", "sky_dome_mie", "hdr", "ldr"}));
}

TEST(FrameGraph, TerrainScenesHaveShadowMapTerrainAndDepth) {
  for (const char* scene : {"valley.gltf", "noon.gltf"}) {
    Lists l = frame_of(scene, true, ShaftMethod::None);
    EXPECT_EQ(l.passes, (V{"shadow_map", "terrain", "sky", "output"})) << scene;
    EXPECT_EQ(l.images, (V{"gsun_table", "sky_dome_rayleigh", "sky_dome_mie", "hdr", "shadow_map",
                           "depth", "ldr"}))
        << scene;
  }
}

TEST(FrameGraph, TerrainScenesWithShaftsAddTheSubtraction) {
  for (const char* scene : {"valley.gltf", "noon.gltf"}) {
    Lists l = frame_of(scene, true);  // the scene's default method: subtract
    EXPECT_EQ(l.passes, (V{"shadow_map", "terrain", "shafts_ray_end", "sky", "shafts_subtract",
                           "shafts_clamp", "output"}))
        << scene;
    EXPECT_EQ(l.images, (V{"gsun_table", "sky_dome_rayleigh", "sky_dome_mie", "hdr", "shadow_map",
                           "depth", "shafts_ray_end", "shaft_stats", "ldr"}))
        << scene;
  }
}

TEST(FrameGraph, CumulusHasTerrainAndItsClouds) {
  Lists l = frame_of("cumulus.gltf", true);
  ASSERT_GE(l.passes.size(), 4u);
  EXPECT_EQ(l.passes[0], "shadow_map");
  EXPECT_EQ(l.passes[1], "terrain");
  EXPECT_EQ(l.passes.back(), "output");
}

}  // namespace
}  // namespace shafts
