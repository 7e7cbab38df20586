#include "engine/app/viewer.h"

#include <imgui.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "engine/app/render_scale.h"
#include "engine/app/settings.h"
#include "engine/app/source_tree.h"
#include "engine/core/image_io.h"
#include "engine/frame/renderer.h"
#include "engine/vk/barrier.h"
#include "engine/vk/hot_reload.h"
#include "engine/vk/pipelines.h"
#include "engine/vk/resources.h"
#include "engine/vk/swapchain.h"
#include "engine/vk/vk_check.h"
#include "passes/shafts_cull.h"

// GLFW after Vulkan's header, so that it declares glfwCreateWindowSurface.
#define GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

namespace shafts {
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kScriptDt = 1.0 / 30.0;  // seconds per frame in scripted runs
constexpr double kMouseRadiansPerPixel = 0.1 * kDeg;
constexpr double kReloadPollSeconds = 0.25;

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\n"), b = s.find_last_not_of(" \t\n");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

double number(const std::string& step, const std::string& text) {
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    throw std::invalid_argument("--script: step '" + step + "': '" + text + "' is not a number");
  return v;
}

std::pair<double, double> two_numbers(const std::string& step, const std::string& text) {
  size_t comma = text.find(',');
  if (comma == std::string::npos)
    throw std::invalid_argument("--script: step '" + step + "': expected two numbers A,B");
  return {number(step, trim(text.substr(0, comma))), number(step, trim(text.substr(comma + 1)))};
}

}  // namespace

std::vector<ScriptFrame> parse_view_script(const std::string& script) {
  static const std::vector<std::string> kHoldable = {"w", "a", "s", "d", "q", "e", "shift", "ctrl"};
  std::vector<ScriptFrame> frames;
  ScriptFrame pending;  // sun: and key: wait here for the next frame
  bool has_pending = false;
  auto emit = [&](ScriptFrame f) {
    if (has_pending) {
      f.set_sun = pending.set_sun;
      f.sun_altitude_deg = pending.sun_altitude_deg;
      f.sun_azimuth_deg = pending.sun_azimuth_deg;
      f.pressed = pending.pressed;
      pending = ScriptFrame{};
      has_pending = false;
    }
    frames.push_back(std::move(f));
  };
  std::stringstream in(script);
  std::string step;
  while (std::getline(in, step, ';')) {
    step = trim(step);
    if (step.empty()) continue;
    size_t colon = step.find(':');
    if (colon == std::string::npos)
      throw std::invalid_argument("--script: step '" + step + "' has no ':'");
    std::string what = trim(step.substr(0, colon)), arg = trim(step.substr(colon + 1));
    if (what == "mouse") {
      ScriptFrame f;
      std::tie(f.mouse_dx, f.mouse_dy) = two_numbers(step, arg);
      emit(f);
    } else if (what == "sun") {
      std::tie(pending.sun_altitude_deg, pending.sun_azimuth_deg) = two_numbers(step, arg);
      pending.set_sun = has_pending = true;
    } else if (what == "key") {
      if (arg.empty()) throw std::invalid_argument("--script: step '" + step + "': no key");
      pending.pressed.push_back(arg);
      has_pending = true;
    } else {
      double n = number(step, arg);
      if (n < 0 || n > 100000 || n != std::floor(n))
        throw std::invalid_argument("--script: step '" + step + "': bad frame count");
      ScriptFrame f;
      if (what != "wait") {
        std::stringstream keys(what);
        std::string k;
        while (std::getline(keys, k, '+')) {
          k = trim(k);
          if (std::find(kHoldable.begin(), kHoldable.end(), k) == kHoldable.end())
            throw std::invalid_argument("--script: step '" + step + "': unknown key '" + k +
                                        "' (w a s d q e shift ctrl, or wait, mouse, sun, key)");
          f.held.push_back(k);
        }
      }
      for (int i = 0; i < int(n); ++i) emit(f);
    }
  }
  if (has_pending) emit(ScriptFrame{});
  return frames;
}

FlyCamera FlyCamera::from(const Camera& c) {
  FlyCamera f;
  f.yaw = std::atan2(c.forward.x, -c.forward.z);
  f.pitch = std::asin(std::clamp(c.forward.y, -1.0, 1.0));
  return f;
}

void FlyCamera::apply(Camera& c) const {
  double cp = std::cos(pitch);
  c.forward = {cp * std::sin(yaw), std::sin(pitch), -cp * std::cos(yaw)};
  glm::dvec3 world_up(0, 1, 0);
  c.up = glm::normalize(world_up - glm::dot(world_up, c.forward) * c.forward);
}

namespace {

// What the controls set that is not a FrameSpec field (the others edit the
// viewer's frame itself): the sun's angles and the field of view in degrees,
// as the sliders hold them, the pass toggles (a scene variant) and the fly
// speed.
struct Settings {
  double sun_altitude_deg = 30, sun_azimuth_deg = 0;
  double fov_deg = 60;
  bool terrain = true, clouds = true;
  double speed = 50;  // m/s
};

// The held keys and mouse motion of one frame, from GLFW or the script.
struct FrameInput {
  bool forward = false, back = false, left = false, right = false, down = false, up = false;
  bool fast = false, slow = false;
  double look_dx = 0, look_dy = 0;
};

struct PassStat {
  double last = 0, avg = 0;  // avg: running, for the panel
  double sum = 0;  // over the full-resolution frames after the first, for the exit summary
  int count = 0;
  double moving_sum = 0;  // over the moving (reduced) frames
  int moving_count = 0;
  bool seen = false;
};

void check_imgui_vk(VkResult r) {
  if (r != VK_SUCCESS) vk_fail(r, "Dear ImGui Vulkan backend", __FILE__, __LINE__);
}

// "median M (min A, max B)" of a non-empty list, with `digits` decimals.
std::string spread_text(std::vector<double> v, int digits) {
  std::sort(v.begin(), v.end());
  double median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << "median " << median << " (min " << v.front()
    << ", max " << v.back() << ")";
  return o.str();
}

// A folder of its own under the temporary directory, removed at exit.
fs::path make_temp_dir() {
  std::random_device rd;
  fs::path p = fs::temp_directory_path() /
               ("shafts-shaders-" + std::to_string(getpid()) + "-" + std::to_string(rd()));
  fs::create_directories(p);
  return p;
}

// glsl/ in the working directory, else in the installed data or the source
// tree (engine/app/source_tree.h).
std::optional<fs::path> find_glsl_dir() {
  if (auto header = find_data_file("glsl/shared_types.h")) return header->parent_path();
  return std::nullopt;
}

double default_speed(const FrameSpec& spec) {
  if (!spec.has_terrain()) return 50;
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const glm::vec3& p : spec.scene->terrain->mesh.positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  return std::clamp(glm::length(hi - lo) / 20.0, 1.0, 10000.0);
}

// The shaft methods' labels in the UI. fp16 / fp32: Subtract accumulates the
// shielded sum in RGBA16F, Subtract32 in fp32, SubtractInPlace blends every
// slice straight into the RGBA16F buffer; the others are the paper's
// baseline and the reference.
const char* shaft_method_label(ShaftMethod m) {
  switch (m) {
    case ShaftMethod::Subtract:
      return "subtract (paper, fp16)";
    case ShaftMethod::Subtract32:
      return "subtract (fp32)";
    case ShaftMethod::SubtractInPlace:
      return "subtract in place (fp16 blending)";
    case ShaftMethod::FullVolume:
      return "full volume (Dobashi 2002)";
    case ShaftMethod::RayMarch:
      return "ray march (reference)";
    case ShaftMethod::Froxel:
      return "froxels (volumetric fog)";
    case ShaftMethod::Epipolar:
      return "epipolar sampling";
    case ShaftMethod::None:
      break;
  }
  return "none";
}

// Shaft settings (FrameSpec::shaft_method, shaft_slices, shaft_density;
// passes/shafts.h).
void shaft_controls(FrameSpec& s) {
  if (ImGui::BeginCombo("shaft method", shaft_method_label(s.shaft_method))) {
    for (ShaftMethod m : kShaftMethods)
      if (ImGui::Selectable(shaft_method_label(m), m == s.shaft_method)) s.shaft_method = m;
    ImGui::EndCombo();
  }
  // A reduced shaft scale (--shaft-scale) is for the subtract methods only
  // (shaft_scale_problem): another method chosen here renders at full scale.
  if (s.shaft_method != ShaftMethod::Subtract && s.shaft_method != ShaftMethod::Subtract32)
    s.shaft_scale = 1.0;
  bool fp32 = s.shaft_method == ShaftMethod::Subtract32;
  if ((s.shaft_method == ShaftMethod::Subtract || s.shaft_method == ShaftMethod::Subtract32) &&
      ImGui::Checkbox("fp32 accumulation", &fp32))
    s.shaft_method = fp32 ? ShaftMethod::Subtract32 : ShaftMethod::Subtract;
  int slices = int(s.shaft_slices);
  if (ImGui::SliderInt("shaft slices", &slices, 1, 512))
    s.shaft_slices = uint32_t(std::max(slices, 1));
  // The froxel grid's depth (--froxel-depth).
  int froxel_depth = int(s.froxel_depth);
  if (s.shaft_method == ShaftMethod::Froxel &&
      ImGui::SliderInt("froxel depth", &froxel_depth, 1, int(kMaxFroxelDepth)))
    s.froxel_depth = uint32_t(std::clamp(froxel_depth, 1, int(kMaxFroxelDepth)));
  // The epipolar method's samples along a line (--epipolar-samples).
  int epipolar_samples = int(s.epipolar_samples);
  if (s.shaft_method == ShaftMethod::Epipolar &&
      ImGui::SliderInt("epipolar samples", &epipolar_samples, 2, int(kMaxEpipolarSamples)))
    s.epipolar_samples = uint32_t(std::clamp(epipolar_samples, 2, int(kMaxEpipolarSamples)));
  // Its marches classified by min/max trees of the shadow map
  // (--epipolar-trees): the same image at another cost, which the pass
  // timings below show.
  if (s.shaft_method == ShaftMethod::Epipolar) ImGui::Checkbox("min/max trees", &s.epipolar_trees);
  // I_v of the slice methods (README: I_v's density): the paper's constant
  // density, or beyond the paper each sample's own.
  bool local = s.shaft_density == ShaftDensity::Local;
  if (ImGui::Checkbox("I_v at the local density", &local))
    s.shaft_density = local ? ShaftDensity::Local : ShaftDensity::Constant;
  // Interleaved slab offsets and the shafts' blur (--slice-offsets).
  bool interleaved = s.slice_offsets == SliceOffsets::Interleaved;
  if ((s.shaft_method == ShaftMethod::Subtract || s.shaft_method == ShaftMethod::Subtract32) &&
      ImGui::Checkbox("interleaved slices", &interleaved))
    s.slice_offsets = interleaved ? SliceOffsets::Interleaved : SliceOffsets::Midpoint;
  // The subtract methods' cull mask (--no-shaft-culling turns it off): the
  // same image at another cost, which the pass timings below show. Offered
  // only where the mask would be used (shafts_cull_applies: a subtract
  // method at full shaft scale, with an occluder), so the box never toggles
  // something the frame ignores.
  FrameSpec culled = s;
  culled.shaft_cull = true;
  if (shafts_cull_applies(culled)) ImGui::Checkbox("cull lit slice fragments", &s.shaft_cull);
}

class Viewer {
 public:
  Viewer(FrameSpec spec, DeviceOptions device, const ViewerOptions& options);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;
  int run();

 private:
  void init_window();
  void init_ui();
  void recreate_swapchain();
  FrameSpec frame_spec();
  FrameInput poll_input();
  void on_key(const std::string& key);
  void build_ui(const RenderResult* last);
  void poll_hot_reload();
  void ensure_kept(uint32_t width, uint32_t height);
  void copy_to_kept(VkCommandBuffer cmd, const Image& ldr);
  void record_present(VkCommandBuffer cmd, GpuTimer* timer, uint32_t index, bool capture);
  bool present_kept(bool capture);
  void save_screenshot(const fs::path& png, const RenderResult& r);
  void save_capture(const fs::path& png);
  std::string final_view_args(const FrameSpec& s) const;

  FrameSpec base_;  // the frame as the command line made it (scene, overrides)
  DeviceOptions device_options_;
  ViewerOptions options_;
  Settings settings_;
  FlyCamera fly_;
  Camera camera_;
  std::map<int, std::shared_ptr<const Scene>> scene_variants_;  // by terrain | clouds << 1
  std::vector<ScriptFrame> script_;
  bool scripted_ = false;

  GLFWwindow* window_ = nullptr;
  std::unique_ptr<Renderer> renderer_;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  Swapchain swapchain_;
  bool swapchain_stale_ = false;
  VkDescriptorPool imgui_pool_ = VK_NULL_HANDLE;
  VkRenderPass ui_pass_ = VK_NULL_HANDLE;
  bool imgui_glfw_ = false, imgui_vulkan_ = false;
  Buffer capture_{};
  // The last rendered frame's ldr, copied out of the renderer's pool: every
  // presented image is blitted from here, so that a frame shown again while
  // the view is still needs no render. Full-resolution size; the frame uses
  // its top-left kept_extent_.
  Image kept_{};
  VkImageLayout kept_layout_ = VK_IMAGE_LAYOUT_UNDEFINED;
  VkExtent2D kept_extent_{0, 0};

  // Moving and still frames (README, "Viewer"). shown_spec_: the frame on
  // screen at full resolution (none before the first); shown_full_: it was
  // rendered at full resolution; still_result_: its readback, when it was a
  // still frame's (screenshots while still need no render).
  RenderScaleController scale_control_;
  double budget_ms_ = 100;  // the panel's slider (kept while "reduce while moving" is off)
  std::optional<FrameSpec> shown_spec_;
  bool shown_full_ = false, redraw_ = false;
  std::optional<RenderResult> still_result_;
  double shown_scale_ = 1;
  uint32_t shown_width_ = 0, shown_height_ = 0;
  bool shown_moving_ = false;
  int quiet_frames_ = 0;  // idle frames since the last render or input

  bool screenshot_requested_ = false;
  int screenshot_counter_ = 0;
  std::string status_;  // last message for the UI (screenshot saved, ...)
  double mouse_x_ = 0, mouse_y_ = 0;
  bool mouse_valid_ = false;
  double scroll_ = 0;

  // Hot reload.
  std::unique_ptr<ShaderReloader> reloader_;
  fs::path shader_tmp_;
  std::string reload_status_, reload_error_;
  std::chrono::steady_clock::time_point last_poll_{};

  // Timing.
  std::map<std::string, PassStat> pass_stats_;
  std::vector<std::string> pass_order_;
  double frame_ms_ = 0, frame_ms_avg_ = 0, wall_ms_avg_ = 0, wall_ms_sum_ = 0;
  int wall_count_ = 0;
  // Per kind of frame, for the exit summary: render wall ms of the moving
  // frames and their scales, of the still (full-resolution) frames after the
  // first, and how many frames were shown again without a render.
  std::vector<double> moving_ms_, moving_scales_, still_ms_;
  double first_ms_ = 0;
  int idle_frames_ = 0;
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
  settings_.speed = options_.speed > 0 ? options_.speed : default_speed(base_);
  camera_ = base_.camera;
  fly_ = FlyCamera::from(camera_);
  scale_control_.set_budget_ms(options_.frame_budget_ms);
  if (options_.frame_budget_ms > 0) budget_ms_ = options_.frame_budget_ms;
  if (base_.scene) scene_variants_[3] = base_.scene;

  // Hot reload: the sources, the compiler, and a folder for the SPIR-V that
  // SHAFTS_SHADER_DIR points to (with the user's own .spv copied in first).
  if (options_.glsl_dir != "off" && !(scripted_ && options_.glsl_dir.empty())) {
    std::optional<fs::path> src =
        options_.glsl_dir.empty() ? find_glsl_dir() : std::optional(fs::path(options_.glsl_dir));
    std::optional<fs::path> compiler = ShaderReloader::find_in_path("glslangValidator");
    if (!src) {
      reload_status_ = "hot reload off: no glsl/ found (--glsl DIR)";
    } else if (!compiler) {
      reload_status_ = "hot reload off: glslangValidator is not in PATH";
    } else {
      shader_tmp_ = make_temp_dir();
      if (const char* user = std::getenv("SHAFTS_SHADER_DIR"); user && *user) {
        std::error_code ec;
        for (const fs::directory_entry& e : fs::directory_iterator(user, ec))
          if (e.path().extension() == ".spv")
            fs::copy_file(e.path(), shader_tmp_ / e.path().filename(), ec);
      }
      setenv("SHAFTS_SHADER_DIR", shader_tmp_.c_str(), 1);
      reloader_ = std::make_unique<ShaderReloader>(*src, shader_tmp_, *compiler);
      reload_status_ = "watching " + src->string();
    }
  } else {
    reload_status_ = "hot reload off";
  }
  init_window();
  init_ui();
}

Viewer::~Viewer() {
  if (renderer_) {
    Device& d = renderer_->device();
    vkDeviceWaitIdle(d.device);
    if (imgui_vulkan_) ImGui_ImplVulkan_Shutdown();
    if (imgui_pool_) vkDestroyDescriptorPool(d.device, imgui_pool_, nullptr);
    if (capture_.buffer) destroy_buffer(d, capture_);
    if (kept_.image) destroy_image(d, kept_);
    destroy_swapchain(d, swapchain_);
    if (surface_) vkDestroySurfaceKHR(d.instance, surface_, nullptr);
  }
  if (imgui_glfw_) ImGui_ImplGlfw_Shutdown();
  if (ImGui::GetCurrentContext()) ImGui::DestroyContext();
  renderer_.reset();
  if (window_) glfwDestroyWindow(window_);
  glfwTerminate();
  if (!shader_tmp_.empty()) {
    std::error_code ec;
    fs::remove_all(shader_tmp_, ec);
  }
}

std::string g_glfw_error;

void Viewer::init_window() {
  glfwSetErrorCallback([](int, const char* text) { g_glfw_error = text ? text : ""; });
  if (!glfwInit())
    throw std::runtime_error("view: cannot open a window (" + g_glfw_error +
                             "); without a display run it under xvfb-run");
  if (!glfwVulkanSupported())
    throw std::runtime_error("view: GLFW finds no Vulkan loader for window surfaces");
  uint32_t count = 0;
  const char** extensions = glfwGetRequiredInstanceExtensions(&count);
  if (!extensions) throw std::runtime_error("view: no Vulkan surface extension for this display");
  device_options_.instance_extensions.assign(extensions, extensions + count);
  device_options_.swapchain = true;

  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  int w = int(base_.width), h = int(base_.height);  // the window; frames are w x h x scale
  std::string title = "shafts" + (base_.scene ? " - " + base_.scene->name : std::string());
  window_ = glfwCreateWindow(w, h, title.c_str(), nullptr, nullptr);
  if (!window_) throw std::runtime_error("view: glfwCreateWindow failed: " + g_glfw_error);
  glfwSetWindowUserPointer(window_, this);
  // Installed before Dear ImGui's, which calls them after its own.
  glfwSetKeyCallback(window_, [](GLFWwindow* win, int key, int, int action, int) {
    auto* self = static_cast<Viewer*>(glfwGetWindowUserPointer(win));
    if (action != GLFW_PRESS || ImGui::GetIO().WantCaptureKeyboard) return;
    if (key == GLFW_KEY_F1) self->on_key("F1");
    if (key == GLFW_KEY_F12 || key == GLFW_KEY_P) self->on_key("F12");
    if (key == GLFW_KEY_F5) self->on_key("F5");
    if (key == GLFW_KEY_ESCAPE) self->on_key("Escape");
  });
  glfwSetScrollCallback(window_, [](GLFWwindow* win, double, double dy) {
    auto* self = static_cast<Viewer*>(glfwGetWindowUserPointer(win));
    if (!ImGui::GetIO().WantCaptureMouse) self->scroll_ += dy;
  });

  // The device render would pick; when it cannot present to this window (a
  // GPU under a virtual X server) and no --device was given, the first one
  // that can, which the final view then names.
  auto open = [&](const DeviceOptions& o) {
    renderer_ = std::make_unique<Renderer>(o);
    VK_CHECK(glfwCreateWindowSurface(renderer_->device().instance, window_, nullptr, &surface_));
    VkBool32 ok = VK_FALSE;
    const Device& dev = renderer_->device();
    VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(dev.physical, dev.queue_family, surface_, &ok));
    return ok == VK_TRUE;
  };
  auto close = [&] {
    vkDestroySurfaceKHR(renderer_->device().instance, surface_, nullptr);
    surface_ = VK_NULL_HANDLE;
    renderer_.reset();
  };
  if (!open(device_options_) && device_options_.selector.empty()) {
    std::string first = renderer_->device().properties.deviceName;
    close();
    size_t count = list_devices().size();
    bool found = false;
    for (size_t i = 0; i < count && !found; ++i) {
      DeviceOptions o = device_options_;
      o.selector = std::to_string(i);
      try {
        found = open(o);
      } catch (const std::exception&) {  // unsupported device: try the next
        renderer_.reset();
        continue;
      }
      if (found) {
        device_options_.selector = o.selector;
        std::cerr << "view: " << first << " cannot present to the window; using device " << i
                  << " (" << renderer_->device().properties.deviceName << ")\n";
      } else {
        close();
      }
    }
    if (!found) throw std::runtime_error("view: no Vulkan device can present to the window");
  }
  Device& d = renderer_->device();
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  create_swapchain(d, surface_, {uint32_t(std::max(fw, 1)), uint32_t(std::max(fh, 1))},
                   options_.vsync && !scripted_, swapchain_);
}

void Viewer::init_ui() {
  Device& d = renderer_->device();
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini in the working directory
  io.LogFilename = nullptr;
  ImGui::StyleColorsDark();
  if (!ImGui_ImplGlfw_InitForVulkan(window_, true))
    throw std::runtime_error("view: Dear ImGui's GLFW backend failed to start");
  imgui_glfw_ = true;

  VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4}};
  VkDescriptorPoolCreateInfo pool = {VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pool.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  pool.maxSets = 4;
  pool.poolSizeCount = 1;
  pool.pPoolSizes = sizes;
  VK_CHECK(vkCreateDescriptorPool(d.device, &pool, nullptr, &imgui_pool_));

  // The UI pass draws over the blitted frame: LOAD, and no layout change
  // inside (the barriers around it do them, as everywhere in the project).
  ui_pass_ = get_render_pass(d,
                             {{swapchain_.format.format, VK_ATTACHMENT_LOAD_OP_LOAD,
                               VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}},
                             std::nullopt);
  ImGui_ImplVulkan_InitInfo info = {};
  info.Instance = d.instance;
  info.PhysicalDevice = d.physical;
  info.Device = d.device;
  info.QueueFamily = d.queue_family;
  info.Queue = d.queue;
  info.DescriptorPool = imgui_pool_;
  info.Subpass = 0;
  info.MinImageCount = swapchain_.min_image_count;
  info.ImageCount = uint32_t(swapchain_.images.size());
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  info.CheckVkResultFn = check_imgui_vk;
  // The backend's API changed under Debian's packages: 1.90.2 takes the render
  // pass in the init info; since 1.90 the backend records and submits the font
  // upload itself (Debian 13 has 1.90.1, Debian 12 1.86).
#if IMGUI_VERSION_NUM >= 19020
  info.RenderPass = ui_pass_;
  const bool started = ImGui_ImplVulkan_Init(&info);
#else
  const bool started = ImGui_ImplVulkan_Init(&info, ui_pass_);
#endif
  if (!started) throw std::runtime_error("view: Dear ImGui's Vulkan backend failed to start");
  imgui_vulkan_ = true;
#if IMGUI_VERSION_NUM >= 19000
  if (!ImGui_ImplVulkan_CreateFontsTexture())
    throw std::runtime_error("view: Dear ImGui's Vulkan backend could not upload its font");
#else
  VkCommandBuffer cmd = begin_commands(d);
  ImGui_ImplVulkan_CreateFontsTexture(cmd);
  submit_and_wait(d, cmd);
  ImGui_ImplVulkan_DestroyFontUploadObjects();
#endif
}

void Viewer::recreate_swapchain() {
  Device& d = renderer_->device();
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  VkFormat before = swapchain_.format.format;
  create_swapchain(d, surface_, {uint32_t(std::max(fw, 1)), uint32_t(std::max(fh, 1))},
                   options_.vsync && !scripted_, swapchain_);
  if (swapchain_.format.format != before)
    throw std::runtime_error("view: the window's surface format changed");
  ImGui_ImplVulkan_SetMinImageCount(swapchain_.min_image_count);
  swapchain_stale_ = false;
}

void Viewer::on_key(const std::string& key) {
  if (key == "F1") {
    options_.show_ui = !options_.show_ui;
  } else if (key == "F12") {
    screenshot_requested_ = true;
  } else if (key == "F5") {
    if (reloader_) {
      ShaderReloadResult r = reloader_->rebuild_all();
      if (!r.ok) {
        reload_error_ = r.log;
      } else {
        renderer_->reload_shaders();
        redraw_ = true;
        reload_error_.clear();
        reload_status_ = "rebuilt " + std::to_string(r.compiled.size()) + " shaders";
      }
    }
  } else if (key == "Escape") {
    glfwSetWindowShouldClose(window_, GLFW_TRUE);
  } else {
    throw std::invalid_argument("view: --script: unknown key '" + key + "' (F1, F5, F12, Escape)");
  }
}

FrameInput Viewer::poll_input() {
  FrameInput in;
  const ImGuiIO& io = ImGui::GetIO();
  double x = 0, y = 0;
  glfwGetCursorPos(window_, &x, &y);
  bool look =
      glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
      (glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS && !io.WantCaptureMouse);
  if (look && mouse_valid_) {
    in.look_dx = x - mouse_x_;
    in.look_dy = y - mouse_y_;
  }
  mouse_x_ = x;
  mouse_y_ = y;
  mouse_valid_ = true;
  if (!io.WantCaptureKeyboard) {
    auto down = [&](int k) { return glfwGetKey(window_, k) == GLFW_PRESS; };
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
  s.width = std::max(1u, uint32_t(std::lround(swapchain_.extent.width * options_.scale)));
  s.height = std::max(1u, uint32_t(std::lround(swapchain_.extent.height * options_.scale)));
  return s;
}

void Viewer::poll_hot_reload() {
  if (!reloader_) return;
  auto now = std::chrono::steady_clock::now();
  if (now - last_poll_ < std::chrono::duration<double>(kReloadPollSeconds)) return;
  last_poll_ = now;
  ShaderReloadResult r = reloader_->poll();
  if (!r.changed) return;
  if (!r.ok) {
    reload_error_ = r.log;  // the old pipelines stay
    std::cerr << "view: hot reload failed, keeping the old shaders:\n" << r.log;
    return;
  }
  std::string names;
  for (const std::string& n : r.compiled) names += (names.empty() ? "" : " ") + n;
  if (r.compiled.empty()) return;
  renderer_->reload_shaders();
  // A frame without the window, so that a shader that compiled but cannot
  // make a pipeline is caught here, not in a frame holding a swapchain image.
  try {
    FrameHook probe;
    probe.readback = false;
    renderer_->render(frame_spec(), {}, &probe);
    redraw_ = true;
    reload_error_.clear();
    reload_status_ = "reloaded " + names;
    std::cout << "view: reloaded " << names << std::endl;
  } catch (const std::exception& e) {
    reloader_->revert_last();
    renderer_->reload_shaders();
    reload_error_ = std::string("new SPIR-V rejected, old shaders restored: ") + e.what();
    std::cerr << "view: " << reload_error_ << "\n";
  }
}

void Viewer::build_ui(const RenderResult* last) {
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  if (!options_.show_ui) {
    ImGui::Render();
    return;
  }
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(340, 0), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowBgAlpha(0.75f);
  ImGui::Begin("shafts (F1 hides)");
  FrameSpec s = frame_spec();
  ImGui::Text("%s  %ux%u", base_.scene ? base_.scene->name.c_str() : "sky", s.width, s.height);
  ImGui::Text("frame %.1f ms (%.1f fps)  render %.1f ms", frame_ms_avg_,
              frame_ms_avg_ > 0 ? 1000.0 / frame_ms_avg_ : 0.0, wall_ms_avg_);
  if (ImGui::CollapsingHeader("Resolution", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (shown_width_)
      ImGui::Text("shown: scale %.3f (%ux%u), %s", shown_scale_, shown_width_, shown_height_,
                  shown_moving_ ? "moving" : "still");
    bool reduce = scale_control_.budget_ms() > 0;
    if (ImGui::Checkbox("reduce while moving", &reduce))
      scale_control_.set_budget_ms(reduce ? budget_ms_ : 0);
    float budget = float(budget_ms_);
    if (!reduce) ImGui::BeginDisabled();
    if (ImGui::SliderFloat("frame budget", &budget, 10.f, 5000.f, "%.0f ms",
                           ImGuiSliderFlags_Logarithmic)) {
      budget_ms_ = budget;
      scale_control_.set_budget_ms(budget_ms_);
    }
    if (!reduce) ImGui::EndDisabled();
    if (double full_ms = scale_control_.predicted_ms(1); full_ms > 0)
      ImGui::Text("next moving scale %.3f; full frame ~%.0f ms", scale_control_.scale(), full_ms);
  }
  if (ImGui::CollapsingHeader("GPU ms per pass", ImGuiTreeNodeFlags_DefaultOpen)) {
    double total = 0;
    for (const std::string& name : pass_order_) {
      const PassStat& p = pass_stats_[name];
      if (!p.seen) continue;
      ImGui::Text("%-22s %8.3f  avg %8.3f", name.c_str(), p.last, p.avg);
      total += p.last;
    }
    ImGui::Text("%-22s %8.3f", "total", total);
    if (last && last->pass_ms.empty()) ImGui::TextDisabled("(no timestamps on this device)");
  }
  if (ImGui::CollapsingHeader("Sun and view", ImGuiTreeNodeFlags_DefaultOpen)) {
    float alt = float(settings_.sun_altitude_deg), az = float(settings_.sun_azimuth_deg);
    if (ImGui::SliderFloat("sun altitude", &alt, -10.f, 90.f, "%.2f deg"))
      settings_.sun_altitude_deg = alt;
    if (ImGui::SliderFloat("sun azimuth", &az, -180.f, 180.f, "%.2f deg"))
      settings_.sun_azimuth_deg = az;
    float exposure = float(base_.exposure), fov = float(settings_.fov_deg);
    if (ImGui::SliderFloat("exposure", &exposure, 0.01f, 1000.f, "%.3f",
                           ImGuiSliderFlags_Logarithmic))
      base_.exposure = exposure;
    if (ImGui::SliderFloat("fov", &fov, 5.f, 120.f, "%.1f deg")) settings_.fov_deg = fov;
    ImGui::Checkbox("sun disc", &base_.sun_disc);
    float speed = float(settings_.speed);
    if (ImGui::SliderFloat("speed", &speed, 0.1f, 10000.f, "%.1f m/s",
                           ImGuiSliderFlags_Logarithmic))
      settings_.speed = speed;
    ImGui::Text("camera %.1f, %.1f, %.1f m", camera_.position.x, camera_.position.y,
                camera_.position.z);
  }
  if (ImGui::CollapsingHeader("Method and passes", ImGuiTreeNodeFlags_DefaultOpen)) {
    shaft_controls(base_);
    int cloud_slices = int(base_.cloud_slices);
    if (ImGui::SliderInt("cloud slices", &cloud_slices, 1, 512))
      base_.cloud_slices = uint32_t(std::max(cloud_slices, 1));
    float ambient = float(base_.cloud_ambient);
    if (ImGui::SliderFloat("cloud ambient", &ambient, 0.f, 4.f)) base_.cloud_ambient = ambient;
    float terrain_ambient = float(base_.terrain_ambient);
    if (ImGui::SliderFloat("terrain ambient", &terrain_ambient, 0.f, 1.f))
      base_.terrain_ambient = terrain_ambient;
    bool has_terrain = base_.has_terrain(), has_clouds = base_.has_clouds();
    if (!has_terrain) ImGui::BeginDisabled();
    ImGui::Checkbox("terrain + shadow map", &settings_.terrain);
    ImGui::SameLine();
    ImGui::Checkbox("surface shadows", &base_.surface_shadows);
    if (!has_terrain) ImGui::EndDisabled();
    if (!has_clouds) ImGui::BeginDisabled();
    ImGui::Checkbox("clouds", &settings_.clouds);
    if (!has_clouds) ImGui::EndDisabled();
  }
  if (ImGui::CollapsingHeader("Shaders", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::TextWrapped("%s", reload_status_.c_str());
    if (reloader_ && ImGui::Button("rebuild all (F5)")) on_key("F5");
    if (!reload_error_.empty())
      ImGui::TextColored(ImVec4(1.f, 0.35f, 0.3f, 1.f), "%s", reload_error_.c_str());
  }
  if (ImGui::Button("screenshot (F12)")) screenshot_requested_ = true;
  if (!status_.empty()) ImGui::TextWrapped("%s", status_.c_str());
  ImGui::End();
  ImGui::Render();
}

void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                   VkPipelineStageFlags2 src_stages, VkAccessFlags2 src_access,
                   VkPipelineStageFlags2 dst_stages, VkAccessFlags2 dst_access) {
  VkImageMemoryBarrier2 b =
      shafts::image_barrier(image, image_layers(VK_IMAGE_ASPECT_COLOR_BIT, 0, 1), from, to,
                            src_stages, src_access, dst_stages, dst_access);
  pipeline_barrier(cmd, {&b, 1});
}

void Viewer::ensure_kept(uint32_t width, uint32_t height) {
  if (kept_.image && kept_.extent.width == width && kept_.extent.height == height) return;
  Device& d = renderer_->device();
  if (kept_.image) destroy_image(d, kept_);  // every earlier submit has been waited for
  ImageCreateInfo info;
  info.name = "viewer shown frame";
  info.format = VK_FORMAT_R8G8B8A8_UNORM;  // the output pass's ldr (sRGB-encoded codes)
  info.extent = {width, height, 1};
  info.usage = VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  kept_ = create_image(d, info);
  kept_layout_ = VK_IMAGE_LAYOUT_UNDEFINED;
  kept_extent_ = {0, 0};
}

void Viewer::copy_to_kept(VkCommandBuffer cmd, const Image& ldr) {
  if (ldr.format != kept_.format)
    throw std::logic_error("view: the frame's ldr is not RGBA8; the shown copy needs its format");
  // After the blits of earlier submits that read it (WAR: an execution dependency).
  image_barrier(cmd, kept_.image, kept_layout_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_PIPELINE_STAGE_2_BLIT_BIT, 0, VK_PIPELINE_STAGE_2_COPY_BIT,
                VK_ACCESS_2_TRANSFER_WRITE_BIT);
  VkImageCopy region = {};
  region.srcSubresource = region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.extent = {ldr.extent.width, ldr.extent.height, 1};
  vkCmdCopyImage(cmd, ldr.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, kept_.image,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
  image_barrier(cmd, kept_.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_BLIT_BIT,
                VK_ACCESS_2_TRANSFER_READ_BIT);
  kept_layout_ = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  kept_extent_ = {ldr.extent.width, ldr.extent.height};
}

// Blits the shown frame (kept_extent_ of kept_) into swapchain image `index`,
// upscaled with a linear filter when it is smaller, and draws the UI over it.
void Viewer::record_present(VkCommandBuffer cmd, GpuTimer* timer, uint32_t index, bool capture) {
  Device& d = renderer_->device();
  VkImage target = swapchain_.images[index];
  VkExtent2D ext = swapchain_.extent;
  if (timer) timer->begin(cmd, "present + ui");
  begin_label(d, cmd, "present + ui");
  // The submit waits for the acquire at BLIT; this barrier's source scope is
  // the same stage, so the layout change happens after the image is ours.
  image_barrier(cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_PIPELINE_STAGE_2_BLIT_BIT, 0, VK_PIPELINE_STAGE_2_BLIT_BIT,
                VK_ACCESS_2_TRANSFER_WRITE_BIT);
  VkImageBlit region = {};
  region.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.srcOffsets[1] = {int32_t(kept_extent_.width), int32_t(kept_extent_.height), 1};
  region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.dstOffsets[1] = {int32_t(ext.width), int32_t(ext.height), 1};
  bool same = kept_extent_.width == ext.width && kept_extent_.height == ext.height;
  // RGBA8 -> BGRA8 (or RGBA8): the blit swizzles and keeps the sRGB-encoded codes.
  // Linear on the sRGB-encoded codes, as the full-size blit with --scale was.
  vkCmdBlitImage(cmd, kept_.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region,
                 same ? VK_FILTER_NEAREST : VK_FILTER_LINEAR);
  image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_BLIT_BIT,
                VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);

  VkFramebuffer fb = get_framebuffer(d, ui_pass_, {swapchain_.views[index]}, ext.width, ext.height);
  VkRenderPassBeginInfo begin = {VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  begin.renderPass = ui_pass_;
  begin.framebuffer = fb;
  begin.renderArea = {{0, 0}, ext};
  vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
  ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
  vkCmdEndRenderPass(cmd);

  if (capture) {
    image_barrier(
        cmd, target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
        VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
        VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
    VkBufferImageCopy copy = {};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {ext.width, ext.height, 1};
    vkCmdCopyImageToBuffer(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, capture_.buffer, 1,
                           &copy);
    VkBufferMemoryBarrier2 host = buffer_barrier(
        capture_.buffer, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
        VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
    pipeline_barrier(cmd, {}, {&host, 1});
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_COPY_BIT, 0,
                  VK_PIPELINE_STAGE_2_NONE, 0);
  } else {
    // Present waits on the semaphore signalled after ALL_COMMANDS.
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                  VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_NONE, 0);
  }
  end_label(d, cmd);
  if (timer) timer->end(cmd);
}

// A frame shown again without a render (the view is still): the shown copy
// and the UI into a newly acquired image, in a submit of its own. False: the
// window is out of date (nothing was shown).
bool Viewer::present_kept(bool capture) {
  Device& d = renderer_->device();
  uint32_t index = 0;
  if (acquire_image(d, swapchain_, &index) == AcquireResult::OutOfDate) return false;
  VkCommandBuffer cmd = begin_commands(d);
  record_present(cmd, nullptr, index, capture);
  submit_and_wait(d, cmd,
                  {swapchain_.acquired, VK_PIPELINE_STAGE_2_BLIT_BIT, swapchain_.rendered[index]});
  if (!present_image(d, swapchain_, index)) swapchain_stale_ = true;
  return true;
}

void Viewer::save_screenshot(const fs::path& png, const RenderResult& r) {
  fs::path exr = fs::path(png).replace_extension(".exr");
  write_png_rgba8(png, r.ldr.width, r.ldr.height, r.ldr.rgba);
  write_exr(exr, r.hdr);
  status_ = "saved " + png.string() + " and " + exr.filename().string();
  std::cout << "view: saved " << png.string() << " and " << exr.string() << std::endl;
}

void Viewer::save_capture(const fs::path& png) {
  VkExtent2D ext = swapchain_.extent;
  const uint8_t* src = static_cast<const uint8_t*>(capture_.mapped);
  std::vector<uint8_t> rgba(size_t(ext.width) * ext.height * 4);
  bool bgra = swapchain_.format.format == VK_FORMAT_B8G8R8A8_UNORM ||
              swapchain_.format.format == VK_FORMAT_B8G8R8A8_SRGB;
  for (size_t i = 0; i < rgba.size(); i += 4) {
    rgba[i + 0] = src[i + (bgra ? 2 : 0)];
    rgba[i + 1] = src[i + 1];
    rgba[i + 2] = src[i + (bgra ? 0 : 2)];
    rgba[i + 3] = 255;  // what the window shows is opaque
  }
  write_png_rgba8(png, ext.width, ext.height, rgba);
  std::cout << "view: saved the window to " << png.string() << std::endl;
}

// The options that make `shafts render` draw this frame (settings.h), on
// the device the viewer used.
std::string Viewer::final_view_args(const FrameSpec& s) const {
  const FrameSpec scene_frame = base_.scene ? spec_from_scene(base_.scene) : sky_frame();
  return (device_options_.selector.empty() ? "" : "--device '" + device_options_.selector + "' ") +
         shafts::final_view_args(s, scene_frame);
}

int Viewer::run() {
  Device& d = renderer_->device();
  if (swapchain_.srgb_fallback)
    std::cerr << "view: the window offers no UNORM format; colours are encoded twice\n";
  auto previous = std::chrono::steady_clock::now();
  std::optional<RenderResult> last;
  std::optional<FrameSpec> last_spec;
  for (uint32_t frame = 0; options_.frames == 0 || frame < options_.frames; ++frame) {
    if (glfwWindowShouldClose(window_)) break;
    glfwPollEvents();
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window_, &fw, &fh);
    while ((fw == 0 || fh == 0) && !glfwWindowShouldClose(window_)) {  // minimised
      glfwWaitEvents();
      glfwGetFramebufferSize(window_, &fw, &fh);
    }
    if (swapchain_stale_ || uint32_t(fw) != swapchain_.extent.width ||
        uint32_t(fh) != swapchain_.extent.height)
      recreate_swapchain();

    auto now = std::chrono::steady_clock::now();
    double real_dt = std::chrono::duration<double>(now - previous).count();
    previous = now;
    if (frame > 0) {
      frame_ms_ = real_dt * 1000.0;
      frame_ms_avg_ = frame_ms_avg_ == 0 ? frame_ms_ : 0.9 * frame_ms_avg_ + 0.1 * frame_ms_;
    }
    double dt = scripted_ ? kScriptDt : std::min(real_dt, 0.1);

    // Input: the window's, then the script's for this frame on top.
    FrameInput in = poll_input();
    if (frame < script_.size()) {
      const ScriptFrame& f = script_[frame];
      for (const std::string& k : f.held) {
        in.forward |= k == "w";
        in.back |= k == "s";
        in.left |= k == "a";
        in.right |= k == "d";
        in.down |= k == "q";
        in.up |= k == "e";
        in.fast |= k == "shift";
        in.slow |= k == "ctrl";
      }
      in.look_dx += f.mouse_dx;
      in.look_dy += f.mouse_dy;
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
    if (in.look_dx != 0 || in.look_dy != 0) {
      fly_.yaw += in.look_dx * kMouseRadiansPerPixel;
      fly_.pitch =
          std::clamp(fly_.pitch - in.look_dy * kMouseRadiansPerPixel, -89.0 * kDeg, 89.0 * kDeg);
      fly_.apply(camera_);
    }
    glm::dvec3 move(0);
    glm::dvec3 right = camera_right(camera_);
    if (in.forward) move += camera_.forward;
    if (in.back) move -= camera_.forward;
    if (in.right) move += right;
    if (in.left) move -= right;
    if (in.up) move += glm::dvec3(0, 1, 0);
    if (in.down) move -= glm::dvec3(0, 1, 0);
    if (glm::length(move) > 0) {
      double speed = settings_.speed * (in.fast ? 5.0 : 1.0) * (in.slow ? 0.2 : 1.0);
      camera_.position += glm::normalize(move) * (speed * dt);
    }

    poll_hot_reload();
    build_ui(last ? &*last : nullptr);
    const FrameSpec full = frame_spec();

    bool final_frame = options_.frames > 0 && frame + 1 == options_.frames;
    bool capture = final_frame && !options_.capture_window.empty();
    bool screenshot = screenshot_requested_ || (final_frame && !options_.screenshot.empty());
    // What this frame does. A changed view renders at the controller's scale
    // (moving), unless it is the first frame, the last of a scripted run (the
    // one the final view, the screenshot and the window capture describe) or
    // a screenshot's (screenshots are at full resolution); an unchanged view
    // shown at a reduced scale renders once at full resolution (still); an
    // unchanged full-resolution view is shown again without a render (idle).
    bool changed = !shown_spec_ || full != *shown_spec_ || redraw_;
    enum class Kind { Moving, Still, Idle } kind;
    if (changed && shown_spec_ && !final_frame && !screenshot)
      kind = Kind::Moving;
    else if (changed || !shown_full_ || (screenshot && !still_result_))
      kind = Kind::Still;
    else
      kind = Kind::Idle;
    FrameSpec spec = full;
    if (kind == Kind::Moving) {
      ScaledSize size = scaled_size(full.width, full.height, scale_control_.scale());
      spec.width = size.width;
      spec.height = size.height;
    }
    if (capture) {
      if (!(swapchain_.usage & VK_IMAGE_USAGE_TRANSFER_SRC_BIT))
        throw std::runtime_error("view: --capture-window: the window's images cannot be read");
      VkDeviceSize bytes = VkDeviceSize(swapchain_.extent.width) * swapchain_.extent.height * 4;
      if (capture_.size < bytes) {
        if (capture_.buffer) destroy_buffer(d, capture_);
        capture_ =
            create_buffer(d, "window capture", bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
      }
    }

    if (kind == Kind::Idle) {
      ++idle_frames_;
      bool shown = present_kept(capture);
      if (capture && !shown)
        throw std::runtime_error("view: --capture-window: the window changed in the last frame");
      if (screenshot) {
        fs::path png = options_.screenshot;
        if (!final_frame || png.empty()) {
          do {
            png = "shafts-view-" + std::to_string(++screenshot_counter_) + ".png";
          } while (fs::exists(png));
        }
        save_screenshot(png, *still_result_);
        screenshot_requested_ = false;
      }
      if (capture) save_capture(options_.capture_window);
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
      continue;
    }

    quiet_frames_ = 0;
    ensure_kept(full.width, full.height);
    // The image is acquired while the frame is recorded, after the renderer's
    // own setup (scene uploads wait for the device to be idle, which the
    // 1.3.239 validation layer does not survive with an acquire pending).
    uint32_t index = 0;
    bool acquired = false;
    FrameHook hook;
    hook.record = [&](VkCommandBuffer cmd, const Image&, const Image& ldr, GpuTimer* timer) {
      copy_to_kept(cmd, ldr);
      if (acquire_image(d, swapchain_, &index) == AcquireResult::OutOfDate) {
        hook.wait = hook.signal = VK_NULL_HANDLE;  // render it, show nothing
        return;
      }
      acquired = true;
      hook.signal = swapchain_.rendered[index];
      record_present(cmd, timer, index, capture);
    };
    hook.wait = swapchain_.acquired;
    hook.wait_stages = VK_PIPELINE_STAGE_2_BLIT_BIT;
    // A still frame is read back so that a screenshot taken while the view
    // stays still needs no render (800x450: the readback's few ms against a
    // render of seconds on lavapipe).
    hook.readback = kind == Kind::Still;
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
    if (!acquired || !present_image(d, swapchain_, index)) swapchain_stale_ = true;
    if (capture && !acquired)
      throw std::runtime_error("view: --capture-window: the window changed in the last frame");

    // The controller learns from every frame after the first, which also
    // makes the pipelines and the persistent tables and only seeds it.
    double fraction = double(spec.width) * spec.height / (double(full.width) * full.height);
    if (!shown_spec_) {
      first_ms_ = render_ms;
      scale_control_.seed(render_ms);
    } else {
      scale_control_.observe(fraction, render_ms);
      if (kind == Kind::Moving) {
        moving_ms_.push_back(render_ms);
        moving_scales_.push_back(double(spec.width) / full.width);
      } else {
        still_ms_.push_back(render_ms);
      }
    }
    shown_spec_ = full;
    redraw_ = false;
    shown_full_ = spec.width == full.width && spec.height == full.height;
    shown_moving_ = kind == Kind::Moving;
    shown_scale_ = double(spec.width) / full.width;
    shown_width_ = spec.width;
    shown_height_ = spec.height;

    // Per-pass GPU times: the last frame's, and an average over ~20 frames;
    // the exit summary's means are over the full-resolution frames.
    for (const PassTime& p : result.pass_ms) {
      PassStat& st = pass_stats_[p.pass];
      if (std::find(pass_order_.begin(), pass_order_.end(), p.pass) == pass_order_.end())
        pass_order_.push_back(p.pass);
      st.avg = st.seen ? 0.95 * st.avg + 0.05 * p.ms : p.ms;
      st.last = p.ms;
      st.seen = true;
      if (frame > 0 && shown_full_) {  // the first frame also compiles every pipeline
        st.sum += p.ms;
        ++st.count;
      }
      if (kind == Kind::Moving) {
        st.moving_sum += p.ms;
        ++st.moving_count;
      }
    }
    for (const std::string& name : pass_order_) {  // passes not in this frame
      bool present = false;
      for (const PassTime& p : result.pass_ms) present = present || p.pass == name;
      if (!present) pass_stats_[name].seen = false;
    }
    wall_ms_avg_ = wall_ms_avg_ == 0 ? result.wall_ms : 0.9 * wall_ms_avg_ + 0.1 * result.wall_ms;
    if (frame > 0 && shown_full_) {
      wall_ms_sum_ += result.wall_ms;
      ++wall_count_;
    }

    if (screenshot) {
      fs::path png = options_.screenshot;
      if (!final_frame || png.empty()) {
        do {
          png = "shafts-view-" + std::to_string(++screenshot_counter_) + ".png";
        } while (fs::exists(png));
      }
      save_screenshot(png, result);
      screenshot_requested_ = false;
    }
    if (capture) save_capture(options_.capture_window);
    RenderResult for_ui;  // the panel needs the pass times only
    for_ui.pass_ms = result.pass_ms;
    last = std::move(for_ui);
    if (kind == Kind::Still)
      still_result_ = std::move(result);
    else
      still_result_.reset();
    last_spec = full;
  }
  vkDeviceWaitIdle(d.device);
  if (last_spec) std::cout << "final view: " << final_view_args(*last_spec) << std::endl;
  if (!pass_order_.empty()) {
    // Means over the full-resolution frames after the first; a pass that ran
    // only in the first frame (the persistent tables), or a run with no
    // other full-resolution frame, shows that frame's time.
    std::cout << "GPU ms per pass (mean over the full-resolution frames after frame 1):"
              << std::fixed << std::setprecision(3);
    for (const std::string& name : pass_order_) {
      const PassStat& st = pass_stats_[name];
      std::cout << " " << name << " " << (st.count ? st.sum / st.count : st.last)
                << (st.count ? "" : " (frame 1)");
    }
    if (wall_count_) std::cout << "; render wall " << wall_ms_sum_ / wall_count_;
    std::cout << std::defaultfloat << "\n";
    if (!moving_ms_.empty()) {
      // Per moving frame: a pass that runs in some of them only (a
      // persistent table made again) counts with its share.
      std::cout << "GPU ms per pass (per moving frame, " << moving_ms_.size()
                << " frames):" << std::fixed << std::setprecision(3);
      for (const std::string& name : pass_order_) {
        const PassStat& st = pass_stats_[name];
        if (st.moving_count)
          std::cout << " " << name << " " << st.moving_sum / double(moving_ms_.size())
                    << (st.moving_count < int(moving_ms_.size())
                            ? " (in " + std::to_string(st.moving_count) + ")"
                            : "");
      }
      std::cout << std::defaultfloat << "\n";
    }
    // Render call times by kind of frame (README, "Viewer").
    std::cout << "frames: first " << std::fixed << std::setprecision(1) << first_ms_ << " ms";
    if (!moving_ms_.empty()) {
      int changes = 0;  // between consecutive moving frames: the hysteresis at work
      for (size_t i = 1; i < moving_scales_.size(); ++i)
        changes += moving_scales_[i] != moving_scales_[i - 1];
      std::cout << "; moving " << moving_ms_.size() << ", scale " << spread_text(moving_scales_, 3)
                << " (" << changes << " changes), " << spread_text(moving_ms_, 1) << " ms";
    }
    if (!still_ms_.empty())
      std::cout << "; still (full resolution) " << still_ms_.size() << ", "
                << spread_text(still_ms_, 1) << " ms";
    std::cout << "; shown again without a render " << idle_frames_ << std::defaultfloat
              << std::setprecision(6) << " (budget " << scale_control_.budget_ms() << " ms)\n";
  }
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
