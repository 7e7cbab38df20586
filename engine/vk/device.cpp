#include "engine/vk/device.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <iterator>
#include <mutex>
#include <stdexcept>

#include "engine/vk/vk_check.h"

namespace shafts {

namespace {

constexpr CapabilityInfo kCapabilities[] = {
    {Capability::ShaderStencilExport, "shader_stencil_export", "shader_stencil_export",
     "the shafts' cull mask stores each pixel's first shadowed slab as its stencil "
     "(passes/shafts_cull.h); without it the mask bounds by depth only: the same image, more "
     "slice fragments shaded",
     "VK_EXT_shader_stencil_export is not enabled"},
    {Capability::DepthClamp, "depth_clamp", "depth_clamp",
     "the shadow map clamps casters beyond its depth range instead of clipping them "
     "(passes/shadow_map.cpp); without it they are clipped",
     "the depthClamp feature is not enabled and pipelines clamp nothing"},
    {Capability::PipelineStatistics, "pipeline_statistics", "pipeline_statistics",
     "per-pass triangles and fragments shaded (GpuTimer, the bench's counted work); without it "
     "they are not counted and the bench says so",
     "the pipelineStatisticsQuery feature is not enabled"},
    {Capability::OcclusionPrecise, "occlusion_precise", "occlusion_precise",
     "per-pass fragments that write (the bench's \"contributing\"); without it they are not "
     "counted",
     "the occlusionQueryPrecise feature is not enabled"},
    {Capability::DebugUtils, "debug_utils", "debug_utils",
     "names of objects and labels of passes (validation messages, captures); without it objects "
     "are unnamed",
     "no names or labels; VK_EXT_debug_utils is enabled only for the validation layer's "
     "messenger, which needs it"},
    {Capability::Timestamps, "timestamps", "timestamp_valid_bits",
     "per-pass GPU times (GpuTimer: the bench's GPU ms and floors, the viewer's and render's "
     "pass times); without them there are none and the outputs say so",
     "timestamp_valid_bits reads 0, so no timestamp queries are made"},
};
static_assert(std::size(kCapabilities) == size_t(Capability::Count),
              "one row of kCapabilities per Capability");

std::string known_capability_names() {
  std::string names;
  for (const CapabilityInfo& c : kCapabilities) names += std::string(c.name) + ", ";
  return names + "all";
}

}  // namespace

std::span<const CapabilityInfo> capability_table() {
  for (size_t i = 0; i < std::size(kCapabilities); ++i)
    if (kCapabilities[i].capability != Capability(i))
      throw std::logic_error("capability_table: rows out of enum order");
  return kCapabilities;
}

CapabilityMask parse_capability_mask(std::string_view list, std::string_view source) {
  CapabilityMask mask = 0;
  size_t start = 0;
  while (start <= list.size()) {
    size_t comma = std::min(list.find(',', start), list.size());
    std::string_view name = list.substr(start, comma - start);
    start = comma + 1;
    if (name.empty()) continue;
    if (name == "all") {
      mask |= kAllCapabilities;
      continue;
    }
    const CapabilityInfo* found = nullptr;
    for (const CapabilityInfo& c : kCapabilities)
      if (name == c.name) found = &c;
    if (!found)
      throw std::invalid_argument(std::string(source) + ": unknown capability \"" +
                                  std::string(name) + "\" (known: " + known_capability_names() +
                                  ")");
    mask |= capability_bit(found->capability);
  }
  return mask;
}

CapabilityMask environment_capability_mask() {
  const char* v = std::getenv("SHAFTS_DEVICE_WITHOUT");
  return v ? parse_capability_mask(v, "SHAFTS_DEVICE_WITHOUT") : 0;
}

std::string capability_names(CapabilityMask mask) {
  std::string out;
  for (const CapabilityInfo& c : kCapabilities)
    if (mask & capability_bit(c.capability)) out += (out.empty() ? "" : ",") + std::string(c.name);
  return out;
}

bool has_capability(const Device& d, Capability c) {
  switch (c) {
    case Capability::ShaderStencilExport:
      return d.shader_stencil_export;
    case Capability::DepthClamp:
      return d.depth_clamp;
    case Capability::PipelineStatistics:
      return d.pipeline_statistics;
    case Capability::OcclusionPrecise:
      return d.occlusion_precise;
    case Capability::DebugUtils:
      return d.debug_utils;
    case Capability::Timestamps:
      return d.timestamp_valid_bits > 0;
    case Capability::Count:
      break;
  }
  throw std::logic_error("has_capability: not a capability");
}

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

std::atomic<int> g_validation_messages{0};
std::atomic<bool> g_validation_expected{false};
// Every message's id and text, in order, for the negative tests that assert
// which hazard was reported (the layer may call from several threads).
constexpr size_t kValidationLogLimit = 1 << 16;
std::mutex g_validation_log_mutex;
std::vector<ValidationMessage> g_validation_log;

VKAPI_ATTR VkBool32 VKAPI_CALL debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                              VkDebugUtilsMessageTypeFlagsEXT,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data,
                                              void*) {
  // The messenger is created for warnings and errors only; info and verbose
  // are the loader's and layer's chatter, neither shown nor counted.
  if (severity < VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) return VK_FALSE;
  const char* id = data->pMessageIdName ? data->pMessageIdName : "(no id)";
  const char* text = data->pMessage ? data->pMessage : "";
  std::fprintf(stderr, "validation%s: %s: %s\n", g_validation_expected ? " (expected)" : "", id,
               text);
  {
    // Bounded: a run that floods the layer keeps counting without growing.
    std::lock_guard<std::mutex> lock(g_validation_log_mutex);
    if (g_validation_log.size() < kValidationLogLimit) g_validation_log.push_back({id, text});
  }
  g_validation_messages.fetch_add(1, std::memory_order_relaxed);
  return VK_FALSE;  // never abort the call: the application decides from the count
}

VkDebugUtilsMessengerCreateInfoEXT messenger_info() {
  VkDebugUtilsMessengerCreateInfoEXT info = {
      VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                         VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  info.pfnUserCallback = debug_callback;
  return info;
}

bool env_validate() {
  const char* v = std::getenv("SHAFTS_VALIDATE");
  return v && *v && std::strcmp(v, "0") != 0;
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string version_string(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

const char* type_name(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "cpu";
    default:
      return "other";
  }
}

// Higher is preferred when no selector is given.
int type_rank(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return 1;
    default:
      return 0;
  }
}

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
  uint32_t count = 0;
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, nullptr));
  std::vector<VkPhysicalDevice> devices(count);
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, devices.data()));
  devices.resize(count);
  return devices;
}

bool has_device_extension(VkPhysicalDevice physical, const char* name) {
  uint32_t count = 0;
  VK_CHECK(vkEnumerateDeviceExtensionProperties(physical, nullptr, &count, nullptr));
  std::vector<VkExtensionProperties> props(count);
  VK_CHECK(vkEnumerateDeviceExtensionProperties(physical, nullptr, &count, props.data()));
  for (const auto& p : props)
    if (std::strcmp(p.extensionName, name) == 0) return true;
  return false;
}

std::vector<VkExtensionProperties> instance_extensions(const char* layer) {
  uint32_t count = 0;
  VK_CHECK(vkEnumerateInstanceExtensionProperties(layer, &count, nullptr));
  std::vector<VkExtensionProperties> props(count);
  VK_CHECK(vkEnumerateInstanceExtensionProperties(layer, &count, props.data()));
  props.resize(count);
  return props;
}

bool contains(const std::vector<VkExtensionProperties>& props, const char* name) {
  for (const auto& p : props)
    if (std::strcmp(p.extensionName, name) == 0) return true;
  return false;
}

// The family used for everything: graphics and compute (graphics implies
// transfer). UINT32_MAX when there is none.
uint32_t find_queue_family(VkPhysicalDevice physical) {
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
  for (uint32_t i = 0; i < count; ++i) {
    VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    if ((families[i].queueFlags & need) == need) return i;
  }
  return UINT32_MAX;
}

struct SupportedFeatures {
  VkPhysicalDeviceFeatures2 f10 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  VkPhysicalDeviceVulkan12Features f12 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  VkPhysicalDeviceVulkan13Features f13 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
};

void query_features(VkPhysicalDevice physical, SupportedFeatures& s) {
  s.f10.pNext = &s.f12;
  s.f12.pNext = &s.f13;
  s.f13.pNext = nullptr;
  vkGetPhysicalDeviceFeatures2(physical, &s.f10);
}

// "" when create_device can use the device, else why not (shown by `shafts
// devices` and in create_device's error).
std::string unsupported_reason(VkPhysicalDevice physical, bool swapchain) {
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(physical, &props);
  if (props.apiVersion < VK_API_VERSION_1_3)
    return "Vulkan " + version_string(props.apiVersion) + " < 1.3";
  std::vector<std::string> missing;
  // Every pass binds its resources with push descriptors.
  if (!has_device_extension(physical, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME))
    missing.push_back(VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);
  if (swapchain && !has_device_extension(physical, VK_KHR_SWAPCHAIN_EXTENSION_NAME))
    missing.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  if (find_queue_family(physical) == UINT32_MAX) missing.push_back("a graphics+compute queue");
  SupportedFeatures s;
  query_features(physical, s);
  if (!s.f13.synchronization2) missing.push_back("synchronization2");
  // glslang's vulkan1.3 SPIR-V declares workgroup sizes with LocalSizeId.
  if (!s.f13.maintenance4) missing.push_back("maintenance4");
  if (!s.f12.hostQueryReset) missing.push_back("hostQueryReset");
  // engine/graph/access.cpp uses DEPTH_ATTACHMENT_OPTIMAL / DEPTH_READ_ONLY_OPTIMAL.
  if (!s.f12.separateDepthStencilLayouts) missing.push_back("separateDepthStencilLayouts");
  if (missing.empty()) return "";
  std::string out = "missing";
  for (size_t i = 0; i < missing.size(); ++i) out += (i ? ", " : " ") + missing[i];
  return out;
}

std::string describe(uint32_t index, VkPhysicalDevice physical) {
  VkPhysicalDeviceDriverProperties driver = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 props = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
  vkGetPhysicalDeviceProperties2(physical, &props);
  std::string name = props.properties.deviceName;
  // Mesa's driverInfo repeats the LLVM version the device name already has:
  // "Mesa 22.3.6 (LLVM 15.0.6)" is shown as "Mesa 22.3.6".
  std::string info = driver.driverInfo;
  size_t paren = info.find(" (");
  if (paren != std::string::npos && info.back() == ')' &&
      name.find(info.substr(paren + 2, info.size() - paren - 3)) != std::string::npos)
    info.resize(paren);
  if (info.empty()) info = driver.driverName;
  return std::to_string(index) + ": " + name + " [" + type_name(props.properties.deviceType) +
         "] Vulkan " + version_string(props.properties.apiVersion) + ", driver " + info;
}

// What synchronization validation must be told to see the hazards the tests
// make. Each layer version needs something else:
// - 1.3.239 (Debian 12) checks each command buffer on its own; hazards between
//   command buffers (one frame's passes against the next's) only with an enable
//   that VkValidationFeaturesEXT cannot set there: it is read from
//   VK_LAYER_ENABLES (':'-separated on Linux), added to what the user has
//   there before the instance (and so the layer) exists.
// - 1.4.309 (Debian 13) checks at submit time by default, but no longer
//   tracks what shaders access through descriptors unless its
//   `syncval_shader_accesses_heuristic` is on; it reads its settings from
//   VK_EXT_layer_settings, which that layer offers (1.3.239 does not).
void enable_submit_time_sync_validation() {
  constexpr const char* kSubmit = "VALIDATION_CHECK_ENABLE_SYNCHRONIZATION_VALIDATION_QUEUE_SUBMIT";
  const char* current = std::getenv("VK_LAYER_ENABLES");
  std::string value = current ? current : "";
  if (value.find(kSubmit) != std::string::npos) return;
  value += (value.empty() ? "" : ":") + std::string(kSubmit);
  setenv("VK_LAYER_ENABLES", value.c_str(), 1);
}

#ifdef VK_EXT_layer_settings
// The layer's settings for synchronization validation (VK_EXT_layer_settings).
struct SyncLayerSettings {
  VkBool32 on = VK_TRUE;
  std::array<VkLayerSettingEXT, 3> settings = {{
      {kValidationLayer, "validate_sync", VK_LAYER_SETTING_TYPE_BOOL32_EXT, 1, &on},
      {kValidationLayer, "syncval_submit_time_validation", VK_LAYER_SETTING_TYPE_BOOL32_EXT, 1,
       &on},
      {kValidationLayer, "syncval_shader_accesses_heuristic", VK_LAYER_SETTING_TYPE_BOOL32_EXT, 1,
       &on},
  }};
  VkLayerSettingsCreateInfoEXT info = {VK_STRUCTURE_TYPE_LAYER_SETTINGS_CREATE_INFO_EXT, nullptr,
                                       uint32_t(settings.size()), settings.data()};
  SyncLayerSettings() = default;
  SyncLayerSettings(const SyncLayerSettings&) = delete;  // info points into this object
};
#endif

// `want_debug_utils`: names and labels asked for; the extension is enabled
// for them where available, and always with validation (its messenger).
// *debug_utils: whether names and labels can be used.
VkInstance create_instance(bool validate, bool want_debug_utils,
                           const std::vector<const char*>& extra_extensions, bool* debug_utils) {
  uint32_t loader_version = VK_API_VERSION_1_0;
  VK_CHECK(vkEnumerateInstanceVersion(&loader_version));
  if (loader_version < VK_API_VERSION_1_3)
    throw std::runtime_error("create_device: the Vulkan loader supports " +
                             version_string(loader_version) + "; shafts needs Vulkan 1.3");

  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  std::vector<VkExtensionProperties> available = instance_extensions(nullptr);
  bool layer_settings = false;  // the layer takes VK_EXT_layer_settings
  if (validate) {
    uint32_t count = 0;
    VK_CHECK(vkEnumerateInstanceLayerProperties(&count, nullptr));
    std::vector<VkLayerProperties> props(count);
    VK_CHECK(vkEnumerateInstanceLayerProperties(&count, props.data()));
    bool found = false;
    for (const auto& p : props) found = found || std::strcmp(p.layerName, kValidationLayer) == 0;
    if (!found)
      throw std::runtime_error(
          std::string("create_device: validation was asked for (--validate or SHAFTS_VALIDATE=1) "
                      "but ") +
          kValidationLayer + " is not installed (Debian: apt install vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    std::vector<VkExtensionProperties> layer_ext = instance_extensions(kValidationLayer);
#ifdef VK_EXT_layer_settings
    layer_settings = contains(layer_ext, VK_EXT_LAYER_SETTINGS_EXTENSION_NAME);
    if (layer_settings) extensions.push_back(VK_EXT_LAYER_SETTINGS_EXTENSION_NAME);
#endif
    if (!layer_settings) enable_submit_time_sync_validation();
    if (!contains(layer_ext, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME))
      throw std::runtime_error(std::string("create_device: ") + kValidationLayer + " lacks " +
                               VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME +
                               " (needed to turn on synchronization validation)");
    extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
    available.insert(available.end(), layer_ext.begin(), layer_ext.end());
  }
  // Debug utils also without validation: object names and labels help
  // captures (RenderDoc), and cost nothing when no tool listens.
  const bool available_debug_utils = contains(available, VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (validate && !available_debug_utils)
    throw std::runtime_error("create_device: validation needs VK_EXT_debug_utils, not available");
  *debug_utils = want_debug_utils && available_debug_utils;
  if (validate || *debug_utils) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  for (const char* e : extra_extensions) {
    if (!contains(available, e))
      throw std::runtime_error(std::string("create_device: instance extension ") + e +
                               " is not available");
    if (std::find_if(extensions.begin(), extensions.end(),
                     [&](const char* x) { return std::strcmp(x, e) == 0; }) == extensions.end())
      extensions.push_back(e);
  }

  VkApplicationInfo app = {VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "shafts";
  app.pEngineName = "shafts";
  app.apiVersion = VK_API_VERSION_1_3;

  VkInstanceCreateInfo info = {VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  info.enabledLayerCount = uint32_t(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = uint32_t(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();

  // Synchronization validation is off by default in the layer; the whole
  // point of validating here is to catch missing render graph barriers.
  VkValidationFeatureEnableEXT enables[] = {
      VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT features = {VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = enables;
  // Chained messenger: also catches messages from vkCreateInstance and
  // vkDestroyInstance, which the real messenger does not live to see.
  VkDebugUtilsMessengerCreateInfoEXT chained = messenger_info();
  if (validate) {
    chained.pNext = &features;
    info.pNext = &chained;
  }
#ifdef VK_EXT_layer_settings
  SyncLayerSettings sync_settings;
  if (layer_settings) {
    sync_settings.info.pNext = info.pNext;
    info.pNext = &sync_settings.info;
  }
#endif
  VkInstance instance = VK_NULL_HANDLE;
  VK_CHECK(vkCreateInstance(&info, nullptr, &instance));
  return instance;
}

}  // namespace

int validation_message_count() { return g_validation_messages.load(std::memory_order_relaxed); }

void set_validation_messages_expected(bool expected) { g_validation_expected = expected; }

std::vector<ValidationMessage> validation_messages_since(int count) {
  std::lock_guard<std::mutex> lock(g_validation_log_mutex);
  const size_t from = std::min(g_validation_log.size(), size_t(std::max(count, 0)));
  return {g_validation_log.begin() + std::ptrdiff_t(from), g_validation_log.end()};
}

std::vector<std::string> list_devices() {
  bool debug_utils = false;
  VkInstance instance = create_instance(false, false, {}, &debug_utils);
  std::vector<std::string> out;
  try {
    std::vector<VkPhysicalDevice> devices = physical_devices(instance);
    for (uint32_t i = 0; i < devices.size(); ++i) {
      std::string line = describe(i, devices[i]);
      std::string why = unsupported_reason(devices[i], false);
      if (!why.empty()) line += " - unsupported: " + why;
      out.push_back(line);
    }
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return out;
}

namespace {

VkPhysicalDevice pick_physical(VkInstance instance, const DeviceOptions& options) {
  std::vector<VkPhysicalDevice> devices = physical_devices(instance);
  std::string listing;
  std::vector<std::string> reasons;
  for (uint32_t i = 0; i < devices.size(); ++i) {
    reasons.push_back(unsupported_reason(devices[i], options.swapchain));
    listing += "\n  " + describe(i, devices[i]) +
               (reasons.back().empty() ? "" : " - unsupported: " + reasons.back());
  }
  if (devices.empty())
    throw std::runtime_error(
        "create_device: no Vulkan device found (is a driver installed? "
        "Debian: mesa-vulkan-drivers provides llvmpipe)");

  const std::string& sel = options.selector;
  auto fail = [&](const std::string& why) -> VkPhysicalDevice {
    throw std::runtime_error("create_device: " + why + "; devices:" + listing);
  };
  if (sel.empty()) {
    int best = -1, best_rank = -1;
    for (uint32_t i = 0; i < devices.size(); ++i) {
      VkPhysicalDeviceProperties p;
      vkGetPhysicalDeviceProperties(devices[i], &p);
      if (reasons[i].empty() && type_rank(p.deviceType) > best_rank) {
        best = int(i);
        best_rank = type_rank(p.deviceType);
      }
    }
    if (best < 0) return fail("no device supports what shafts needs");
    return devices[best];
  }
  if (std::all_of(sel.begin(), sel.end(), [](char c) { return std::isdigit((unsigned char)c); })) {
    size_t index = std::stoul(sel);
    if (index >= devices.size()) return fail("device index " + sel + " out of range");
    if (!reasons[index].empty())
      return fail("device " + sel + " is unsupported: " + reasons[index]);
    return devices[index];
  }
  std::string rejected;
  for (uint32_t i = 0; i < devices.size(); ++i) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(devices[i], &p);
    if (lower(p.deviceName).find(lower(sel)) == std::string::npos) continue;
    if (reasons[i].empty()) return devices[i];
    rejected = std::string(p.deviceName) + " is unsupported: " + reasons[i];
  }
  return fail(rejected.empty() ? "no device name contains \"" + sel + "\"" : rejected);
}

VkSampler create_sampler(Device& d, VkFilter filter, bool compare, const char* name) {
  VkSamplerCreateInfo info = {VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  info.magFilter = filter;
  info.minFilter = filter;
  info.mipmapMode =
      filter == VK_FILTER_LINEAR ? VK_SAMPLER_MIPMAP_MODE_LINEAR : VK_SAMPLER_MIPMAP_MODE_NEAREST;
  VkSamplerAddressMode mode =
      compare ? VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER : VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  info.addressModeU = info.addressModeV = info.addressModeW = mode;
  info.anisotropyEnable = VK_FALSE;  // samplerAnisotropy is not enabled
  info.compareEnable = compare;
  info.compareOp = compare ? VK_COMPARE_OP_LESS_OR_EQUAL : VK_COMPARE_OP_ALWAYS;
  info.maxLod = VK_LOD_CLAMP_NONE;
  info.borderColor = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE;
  VkSampler sampler = VK_NULL_HANDLE;
  VK_CHECK(vkCreateSampler(d.device, &info, nullptr, &sampler));
  set_debug_name(d, sampler, name);
  return sampler;
}

}  // namespace

std::unique_ptr<Device> create_device(const DeviceOptions& options) {
  auto d = std::make_unique<Device>();
  d->validation = options.validate || env_validate();
  try {
    d->masked = options.without | environment_capability_mask();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("create_device: ") + e.what());
  }
  auto masked = [&](Capability c) { return (d->masked & capability_bit(c)) != 0; };
  d->instance = create_instance(d->validation, !masked(Capability::DebugUtils),
                                options.instance_extensions, &d->debug_utils);
  // From here on ~Device cleans up whatever exists if something throws.

  if (d->debug_utils) {
    auto proc = [&](const char* name) { return vkGetInstanceProcAddr(d->instance, name); };
    d->vkSetDebugUtilsObjectNameEXT =
        reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(proc("vkSetDebugUtilsObjectNameEXT"));
    d->vkCmdBeginDebugUtilsLabelEXT =
        reinterpret_cast<PFN_vkCmdBeginDebugUtilsLabelEXT>(proc("vkCmdBeginDebugUtilsLabelEXT"));
    d->vkCmdEndDebugUtilsLabelEXT =
        reinterpret_cast<PFN_vkCmdEndDebugUtilsLabelEXT>(proc("vkCmdEndDebugUtilsLabelEXT"));
    d->vkCmdInsertDebugUtilsLabelEXT =
        reinterpret_cast<PFN_vkCmdInsertDebugUtilsLabelEXT>(proc("vkCmdInsertDebugUtilsLabelEXT"));
  }
  if (d->validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(d->instance, "vkCreateDebugUtilsMessengerEXT"));
    VkDebugUtilsMessengerCreateInfoEXT info = messenger_info();
    VK_CHECK(create(d->instance, &info, nullptr, &d->messenger));
  }

  d->physical = pick_physical(d->instance, options);
  vkGetPhysicalDeviceProperties(d->physical, &d->properties);
  vkGetPhysicalDeviceMemoryProperties(d->physical, &d->memory_properties);
  d->queue_family = find_queue_family(d->physical);
  {
    uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d->physical, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(d->physical, &count, families.data());
    d->timestamp_valid_bits =
        masked(Capability::Timestamps) ? 0 : families[d->queue_family].timestampValidBits;
  }

  // Enable exactly what is used (unsupported_reason checked the required ones).
  SupportedFeatures supported;
  query_features(d->physical, supported);
  SupportedFeatures enable;
  // Optional features: enabled where supported and not masked.
  auto unless_masked = [&](VkBool32 supported_feature, Capability c) {
    return masked(c) ? VK_FALSE : supported_feature;
  };
  enable.f10.features.depthClamp =
      unless_masked(supported.f10.features.depthClamp, Capability::DepthClamp);  // shadow map
  enable.f10.features.samplerAnisotropy = VK_FALSE;
  enable.f12.hostQueryReset = VK_TRUE;  // GpuTimer may reset from the host
  enable.f12.separateDepthStencilLayouts =
      VK_TRUE;                            // depth-only layouts in engine/graph/access.cpp
  enable.f13.synchronization2 = VK_TRUE;  // every barrier is a *2 barrier
  enable.f13.maintenance4 = VK_TRUE;      // LocalSizeId in glslang's SPIR-V 1.6
  d->depth_clamp = enable.f10.features.depthClamp;
  // Per-pass fragment counters (GpuTimer), optional: without them the bench
  // reports no counts, and nothing else changes.
  enable.f10.features.pipelineStatisticsQuery =
      unless_masked(supported.f10.features.pipelineStatisticsQuery, Capability::PipelineStatistics);
  enable.f10.features.occlusionQueryPrecise =
      unless_masked(supported.f10.features.occlusionQueryPrecise, Capability::OcclusionPrecise);
  d->pipeline_statistics = enable.f10.features.pipelineStatisticsQuery;
  d->occlusion_precise = enable.f10.features.occlusionQueryPrecise;
  enable.f10.pNext = &enable.f12;
  enable.f12.pNext = &enable.f13;

  std::vector<const char*> extensions = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
  if (options.swapchain) extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  // Optional: the shaft slices' cull mask writes each pixel's first
  // shadowed slice as its stencil value (passes/shafts_cull.h). Without it
  // the mask culls by depth only, which keeps the image and drops fewer
  // fragments.
  d->shader_stencil_export =
      !masked(Capability::ShaderStencilExport) &&
      has_device_extension(d->physical, VK_EXT_SHADER_STENCIL_EXPORT_EXTENSION_NAME);
  if (d->shader_stencil_export) extensions.push_back(VK_EXT_SHADER_STENCIL_EXPORT_EXTENSION_NAME);

  float priority = 1.f;
  VkDeviceQueueCreateInfo queue = {VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue.queueFamilyIndex = d->queue_family;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;

  VkDeviceCreateInfo info = {VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &enable.f10};
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queue;
  info.enabledExtensionCount = uint32_t(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  VK_CHECK(vkCreateDevice(d->physical, &info, nullptr, &d->device));
  set_debug_name(*d, VK_OBJECT_TYPE_DEVICE, uint64_t(d->device), "shafts device");

  d->vkCmdPushDescriptorSetKHR = reinterpret_cast<PFN_vkCmdPushDescriptorSetKHR>(
      vkGetDeviceProcAddr(d->device, "vkCmdPushDescriptorSetKHR"));
  if (!d->vkCmdPushDescriptorSetKHR)
    throw std::runtime_error("create_device: vkCmdPushDescriptorSetKHR not found");

  vkGetDeviceQueue(d->device, d->queue_family, 0, &d->queue);
  set_debug_name(*d, d->queue, "main queue");

  VkCommandPoolCreateInfo pool = {VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool.queueFamilyIndex = d->queue_family;
  VK_CHECK(vkCreateCommandPool(d->device, &pool, nullptr, &d->command_pool));
  set_debug_name(*d, d->command_pool, "main command pool");

  d->linear_clamp = create_sampler(*d, VK_FILTER_LINEAR, false, "linear_clamp");
  d->nearest_clamp = create_sampler(*d, VK_FILTER_NEAREST, false, "nearest_clamp");
  d->shadow_compare = create_sampler(*d, VK_FILTER_LINEAR, true, "shadow_compare");
  d->shadow_compare_nearest = create_sampler(*d, VK_FILTER_NEAREST, true, "shadow_compare_nearest");
  return d;
}

Device::~Device() { destroy_device(*this); }

void destroy_device(Device& d) {
  if (d.device) {
    vkDeviceWaitIdle(d.device);  // no throw: this runs from a destructor
    for (auto& f : d.framebuffers) vkDestroyFramebuffer(d.device, f.framebuffer, nullptr);
    d.framebuffers.clear();
    for (auto& r : d.render_passes) vkDestroyRenderPass(d.device, r.pass, nullptr);
    d.render_passes.clear();
    for (VkSampler* s :
         {&d.linear_clamp, &d.nearest_clamp, &d.shadow_compare, &d.shadow_compare_nearest}) {
      vkDestroySampler(d.device, *s, nullptr);
      *s = VK_NULL_HANDLE;
    }
    vkDestroyCommandPool(d.device, d.command_pool, nullptr);
    d.command_pool = VK_NULL_HANDLE;
    vkDestroyDevice(d.device, nullptr);
    d.device = VK_NULL_HANDLE;
    d.queue = VK_NULL_HANDLE;
  }
  if (d.messenger) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(d.instance, "vkDestroyDebugUtilsMessengerEXT"));
    destroy(d.instance, d.messenger, nullptr);
    d.messenger = VK_NULL_HANDLE;
  }
  if (d.instance) {
    vkDestroyInstance(d.instance, nullptr);
    d.instance = VK_NULL_HANDLE;
  }
}

VkFormatFeatureFlags2 format_features(const Device& d, VkFormat format) {
  VkFormatProperties3 props3 = {VK_STRUCTURE_TYPE_FORMAT_PROPERTIES_3};
  VkFormatProperties2 props = {VK_STRUCTURE_TYPE_FORMAT_PROPERTIES_2, &props3};
  vkGetPhysicalDeviceFormatProperties2(d.physical, format, &props);
  return props3.optimalTilingFeatures;
}

void set_debug_name(const Device& d, VkObjectType type, uint64_t handle, const char* name) {
  if (!d.vkSetDebugUtilsObjectNameEXT || !d.device || !handle) return;
  VkDebugUtilsObjectNameInfoEXT info = {VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
  info.objectType = type;
  info.objectHandle = handle;
  info.pObjectName = name;
  VK_CHECK(d.vkSetDebugUtilsObjectNameEXT(d.device, &info));
}

#define SHAFTS_NAME_OVERLOAD(Type, ObjectType)                               \
  void set_debug_name(const Device& d, Type object, const char* name) {      \
    set_debug_name(d, ObjectType, reinterpret_cast<uint64_t>(object), name); \
  }
SHAFTS_NAME_OVERLOAD(VkImage, VK_OBJECT_TYPE_IMAGE)
SHAFTS_NAME_OVERLOAD(VkImageView, VK_OBJECT_TYPE_IMAGE_VIEW)
SHAFTS_NAME_OVERLOAD(VkBuffer, VK_OBJECT_TYPE_BUFFER)
SHAFTS_NAME_OVERLOAD(VkDeviceMemory, VK_OBJECT_TYPE_DEVICE_MEMORY)
SHAFTS_NAME_OVERLOAD(VkPipeline, VK_OBJECT_TYPE_PIPELINE)
SHAFTS_NAME_OVERLOAD(VkPipelineLayout, VK_OBJECT_TYPE_PIPELINE_LAYOUT)
SHAFTS_NAME_OVERLOAD(VkDescriptorSetLayout, VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT)
SHAFTS_NAME_OVERLOAD(VkShaderModule, VK_OBJECT_TYPE_SHADER_MODULE)
SHAFTS_NAME_OVERLOAD(VkSampler, VK_OBJECT_TYPE_SAMPLER)
SHAFTS_NAME_OVERLOAD(VkRenderPass, VK_OBJECT_TYPE_RENDER_PASS)
SHAFTS_NAME_OVERLOAD(VkFramebuffer, VK_OBJECT_TYPE_FRAMEBUFFER)
SHAFTS_NAME_OVERLOAD(VkQueryPool, VK_OBJECT_TYPE_QUERY_POOL)
SHAFTS_NAME_OVERLOAD(VkCommandPool, VK_OBJECT_TYPE_COMMAND_POOL)
SHAFTS_NAME_OVERLOAD(VkCommandBuffer, VK_OBJECT_TYPE_COMMAND_BUFFER)
SHAFTS_NAME_OVERLOAD(VkFence, VK_OBJECT_TYPE_FENCE)
SHAFTS_NAME_OVERLOAD(VkSemaphore, VK_OBJECT_TYPE_SEMAPHORE)
SHAFTS_NAME_OVERLOAD(VkQueue, VK_OBJECT_TYPE_QUEUE)
#undef SHAFTS_NAME_OVERLOAD

void begin_label(const Device& d, VkCommandBuffer cmd, const char* name) {
  if (!d.vkCmdBeginDebugUtilsLabelEXT) return;
  VkDebugUtilsLabelEXT label = {VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
  label.pLabelName = name;
  d.vkCmdBeginDebugUtilsLabelEXT(cmd, &label);
}

void end_label(const Device& d, VkCommandBuffer cmd) {
  if (d.vkCmdEndDebugUtilsLabelEXT) d.vkCmdEndDebugUtilsLabelEXT(cmd);
}

VkCommandBuffer begin_commands(const Device& d) {
  VkCommandBufferAllocateInfo alloc = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = d.command_pool;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VK_CHECK(vkAllocateCommandBuffers(d.device, &alloc, &cmd));
  set_debug_name(d, cmd, "one-shot commands");
  VkCommandBufferBeginInfo begin = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(cmd, &begin));
  return cmd;
}

void submit_and_wait(const Device& d, VkCommandBuffer cmd, const SubmitSemaphores& semaphores) {
  VK_CHECK(vkEndCommandBuffer(cmd));
  VkFenceCreateInfo fence_info = {VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence = VK_NULL_HANDLE;
  VK_CHECK(vkCreateFence(d.device, &fence_info, nullptr, &fence));
  set_debug_name(d, fence, "one-shot fence");
  VkCommandBufferSubmitInfo cmd_info = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
  cmd_info.commandBuffer = cmd;
  VkSemaphoreSubmitInfo wait = {VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
  wait.semaphore = semaphores.wait;
  wait.stageMask = semaphores.wait_stages;
  VkSemaphoreSubmitInfo signal = {VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
  signal.semaphore = semaphores.signal;
  signal.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
  VkSubmitInfo2 submit = {VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
  submit.waitSemaphoreInfoCount = semaphores.wait ? 1 : 0;
  submit.pWaitSemaphoreInfos = &wait;
  submit.commandBufferInfoCount = 1;
  submit.pCommandBufferInfos = &cmd_info;
  submit.signalSemaphoreInfoCount = semaphores.signal ? 1 : 0;
  submit.pSignalSemaphoreInfos = &signal;
  // Clean up before reporting a failure, so a lost device leaks nothing more.
  VkResult submitted = vkQueueSubmit2(d.queue, 1, &submit, fence);
  VkResult waited = submitted == VK_SUCCESS
                        ? vkWaitForFences(d.device, 1, &fence, VK_TRUE, UINT64_MAX)
                        : VK_SUCCESS;
  vkDestroyFence(d.device, fence, nullptr);
  vkFreeCommandBuffers(d.device, d.command_pool, 1, &cmd);
  vk_check(submitted, "vkQueueSubmit2", __FILE__, __LINE__);
  vk_check(waited, "vkWaitForFences", __FILE__, __LINE__);
}

void invalidate_framebuffers(Device& d, VkImageView view) {
  // A view handle can be reused after destruction, so a cache keyed by
  // handles must forget every framebuffer that names a destroyed view.
  std::erase_if(d.framebuffers, [&](const CachedFramebuffer& f) {
    if (std::find(f.views.begin(), f.views.end(), view) == f.views.end()) return false;
    vkDestroyFramebuffer(d.device, f.framebuffer, nullptr);
    return true;
  });
}

}  // namespace shafts
