// Images the renderer keeps across frames (engine/frame/frame.h, Persistent):
// one renderer drawing a sequence of frames must give each frame exactly what
// a fresh renderer gives it.
#include "engine/frame/renderer.h"
#include "engine/scene/scene.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

using test::GpuTest;

// The epipolar trees' min/max map is made from the shadow map. A new terrain
// whose shadow map has the same key (the same fit: the same bounds and sun)
// must leave it stale too, even when the frame that draws the new shadow map
// has no epipolar trees to redraw it.
TEST_F(GpuTest, ANewTerrainInvalidatesTheImagesMadeFromItsShadowMap) {
  auto valley = std::make_shared<const Scene>(
      load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf"));
  // A quarter turn about the vertical: other shadows, the same (square,
  // centred) bounds, exactly.
  auto turned = std::make_shared<Scene>(*valley);
  for (glm::vec3& p : turned->terrain->mesh.positions) p = {p.z, p.y, -p.x};
  for (glm::vec3& n : turned->terrain->mesh.normals) n = {n.z, n.y, -n.x};
  chunk_terrain(*turned->terrain);
  auto frame = [](std::shared_ptr<const Scene> s, ShaftMethod method) {
    FrameSpec f = spec_from_scene(std::move(s));
    f.width = 64;
    f.height = 36;
    f.shaft_method = method;
    f.epipolar_trees = true;
    return f;
  };
  const FrameSpec trees = frame(turned, ShaftMethod::Epipolar);
  ASSERT_EQ(shadow_map_key(trees), shadow_map_key(frame(valley, ShaftMethod::Epipolar)));
  const std::vector<float> expected = Renderer(validated()).render(trees).hdr.rgba;
  ASSERT_NE(Renderer(validated()).render(frame(valley, ShaftMethod::Epipolar)).hdr.rgba, expected)
      << "the turned terrain must change the frame";

  Renderer r(validated());
  r.render(frame(valley, ShaftMethod::Epipolar));
  r.render(frame(turned, ShaftMethod::None));  // draws the turned terrain's shadow map
  EXPECT_EQ(r.render(trees).hdr.rgba, expected);
}

}  // namespace
}  // namespace shafts
