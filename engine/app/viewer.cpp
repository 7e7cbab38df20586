// The viewer's loop: each frame takes the window's and the script's input,
// moves the fly camera, draws the panel and then renders the frame (moving
// or still) or shows the last one again (idle). The parts it runs are in
// files of their own (viewer.h lists them).
#include "engine/app/viewer.h"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <vector>

#include "engine/app/render_scale.h"
#include "engine/app/viewer_camera.h"
#include "engine/app/viewer_panel.h"
#include "engine/app/viewer_present.h"
#include "engine/app/viewer_reload.h"
#include "engine/app/viewer_report.h"
#include "engine/app/viewer_script.h"
#include "engine/frame/renderer.h"
#include "engine/scene/scene.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace shafts {
namespace fs = std::filesystem;
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kScriptDt = 1.0 / 30.0;  // seconds per frame in scripted runs

// What a frame does (engine/app/README.md, "The viewer"): renders at the controller's reduced
// scale while the view changes (moving), once at full resolution when it
// stops (still), or shows the last frame again without a render (idle).
enum class FrameKind { Moving, Still, Idle };

struct Viewer {
  Viewer(FrameSpec spec, DeviceOptions device, const ViewerOptions& options);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;
  int run();

  void open();
  void on_key(const std::string& key);
  FlyInput poll_input();
  void take_input(uint32_t frame, double dt);
  FrameSpec frame_spec();
  void build_ui();
  FrameKind frame_kind(const FrameSpec& full, bool final_frame, bool screenshot) const;
  void show_again(bool capture, bool screenshot, bool final_frame);
  void render_frame(uint32_t frame, FrameKind kind, const FrameSpec& full, bool capture,
                    bool screenshot, bool final_frame);
  void save_screenshot_of(const RenderResult& r, bool final_frame);

  FrameSpec base_;  // the frame as the command line made it (scene, overrides)
  DeviceOptions device_options_;
  ViewerOptions options_;
  ViewSettings settings_;
  FlyCamera fly_;
  Camera camera_;
  std::map<int, std::shared_ptr<const Scene>> scene_variants_;  // by terrain | clouds << 1
  std::vector<ScriptFrame> script_;
  bool scripted_ = false;

  HotReload reload_;
  WindowPresenter presenter_;
  std::unique_ptr<Renderer> renderer_;

  // Moving and still frames (engine/app/README.md, "The viewer"). shown_spec_: the frame on
  // screen at full resolution (none before the first); shown_full_: it was
  // rendered at full resolution; still_result_: its readback, when it was a
  // still frame's (screenshots while still need no render).
  RenderScaleController scale_control_;
  double budget_ms_ = 100;  // the panel's slider (kept while "reduce while moving" is off)
  std::optional<FrameSpec> shown_spec_;
  bool shown_full_ = false, redraw_ = false;
  std::optional<RenderResult> still_result_;
  ShownFrame shown_;
  int quiet_frames_ = 0;  // idle frames since the last render or input

  bool screenshot_requested_ = false;
  int screenshot_counter_ = 0;
  std::string status_;  // last message for the UI (screenshot saved, ...)
  double mouse_x_ = 0, mouse_y_ = 0;
  bool mouse_valid_ = false;
  double scroll_ = 0;

  FrameTimes times_;
  bool timestamps_ = true;  // the last rendered frame had per-pass GPU times
};

Viewer::Viewer(FrameSpec spec, DeviceOptions device, const ViewerOptions& options)
    : base_(std::move(spec)), device_options_(std::move(device)), options_(options) {
  script_ = parse_view_script(options_.script);
  scripted_ = options_.frames > 0 || !script_.empty();
  // The viewer's own copies of the settings the controls change. Angles go
  // through degrees the way `shafts render` parses them, so the printed final
  // view renders bit for bit the same frame.
  SunAngles sun = sun_angles(base_.sun_direction);
  settings_.sun_altitude_deg = sun.altitude / kDeg;
  settings_.sun_azimuth_deg = sun.azimuth / kDeg;
  settings_.fov_deg = base_.camera.yfov / kDeg;
  settings_.terrain = options_.terrain;
  settings_.clouds = options_.clouds;
  settings_.speed = options_.speed > 0 ? options_.speed : default_fly_speed(base_);
  camera_ = base_.camera;
  fly_ = FlyCamera::from(camera_);
  scale_control_.set_budget_ms(options_.frame_budget_ms);
  if (options_.frame_budget_ms > 0) budget_ms_ = options_.frame_budget_ms;
  if (base_.scene) scene_variants_[3] = base_.scene;
  start_hot_reload(reload_, options_.glsl_dir, scripted_);  // before the renderer loads shaders
  open();
}

Viewer::~Viewer() { close_window(presenter_, renderer_); }

void Viewer::open() {
  int w = int(base_.width), h = int(base_.height);  // the window; frames are w x h x scale
  std::string title = "shafts" + (base_.scene ? " - " + base_.scene->name : std::string());
  open_window(presenter_, title, w, h, device_options_);
  glfwSetWindowUserPointer(presenter_.window, this);
  // Installed before Dear ImGui's, which calls them after its own.
  glfwSetKeyCallback(presenter_.window, [](GLFWwindow* win, int key, int, int action, int) {
    auto* self = static_cast<Viewer*>(glfwGetWindowUserPointer(win));
    if (action != GLFW_PRESS || ImGui::GetIO().WantCaptureKeyboard) return;
    if (key == GLFW_KEY_F1) self->on_key("F1");
    if (key == GLFW_KEY_F12 || key == GLFW_KEY_P) self->on_key("F12");
    if (key == GLFW_KEY_F5) self->on_key("F5");
    if (key == GLFW_KEY_ESCAPE) self->on_key("Escape");
  });
  glfwSetScrollCallback(presenter_.window, [](GLFWwindow* win, double, double dy) {
    auto* self = static_cast<Viewer*>(glfwGetWindowUserPointer(win));
    if (!ImGui::GetIO().WantCaptureMouse) self->scroll_ += dy;
  });
  presenter_.vsync = options_.vsync && !scripted_;
  renderer_ = open_renderer(presenter_, device_options_);
  start_ui(presenter_, renderer_->device());
}

void Viewer::on_key(const std::string& key) {
  if (key == "F1") {
    options_.show_ui = !options_.show_ui;
  } else if (key == "F12") {
    screenshot_requested_ = true;
  } else if (key == "F5") {
    if (rebuild_shaders(reload_, *renderer_)) redraw_ = true;
  } else if (key == "Escape") {
    glfwSetWindowShouldClose(presenter_.window, GLFW_TRUE);
  } else {
    throw std::invalid_argument("view: --script: unknown key '" + key + "' (F1, F5, F12, Escape)");
  }
}

FlyInput Viewer::poll_input() {
  FlyInput in;
  GLFWwindow* window = presenter_.window;
  const ImGuiIO& io = ImGui::GetIO();
  double x = 0, y = 0;
  glfwGetCursorPos(window, &x, &y);
  bool look =
      glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
      (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS && !io.WantCaptureMouse);
  if (look && mouse_valid_) {
    in.look_dx = x - mouse_x_;
    in.look_dy = y - mouse_y_;
  }
  mouse_x_ = x;
  mouse_y_ = y;
  mouse_valid_ = true;
  if (!io.WantCaptureKeyboard) {
    auto down = [&](int k) { return glfwGetKey(window, k) == GLFW_PRESS; };
    in.forward = down(GLFW_KEY_W) || down(GLFW_KEY_UP);
    in.back = down(GLFW_KEY_S) || down(GLFW_KEY_DOWN);
    in.left = down(GLFW_KEY_A) || down(GLFW_KEY_LEFT);
    in.right = down(GLFW_KEY_D) || down(GLFW_KEY_RIGHT);
    in.down = down(GLFW_KEY_Q) || down(GLFW_KEY_PAGE_DOWN);
    in.up = down(GLFW_KEY_E) || down(GLFW_KEY_PAGE_UP);
    in.fast = down(GLFW_KEY_LEFT_SHIFT) || down(GLFW_KEY_RIGHT_SHIFT);
    in.slow = down(GLFW_KEY_LEFT_CONTROL) || down(GLFW_KEY_RIGHT_CONTROL);
  }
  return in;
}

// The window's input, then the script's for this frame on top; the fly
// camera moves by them for `dt` seconds.
void Viewer::take_input(uint32_t frame, double dt) {
  FlyInput in = poll_input();
  if (frame < script_.size()) {
    const ScriptFrame& f = script_[frame];
    add_script_input(f, in);
    if (f.set_sun) {
      settings_.sun_altitude_deg = f.sun_altitude_deg;
      settings_.sun_azimuth_deg = f.sun_azimuth_deg;
    }
    for (const std::string& k : f.pressed) on_key(k);
  }
  if (scroll_ != 0) {
    settings_.speed = std::clamp(settings_.speed * std::pow(1.25, scroll_), 0.1, 10000.0);
    scroll_ = 0;
  }
  fly(in, settings_.speed, dt, fly_, camera_);
}

FrameSpec Viewer::frame_spec() {
  FrameSpec s = base_;
  int variant = (settings_.terrain ? 1 : 0) | (settings_.clouds ? 2 : 0);
  if (base_.scene) {
    auto& v = scene_variants_[variant];
    if (!v) {
      auto copy = std::make_shared<Scene>(*base_.scene);
      if (!settings_.terrain) copy->terrain.reset();
      if (!settings_.clouds) copy->clouds.reset();
      v = std::move(copy);
    }
    s.scene = v;
  }
  s.camera = camera_;
  s.camera.yfov = settings_.fov_deg * kDeg;
  s.sun_direction =
      sun_direction(settings_.sun_altitude_deg * kDeg, settings_.sun_azimuth_deg * kDeg);
  const VkExtent2D window = presenter_.swapchain.extent;
  s.width = std::max(1u, uint32_t(std::lround(window.width * options_.scale)));
  s.height = std::max(1u, uint32_t(std::lround(window.height * options_.scale)));
  return s;
}

void Viewer::build_ui() {
  begin_ui_frame();
  if (options_.show_ui) {
    const FrameSpec s = frame_spec();
    PanelView view;
    view.scene = base_.scene ? base_.scene->name : "sky";
    view.width = s.width;
    view.height = s.height;
    view.times = &times_;
    view.timestamps = timestamps_;
    view.shown = shown_;
    view.camera_position = camera_.position;
    view.reload = &reload_;
    view.status = &status_;
    PanelEdits edits;
    edits.settings = &settings_;
    edits.frame = &base_;
    edits.scale_control = &scale_control_;
    edits.budget_ms = &budget_ms_;
    edits.screenshot_requested = &screenshot_requested_;
    if (reload_.reloader) edits.rebuild_shaders = [this] { on_key("F5"); };
    draw_panel(view, edits);
  }
  ImGui::Render();
}

// A changed view renders at the controller's scale (moving), unless it is
// the first frame, the last of a scripted run (the one the final view, the
// screenshot and the window capture describe) or a screenshot's
// (screenshots are at full resolution); an unchanged view shown at a
// reduced scale renders once at full resolution (still); an unchanged
// full-resolution view is shown again without a render (idle).
FrameKind Viewer::frame_kind(const FrameSpec& full, bool final_frame, bool screenshot) const {
  bool changed = !shown_spec_ || full != *shown_spec_ || redraw_;
  if (changed && shown_spec_ && !final_frame && !screenshot) return FrameKind::Moving;
  if (changed || !shown_full_ || (screenshot && !still_result_)) return FrameKind::Still;
  return FrameKind::Idle;
}

void Viewer::save_screenshot_of(const RenderResult& r, bool final_frame) {
  fs::path png = options_.screenshot;
  if (!final_frame || png.empty()) png = next_screenshot_path(screenshot_counter_);
  status_ = save_screenshot(png, r);
  screenshot_requested_ = false;
}

void Viewer::show_again(bool capture, bool screenshot, bool final_frame) {
  ++times_.idle_frames;
  bool shown = present_kept(presenter_, renderer_->device(), capture);
  if (capture && !shown)
    throw std::runtime_error("view: --capture-window: the window changed in the last frame");
  if (screenshot) save_screenshot_of(*still_result_, final_frame);
  if (capture) save_capture(presenter_, options_.capture_window);
  // Nothing to draw until something happens: wait for input (the hot
  // reload's poll interval at most) instead of showing the same frame at
  // the display's rate, which on lavapipe takes CPU time from the next
  // render. Not in the two frames after a render or an input: Dear ImGui
  // takes a click's press and release in frames of their own.
  if (!scripted_ && ++quiet_frames_ > 2) {
    auto before = std::chrono::steady_clock::now();
    glfwWaitEventsTimeout(kReloadPollSeconds);
    double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count();
    if (waited < 0.9 * kReloadPollSeconds) quiet_frames_ = 0;  // woken by input
  }
}

void Viewer::render_frame(uint32_t frame, FrameKind kind, const FrameSpec& full, bool capture,
                          bool screenshot, bool final_frame) {
  Device& d = renderer_->device();
  FrameSpec spec = full;
  if (kind == FrameKind::Moving) {
    ScaledSize size = scaled_size(full.width, full.height, scale_control_.scale());
    spec.width = size.width;
    spec.height = size.height;
  }
  quiet_frames_ = 0;
  ensure_kept(presenter_, d, full.width, full.height);
  // The image is acquired while the frame is recorded, after the renderer's
  // own setup (scene uploads wait for the device to be idle, which the
  // 1.3.239 validation layer does not survive with an acquire pending).
  Swapchain& swapchain = presenter_.swapchain;
  uint32_t index = 0;
  bool acquired = false;
  FrameHook hook;
  hook.record = [&](VkCommandBuffer cmd, const Image&, const Image& ldr, GpuTimer* timer) {
    copy_to_kept(presenter_, cmd, ldr);
    if (acquire_image(d, swapchain, &index) == AcquireResult::OutOfDate) {
      hook.wait = hook.signal = VK_NULL_HANDLE;  // render it, show nothing
      return;
    }
    acquired = true;
    hook.signal = swapchain.rendered[index];
    record_present(presenter_, d, cmd, timer, index, capture);
  };
  hook.wait = swapchain.acquired;
  hook.wait_stages = VK_PIPELINE_STAGE_2_BLIT_BIT;
  // A still frame is read back so that a screenshot taken while the view
  // stays still needs no render (800x450: the readback's few ms against a
  // render of seconds on lavapipe).
  hook.readback = kind == FrameKind::Still;
  auto render_start = std::chrono::steady_clock::now();
  RenderResult result = renderer_->render(spec, {}, &hook);
  // The frame's time as the controller sees it: the whole render call. It
  // is ~30 ms above RenderResult::wall_ms for cumulus even at 1/8 (the GPU
  // timer's readout and the graph's text after the wait) and, in still
  // frames, includes the readback (800x450: 30-80 ms of 1.9-4.6 s, measured
  // on the shared machine), which makes the full-resolution point of the
  // line slightly high: a slightly lower moving scale, never a higher one.
  const double render_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - render_start)
          .count();
  if (!acquired || !present_image(d, swapchain, index)) presenter_.swapchain_stale = true;
  if (capture && !acquired)
    throw std::runtime_error("view: --capture-window: the window changed in the last frame");

  // The controller learns from every frame after the first, which also
  // makes the pipelines and the persistent tables and only seeds it.
  const bool first = !shown_spec_;
  double fraction = double(spec.width) * spec.height / (double(full.width) * full.height);
  if (first)
    scale_control_.seed(render_ms);
  else
    scale_control_.observe(fraction, render_ms);
  shown_spec_ = full;
  redraw_ = false;
  shown_full_ = spec.width == full.width && spec.height == full.height;
  shown_ = {double(spec.width) / full.width, spec.width, spec.height, kind == FrameKind::Moving};
  add_rendered_frame(times_, result, frame,
                     kind == FrameKind::Moving ? RenderedKind::Moving : RenderedKind::Still, first,
                     shown_full_, render_ms, shown_.scale);
  timestamps_ = !result.pass_ms.empty();

  if (screenshot) save_screenshot_of(result, final_frame);
  if (capture) save_capture(presenter_, options_.capture_window);
  if (kind == FrameKind::Still)
    still_result_ = std::move(result);
  else
    still_result_.reset();
}

int Viewer::run() {
  Device& d = renderer_->device();
  if (presenter_.swapchain.srgb_fallback)
    std::cerr << "view: the window offers no UNORM format; colours are encoded twice\n";
  auto previous = std::chrono::steady_clock::now();
  std::optional<FrameSpec> last_spec;
  for (uint32_t frame = 0; options_.frames == 0 || frame < options_.frames; ++frame) {
    if (glfwWindowShouldClose(presenter_.window)) break;
    glfwPollEvents();
    fit_swapchain(presenter_, d);

    auto now = std::chrono::steady_clock::now();
    double real_dt = std::chrono::duration<double>(now - previous).count();
    previous = now;
    add_frame_interval(times_, frame, real_dt);
    take_input(frame, scripted_ ? kScriptDt : std::min(real_dt, 0.1));

    if (poll_hot_reload(reload_, *renderer_, [this] { return frame_spec(); })) redraw_ = true;
    build_ui();
    const FrameSpec full = frame_spec();

    bool final_frame = options_.frames > 0 && frame + 1 == options_.frames;
    bool capture = final_frame && !options_.capture_window.empty();
    bool screenshot = screenshot_requested_ || (final_frame && !options_.screenshot.empty());
    FrameKind kind = frame_kind(full, final_frame, screenshot);
    if (capture) ensure_capture(presenter_, d);
    if (kind == FrameKind::Idle) {
      show_again(capture, screenshot, final_frame);
      continue;
    }
    render_frame(frame, kind, full, capture, screenshot, final_frame);
    last_spec = full;
  }
  vkDeviceWaitIdle(d.device);
  if (last_spec)
    std::cout << "final view: " << final_view_text(*last_spec, base_, device_options_.selector)
              << std::endl;
  print_frame_times(times_, scale_control_.budget_ms());
  return 0;
}

}  // namespace

int run_viewer(FrameSpec spec, DeviceOptions device, const ViewerOptions& options) {
  if (!(options.scale > 0 && options.scale <= 4))
    throw std::invalid_argument("view: --scale must be in (0, 4]");
  Viewer viewer(std::move(spec), std::move(device), options);
  return viewer.run();
}

}  // namespace shafts
