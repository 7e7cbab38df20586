// The interactive viewer (engine/app/viewer.cpp) and its shader hot reload
// (engine/vk/hot_reload.cpp).
//
// - Viewer.ScriptedRunMatchesRenderOfTheFinalView runs `shafts view` under
//   xvfb-run (a virtual X server: GLFW and a lavapipe swapchain work there)
//   for a few frames of scripted fly-camera input, then renders the final
//   view it printed with `shafts render`: the screenshot, and the window as
//   presented (UI hidden in the last frame), must be the same image.
// - Viewer.MovingFramesAreReducedAndTheStillFrameIsRenderedOnce flies under a
//   1 ms frame budget: the moving frames are rendered at 1/8 of the size,
//   the view then stands still and is rendered once at full resolution and
//   shown again without a render, and that frame equals `render`'s.
// - Viewer.FinalViewCarriesTheEpipolarTrees: the epipolar method's min/max
//   trees, on, are in the final view, and it renders the viewer's frame.
// - Viewer.FinalViewCarriesTheShaftCulling: the subtract methods' cull mask,
//   off, is in the final view, and it renders the viewer's frame.
// - Viewer.FinalViewCarriesTheCommandLinesShadowMapAndGraphOptions: so are
//   the shadow map's size, format overrides and aliasing from its command line.
// - ViewerHotReload.* edit a copy of glsl/ and check that the reloader
//   rebuilds what an edit affects and that the renderer then uses it, and
//   that it compiles every shader variant with its defines as the build did.
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "engine/core/image_io.h"
#include "engine/frame/renderer.h"
#include "engine/vk/hot_reload.h"
#include "engine/vk/pipelines.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

namespace fs = std::filesystem;
using test::GpuTest;
using test::TempDir;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct ProcessResult {
  int code = -1;
  std::string out, err;
};

// Runs `cmd` in a session's runtime directory of its own, as a desktop login
// gives one: without it GLFW 3.4 (Debian 13) probes Wayland first, whose
// library prints "XDG_RUNTIME_DIR is invalid or not set" on the stderr these
// tests require to be empty of anything else.
ProcessResult run(const std::string& cmd, const TempDir& dir, const std::string& tag) {
  fs::path out = dir / (tag + ".stdout"), err = dir / (tag + ".stderr");
  const fs::path runtime = dir / "xdg-runtime";
  fs::create_directories(runtime);
  fs::permissions(runtime, fs::perms::owner_all, fs::perm_options::replace);
  int status = std::system(("XDG_RUNTIME_DIR='" + runtime.string() + "' " + cmd + " >'" +
                            out.string() + "' 2>'" + err.string() + "'")
                               .c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// The start of a process's output, for failure messages.
std::string head(const std::string& s) { return s.size() > 4000 ? s.substr(0, 4000) + "..." : s; }

// Renders `args` (the final view a viewer run printed) with `shafts render`
// and checks that the viewer's screenshot `shot` (.png and .exr) and window
// capture `window` hold the same bytes.
void expect_render_matches(const std::string& scene, const std::string& args, const TempDir& dir,
                           const fs::path& shot, const fs::path& window, uint32_t width,
                           uint32_t height) {
  const fs::path exr = dir / "render.exr", png = dir / "render.png";
  ProcessResult render =
      run("SHAFTS_VALIDATE=1 '" + std::string(SHAFTS_BINARY) + "' render '" + scene + "' " + args +
              " -o " + quoted(exr) + " --png " + quoted(png),
          dir, "render");
  ASSERT_EQ(render.code, 0) << head(render.err);

  ImageRGBA8 a = read_png(shot), b = read_png(png), w = read_png(window);
  ASSERT_EQ(a.width, width);
  ASSERT_EQ(a.height, height);
  ASSERT_EQ(b.width, a.width);
  ASSERT_EQ(b.height, a.height);
  ASSERT_EQ(w.width, a.width);
  ASSERT_EQ(w.height, a.height);
  int max_diff = 0, max_window_diff = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) {
    max_diff = std::max(max_diff, std::abs(int(a.rgba[i]) - int(b.rgba[i])));
    max_window_diff = std::max(max_window_diff, std::abs(int(w.rgba[i]) - int(b.rgba[i])));
  }
  // The same frame on the same device: the same bytes (a blit of RGBA8 into
  // the BGRA8 swapchain changes the order of the channels, not their values).
  EXPECT_EQ(max_diff, 0);
  EXPECT_EQ(max_window_diff, 0);
  ImageRGBA32F ha = read_exr(fs::path(shot).replace_extension(".exr")), hb = read_exr(exr);
  ASSERT_EQ(ha.rgba.size(), hb.rgba.size());
  EXPECT_EQ(ha.rgba, hb.rgba);
}

// The `final view: ` options a viewer run printed.
std::string final_view(const std::string& out) {
  size_t at = out.find("final view: ");
  if (at == std::string::npos) return "";
  return out.substr(at + 12, out.find('\n', at) - at - 12);
}

// Why the viewer cannot run here (no virtual display, no viewer in this
// build), or "".
std::string viewer_unavailable(const TempDir& dir) {
  for (const char* tool : {"xvfb-run", "xauth"})
    if (!ShaderReloader::find_in_path(tool))
      return std::string(tool) +
             " is not installed (Debian: xvfb, xauth); the viewer needs a display";
  if (run("'" + std::string(SHAFTS_BINARY) + "' view --help", dir, "help").code != 0)
    return "this build has no viewer (SHAFTS_VIEWER=OFF)";
  return "";
}

TEST(Viewer, ScriptedRunMatchesRenderOfTheFinalView) {
  TempDir dir;
  if (std::string why = viewer_unavailable(dir); !why.empty()) GTEST_SKIP() << why;

  const std::string scene = std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf";
  const fs::path shot = dir / "view.png", window = dir / "window.png";
  // Forward, a look to the right and up, a strafe, a new sun, and F1 hides
  // the controls for the last frame so the presented image can be compared.
  const std::string script = "w:3; mouse:40,-15; d:2; sun:25,40; key:F1";
  // Settings other than the scene's (valley: subtract, 83 slices, no clouds)
  // for the shafts, the clouds and the pass toggles, which the final view
  // must carry over to render.
  const std::string settings =
      " --method subtract32 --slices 40 --shaft-density constant --cloud-slices 20 "
      "--cloud-ambient 0.5 --terrain-ambient 0.25 --no-surface-shadows";
  ProcessResult view =
      run("SHAFTS_VALIDATE=1 xvfb-run -a -s '-screen 0 320x240x24' '" + std::string(SHAFTS_BINARY) +
              "' view '" + scene + "' --width 160 --height 90 --frames 8 --script '" + script +
              "' --screenshot " + quoted(shot) + " --capture-window " + quoted(window) + settings,
          dir, "view");
  ASSERT_EQ(view.code, 0) << view.out << head(view.err);
  EXPECT_EQ(view.err, "");
  size_t at = view.out.find("final view: ");
  ASSERT_NE(at, std::string::npos) << view.out;
  std::string args = view.out.substr(at + 12, view.out.find('\n', at) - at - 12);
  // The script moved and turned the camera and set the sun.
  EXPECT_EQ(args.find("--camera-position 0,"), std::string::npos) << args;
  EXPECT_NE(args.find("--sun-altitude 25 --sun-azimuth 40"), std::string::npos) << args;
  for (const char* want :
       {"--method subtract32 --slices 40 --shaft-density constant", "--cloud-slices 20",
        "--cloud-ambient 0.5", "--terrain-ambient 0.25", "--no-surface-shadows"})
    EXPECT_NE(args.find(want), std::string::npos) << want << " in " << args;
  // The epipolar trees are off (the default): left out. So is the cull
  // mask's option: subtract32 at full scale culls, the default.
  EXPECT_EQ(args.find("--epipolar-trees"), std::string::npos) << args;
  EXPECT_EQ(args.find("--no-shaft-culling"), std::string::npos) << args;
  ASSERT_TRUE(fs::exists(fs::path(shot).replace_extension(".exr")));

  expect_render_matches(scene, args, dir, shot, window, 160, 90);
}

TEST(Viewer, MovingFramesAreReducedAndTheStillFrameIsRenderedOnce) {
  TempDir dir;
  if (std::string why = viewer_unavailable(dir); !why.empty()) GTEST_SKIP() << why;
  const std::string scene = std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf";
  const fs::path shot = dir / "view.png", window = dir / "window.png";
  // Frame 0 (the first, at full resolution) and frames 1-6 move the camera
  // and the sun; frame 7 is the first still one; F1 hides the controls at
  // frame 8, which changes nothing in the view; frames 8-11 show frame 7
  // again. A budget of 1 ms no frame holds: every moving frame at 1/8.
  const std::string script = "w:3; mouse:40,-15; d:2; sun:25,40; wait:2; key:F1; wait:3";
  ProcessResult view =
      run("SHAFTS_VALIDATE=1 xvfb-run -a -s '-screen 0 320x240x24' '" + std::string(SHAFTS_BINARY) +
              "' view '" + scene + "' --width 160 --height 90 --frames 12 --frame-budget 1 " +
              "--script '" + script + "' --screenshot " + quoted(shot) + " --capture-window " +
              quoted(window),
          dir, "view");
  ASSERT_EQ(view.code, 0) << view.out << head(view.err);
  EXPECT_EQ(view.err, "");
  // The viewer's summary: 6 moving frames, all at 0.125 (20x11), one
  // full-resolution render after the first, and 4 frames shown again.
  EXPECT_NE(view.out.find("; moving 6, scale median 0.125 (min 0.125, max 0.125) (0 changes), "),
            std::string::npos)
      << view.out;
  EXPECT_NE(view.out.find("; still (full resolution) 1, "), std::string::npos) << view.out;
  EXPECT_NE(view.out.find("; shown again without a render 4 (budget 1 ms)"), std::string::npos)
      << view.out;
  std::string args = final_view(view.out);
  ASSERT_FALSE(args.empty()) << view.out;
  EXPECT_NE(args.find("--width 160 --height 90 "), std::string::npos) << args;
  EXPECT_NE(args.find("--sun-altitude 25 --sun-azimuth 40"), std::string::npos) << args;
  expect_render_matches(scene, args, dir, shot, window, 160, 90);
}

// Two frames of valley at 96x54 in the viewer with `options` and the
// controls hidden, validated: `args` gets its final view (empty on failure),
// which must render the frame the viewer showed.
void view_valley_and_render_its_final_view(const TempDir& dir, const std::string& options,
                                           std::string& args) {
  const std::string scene = std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf";
  const fs::path shot = dir / "view.png", window = dir / "window.png";
  ProcessResult view =
      run("SHAFTS_VALIDATE=1 xvfb-run -a -s '-screen 0 320x240x24' '" + std::string(SHAFTS_BINARY) +
              "' view '" + scene + "' --width 96 --height 54 --frames 2 --hide-ui --screenshot " +
              quoted(shot) + " --capture-window " + quoted(window) + options,
          dir, "view");
  ASSERT_EQ(view.code, 0) << view.out << head(view.err);
  EXPECT_EQ(view.err, "");
  args = final_view(view.out);
  ASSERT_FALSE(args.empty()) << view.out;
  expect_render_matches(scene, args, dir, shot, window, 96, 54);
}

// The epipolar method's min/max trees (the panel's "min/max trees", on from
// the command line here) are carried over to the final view, which renders
// the same frame.
TEST(Viewer, FinalViewCarriesTheEpipolarTrees) {
  TempDir dir;
  if (std::string why = viewer_unavailable(dir); !why.empty()) GTEST_SKIP() << why;
  std::string args;
  view_valley_and_render_its_final_view(
      dir, " --method epipolar --epipolar-samples 64 --epipolar-trees on", args);
  EXPECT_NE(args.find(" --method epipolar "), std::string::npos) << args;
  EXPECT_NE(args.find(" --epipolar-samples 64 --epipolar-trees on "), std::string::npos) << args;
}

// The subtract methods' cull mask off (the panel's "cull lit slice
// fragments", off from the command line here) is carried over to the final
// view, which renders the same frame; on, it is left out
// (Viewer.ScriptedRunMatchesRenderOfTheFinalView).
TEST(Viewer, FinalViewCarriesTheShaftCulling) {
  TempDir dir;
  if (std::string why = viewer_unavailable(dir); !why.empty()) GTEST_SKIP() << why;
  std::string args;
  view_valley_and_render_its_final_view(dir, " --method subtract --no-shaft-culling", args);
  EXPECT_NE(args.find(" --method subtract "), std::string::npos) << args;
  EXPECT_NE(args.find(" --no-shaft-culling"), std::string::npos) << args;
}

// The frame options no control changes (the shadow map's size, the graph's
// format overrides and aliasing) are carried over from the viewer's command
// line to the final view, which renders the same frame: at the default
// 2048^2 the shadows differ from this 256^2 map's.
TEST(Viewer, FinalViewCarriesTheCommandLinesShadowMapAndGraphOptions) {
  TempDir dir;
  if (std::string why = viewer_unavailable(dir); !why.empty()) GTEST_SKIP() << why;
  const std::string options =
      " --shadow-map-size 256 --image-format shafts_shielded=R32G32B32A32_SFLOAT --aliasing off";
  std::string args;
  view_valley_and_render_its_final_view(dir, options, args);
  EXPECT_NE(args.find(options), std::string::npos) << args;
}

// A copy of glsl/ to edit, with SHAFTS_SHADER_DIR pointing at the reloader's
// output for the test's duration.
class ViewerHotReload : public GpuTest {
 protected:
  void SetUp() override {
    GpuTest::SetUp();
    std::optional<fs::path> compiler = ShaderReloader::find_in_path("glslangValidator");
    if (!compiler) GTEST_SKIP() << "glslangValidator is not in PATH";
    fs::copy(fs::path(SHAFTS_SOURCE_DIR) / "glsl", src_);
    if (const char* old = std::getenv("SHAFTS_SHADER_DIR")) old_env_ = old;
    setenv("SHAFTS_SHADER_DIR", out_.c_str(), 1);
    reloader_.emplace(src_, out_, *compiler);
  }
  void TearDown() override {
    if (old_env_)
      setenv("SHAFTS_SHADER_DIR", old_env_->c_str(), 1);
    else
      unsetenv("SHAFTS_SHADER_DIR");
    GpuTest::TearDown();
  }
  // Rewrites `name` and moves its mtime on (file times can be coarser than
  // the time between two writes).
  void edit(const std::string& name, const std::string& text) {
    fs::path p = src_ / name;
    fs::file_time_type before = fs::last_write_time(p);
    std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
    fs::last_write_time(p, before + std::chrono::seconds(1));
  }
  static FrameSpec sky(uint32_t w, uint32_t h) {
    FrameSpec s;
    s.width = w;
    s.height = h;
    s.camera.position = {0, 1.7, 0};
    s.sun_direction = sun_direction(0.3, 0.2);
    return s;
  }
  static bool all_red(const ImageRGBA8& img) {
    for (size_t i = 0; i < img.rgba.size(); i += 4)
      if (img.rgba[i] != 255 || img.rgba[i + 1] != 0 || img.rgba[i + 2] != 0) return false;
    return true;
  }

  TempDir dir_;
  fs::path src_ = dir_ / "glsl", out_ = dir_ / "spv";
  std::optional<std::string> old_env_;
  std::optional<ShaderReloader> reloader_;
};

TEST_F(ViewerHotReload, EditsAreRebuiltUsedAndRevertedAndErrorsKeepTheOldCode) {
  Renderer r(validated());
  const FrameSpec spec = sky(24, 12);
  const ImageRGBA8 baseline = r.render(spec).ldr;
  ASSERT_FALSE(all_red(baseline));
  EXPECT_FALSE(reloader_->poll().changed) << "nothing edited yet";

  // The output pass writes red instead of the tonemapped sky.
  std::string output = slurp(src_ / "output.comp");
  size_t store = output.find("imageStore(ldr, p,");
  ASSERT_NE(store, std::string::npos) << "glsl/output.comp changed; update this test";
  std::string red = output;
  red.insert(store, "imageStore(ldr, p, vec4(1.0, 0.0, 0.0, 1.0));\n  if (false) ");
  edit("output.comp", red);
  ShaderReloadResult res = reloader_->poll();
  EXPECT_TRUE(res.changed);
  ASSERT_TRUE(res.ok) << res.log;
  EXPECT_EQ(res.compiled, std::vector<std::string>{"output.comp"});
  EXPECT_TRUE(fs::exists(out_ / "output.comp.spv"));
  r.reload_shaders();
  EXPECT_TRUE(all_red(r.render(spec).ldr));

  // Undo: the file it installed is gone, so the embedded code is back.
  reloader_->revert_last();
  EXPECT_FALSE(fs::exists(out_ / "output.comp.spv"));
  r.reload_shaders();
  EXPECT_EQ(r.render(spec).ldr.rgba, baseline.rgba);

  // An include: every stage file that includes tonemap.glsl is rebuilt.
  edit("tonemap.glsl", slurp(src_ / "tonemap.glsl") + "\n// edited\n");
  res = reloader_->poll();
  ASSERT_TRUE(res.ok) << res.log;
  EXPECT_NE(std::find(res.compiled.begin(), res.compiled.end(), "output.comp"), res.compiled.end());
  EXPECT_EQ(std::find(res.compiled.begin(), res.compiled.end(), "gsun.comp"), res.compiled.end())
      << "gsun.comp does not include tonemap.glsl";
  r.reload_shaders();
  EXPECT_TRUE(all_red(r.render(spec).ldr));

  // A compile error installs nothing: the last good SPIR-V stays in use.
  std::string good_spv = slurp(out_ / "output.comp.spv");
  edit("output.comp", red + "\nthis is not GLSL\n");
  res = reloader_->poll();
  EXPECT_TRUE(res.changed);
  EXPECT_FALSE(res.ok);
  EXPECT_NE(res.log.find("output.comp"), std::string::npos) << res.log;
  EXPECT_NE(res.log.find("ERROR"), std::string::npos) << res.log;
  EXPECT_EQ(slurp(out_ / "output.comp.spv"), good_spv);
  EXPECT_FALSE(fs::exists(out_ / "output.comp.spv.new"));
  r.reload_shaders();
  EXPECT_TRUE(all_red(r.render(spec).ldr));
}

// Each shader is rebuilt from its stage file with its own defines
// (cmake/shader_variants.cmake): the SPIR-V is the build's, word for word,
// and an edit of a stage file rebuilds each variant made from it.
TEST_F(ViewerHotReload, RebuildsEveryVariantWithItsDefinesAsTheBuildDid) {
  ShaderReloadResult res = reloader_->rebuild_all();
  ASSERT_TRUE(res.ok) << res.log;
  const std::vector<EmbeddedShader> shaders = embedded_shaders();
  EXPECT_EQ(res.compiled.size(), shaders.size());
  for (const EmbeddedShader& s : shaders) {
    const std::string spv = slurp(out_ / (std::string(s.name) + ".spv"));
    ASSERT_EQ(spv.size(), s.words * sizeof(uint32_t)) << s.name;
    EXPECT_EQ(std::memcmp(spv.data(), s.code, spv.size()), 0) << s.name;
  }

  edit("terrain.frag", slurp(src_ / "terrain.frag") + "\n// edited\n");
  res = reloader_->poll();
  ASSERT_TRUE(res.ok) << res.log;
  EXPECT_EQ(res.compiled, (std::vector<std::string>{"terrain.frag", "terrain_clouds.frag"}));
}

}  // namespace
}  // namespace shafts
