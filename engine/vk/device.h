// The Vulkan instance, device, queue and the few objects every pass shares
// (command pool, samplers, render pass and framebuffer caches). One graphics +
// compute queue: the renderer is a chain of passes on one queue, synchronised
// only by the render graph's barriers.
#pragma once
#include <vulkan/vulkan_core.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace shafts {

// The optional capabilities the code branches on: each is enabled where the
// device has it, and each can be masked (DeviceOptions::without,
// `--device-without`, SHAFTS_DEVICE_WITHOUT) so that its fallback runs on a
// device that has it. tests/capabilities_test.cpp fails when a flag of
// Device has no row in capability_table().
enum class Capability : uint32_t {
  ShaderStencilExport,
  DepthClamp,
  PipelineStatistics,
  OcclusionPrecise,
  DebugUtils,
  Timestamps,
  Count,  // not a capability: the number of them
};
using CapabilityMask = uint32_t;  // bit i: Capability(i)
constexpr CapabilityMask capability_bit(Capability c) { return CapabilityMask(1) << uint32_t(c); }
constexpr CapabilityMask kAllCapabilities = capability_bit(Capability::Count) - 1;

struct CapabilityInfo {
  Capability capability;
  const char* name;          // as --device-without and SHAFTS_DEVICE_WITHOUT take it
  const char* device_field;  // the member of Device that says whether it is there
  const char* gates;         // what uses it, and what runs without it
  const char* masked;        // what the mask does
};
// One row per Capability, in enum order.
std::span<const CapabilityInfo> capability_table();

// "NAME,NAME,...", or "all" for every capability; "" for none. Throws
// std::invalid_argument with one line that names `source` and lists the
// known names when a name is unknown.
CapabilityMask parse_capability_mask(std::string_view list, std::string_view source);
// What SHAFTS_DEVICE_WITHOUT masks (unset or empty: nothing); throws as above.
CapabilityMask environment_capability_mask();
// "depth_clamp,timestamps" for a mask; "" for none.
std::string capability_names(CapabilityMask mask);

struct DeviceOptions {
  bool validate = false;   // also on when the environment has SHAFTS_VALIDATE=1
  std::string selector;    // "": prefer a real GPU (discrete > integrated > virtual > CPU);
                           // else an index into list_devices() or a case-insensitive
                           // substring of the device name
  bool swapchain = false;  // enable VK_KHR_swapchain (the caller checks present support
                           // of `queue_family` on its surface)
  std::vector<const char*> instance_extensions;  // e.g. the window system's surface extensions
  // Capabilities to treat as absent: not enabled, their flags false (also
  // those SHAFTS_DEVICE_WITHOUT names).
  CapabilityMask without = 0;
};

// One attachment of a render pass (engine/vk/pipelines.h). Declared here because
// the Device owns the cache of render passes.
struct RenderPassAttachment {
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkAttachmentLoadOp load = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  // initialLayout = subpass layout = finalLayout: the render pass does no
  // layout transition; the render graph's barriers do them all.
  VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
  // STORE, or NONE for a read-only attachment (an Access that does not
  // write): a STORE of an attachment the pass only reads still counts as a
  // write at the end of the pass for synchronization, with no barrier the
  // graph knows to make. It showed when a transient image took over the
  // bytes of the shafts' cull mask (passes/shafts_cull.h), read-only in the
  // slice pass: WRITE_AFTER_WRITE against that store.
  VkAttachmentStoreOp store = VK_ATTACHMENT_STORE_OP_STORE;
  bool operator==(const RenderPassAttachment&) const = default;
};

struct CachedRenderPass {
  std::vector<RenderPassAttachment> colors;
  std::optional<RenderPassAttachment> depth;
  VkRenderPass pass = VK_NULL_HANDLE;
};

struct CachedFramebuffer {
  VkRenderPass pass = VK_NULL_HANDLE;
  std::vector<VkImageView> views;
  uint32_t width = 0, height = 0;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;
};

struct Device {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;  // only with validation
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties properties = {};
  VkPhysicalDeviceMemoryProperties memory_properties = {};
  VkDevice device = VK_NULL_HANDLE;
  uint32_t queue_family = 0;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t timestamp_valid_bits = 0;            // of queue_family; 0: no timestamps
  VkCommandPool command_pool = VK_NULL_HANDLE;  // RESET_COMMAND_BUFFER, for queue_family
  VkSampler linear_clamp = VK_NULL_HANDLE;
  VkSampler nearest_clamp = VK_NULL_HANDLE;
  // Shadow-map lookups: compare LESS_OR_EQUAL (lit when the reference depth is
  // not behind the stored one), linear (2x2 PCF in hardware), and outside the
  // map clamps to a white border = depth 1 = lit.
  VkSampler shadow_compare = VK_NULL_HANDLE;
  // The same compare with nearest filtering: one texel per lookup, for
  // filters that compare each texel with its own reference depth (the
  // terrain's receiver-plane PCF, glsl/terrain.frag).
  VkSampler shadow_compare_nearest = VK_NULL_HANDLE;
  bool validation = false;
  // The optional capabilities (capability_table(); timestamps are
  // timestamp_valid_bits above): false where the device lacks one or it is
  // masked (`masked`).
  CapabilityMask masked = 0;
  bool depth_clamp = false;            // the feature was supported and is enabled
  bool shader_stencil_export = false;  // VK_EXT_shader_stencil_export is enabled
  // Query features, enabled where supported (GpuTimer's per-pass counters):
  // pipeline-statistics queries, and occlusion queries that count samples
  // exactly (VK_QUERY_CONTROL_PRECISE_BIT) rather than only "any passed".
  bool pipeline_statistics = false;
  bool occlusion_precise = false;
  bool debug_utils = false;  // VK_EXT_debug_utils present: names and labels work

  // Extension entry points (not exported by the loader).
  PFN_vkCmdPushDescriptorSetKHR vkCmdPushDescriptorSetKHR = nullptr;
  PFN_vkSetDebugUtilsObjectNameEXT vkSetDebugUtilsObjectNameEXT = nullptr;
  PFN_vkCmdBeginDebugUtilsLabelEXT vkCmdBeginDebugUtilsLabelEXT = nullptr;
  PFN_vkCmdEndDebugUtilsLabelEXT vkCmdEndDebugUtilsLabelEXT = nullptr;
  PFN_vkCmdInsertDebugUtilsLabelEXT vkCmdInsertDebugUtilsLabelEXT = nullptr;

  // Caches (engine/vk/pipelines.cpp); counts are small, so plain vectors.
  std::vector<CachedRenderPass> render_passes;
  std::vector<CachedFramebuffer> framebuffers;  // get_framebuffer (engine/vk/pipelines.h)

  // Device memory accounting (engine/vk/resources.cpp): every allocation made
  // through allocate_memory is counted; the bench reports the peak.
  VkDeviceSize memory_current = 0, memory_peak = 0;
  std::vector<std::pair<VkDeviceMemory, VkDeviceSize>> allocations;

  Device() = default;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;
  ~Device();  // destroy_device
};

// Whether `device` has `capability` (enabled and not masked).
bool has_capability(const Device& device, Capability capability);

// Throws std::runtime_error with a clear message when no device fits (the
// message lists the devices and why each was rejected), when validation is
// asked for and the layer is missing, or when a required feature is missing.
std::unique_ptr<Device> create_device(const DeviceOptions& options);
// Waits for the device to be idle and destroys what create_device made
// (idempotent). Resources made with engine/vk/resources.h must be destroyed first:
// the validation layer reports leaks at vkDestroyDevice.
void destroy_device(Device& device);

// "0: llvmpipe (LLVM 15.0.6, 256 bits) [cpu] Vulkan 1.3.230, driver Mesa 22.3.6", one
// per physical device, with " - unsupported: <why>" for those create_device rejects.
std::vector<std::string> list_devices();

// Validation-layer messages (warnings and errors) seen by this process, over
// every Device. Tests compare it before and after; the app picks exit codes.
int validation_message_count();
// For tests that break a rule on purpose: while set, messages are still
// counted but printed as "validation (expected): ...", so a log of a passing
// run shows no bare "validation:" line.
void set_validation_messages_expected(bool expected);
// One validation message: the layer's id ("SYNC-HAZARD-READ-AFTER-WRITE") and
// its text, which names the objects by their debug names.
struct ValidationMessage {
  std::string id;
  std::string text;
};
// The messages after the first `count` (a validation_message_count() taken
// before): what a negative test checks for the hazard it made.
std::vector<ValidationMessage> validation_messages_since(int count);

// Optimal-tiling features of a format (VkFormatProperties3, 64-bit flags).
VkFormatFeatureFlags2 format_features(const Device& device, VkFormat format);

// Debug-utils names (shown by the validation layer and RenderDoc). No-ops
// without VK_EXT_debug_utils. The typed overloads rely on non-dispatchable
// handles being distinct pointer types (64-bit builds).
void set_debug_name(const Device& device, VkObjectType type, uint64_t handle, const char* name);
void set_debug_name(const Device& device, VkImage object, const char* name);
void set_debug_name(const Device& device, VkImageView object, const char* name);
void set_debug_name(const Device& device, VkBuffer object, const char* name);
void set_debug_name(const Device& device, VkDeviceMemory object, const char* name);
void set_debug_name(const Device& device, VkPipeline object, const char* name);
void set_debug_name(const Device& device, VkPipelineLayout object, const char* name);
void set_debug_name(const Device& device, VkDescriptorSetLayout object, const char* name);
void set_debug_name(const Device& device, VkShaderModule object, const char* name);
void set_debug_name(const Device& device, VkSampler object, const char* name);
void set_debug_name(const Device& device, VkRenderPass object, const char* name);
void set_debug_name(const Device& device, VkFramebuffer object, const char* name);
void set_debug_name(const Device& device, VkQueryPool object, const char* name);
void set_debug_name(const Device& device, VkCommandPool object, const char* name);
void set_debug_name(const Device& device, VkCommandBuffer object, const char* name);
void set_debug_name(const Device& device, VkFence object, const char* name);
void set_debug_name(const Device& device, VkSemaphore object, const char* name);
void set_debug_name(const Device& device, VkQueue object, const char* name);

void begin_label(const Device& device, VkCommandBuffer cmd, const char* name);
void end_label(const Device& device, VkCommandBuffer cmd);

// One-shot command buffers (uploads, readbacks, frames, tests):
// begin_commands allocates and begins one; submit_and_wait ends, submits,
// waits on a fence and frees it. The submit waits for `wait` at `wait_stages`
// and signals `signal` when they are set (a swapchain image's semaphores).
struct SubmitSemaphores {
  VkSemaphore wait = VK_NULL_HANDLE;
  VkPipelineStageFlags2 wait_stages = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
  VkSemaphore signal = VK_NULL_HANDLE;
};
VkCommandBuffer begin_commands(const Device& device);
void submit_and_wait(const Device& device, VkCommandBuffer cmd,
                     const SubmitSemaphores& semaphores = {});

// Destroys and forgets every cached framebuffer that uses `view` (destroy_image
// and the swapchain call it before they destroy a view).
void invalidate_framebuffers(Device& device, VkImageView view);

}  // namespace shafts
