// Turns a compiled render graph into Vulkan commands: the planned barriers
// (vkCmdPipelineBarrier2), a debug label and a GPU timestamp pair around each
// pass, and for graphics passes a VkRenderPass begun with the pass's
// attachments. Graphics passes use classic render passes, not dynamic
// rendering, so that Debian 12's synchronization validation (1.3.239) sees
// hazards between passes (it misses them inside vkCmdBeginRendering).
#pragma once
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/vk/device.h"
#include "engine/vk/pipelines.h"
#include "engine/vk/resources.h"

namespace shafts {

struct GpuTimer;

// The physical images behind a compiled graph. Transient images are created
// here and kept across frames while their description stays the same;
// imported images belong to the caller and are bound by id. Images the plan
// places in shared blocks (CompiledGraph::blocks) are kept as one set with
// their blocks, while the whole memory plan stays the same.
struct ImagePool {
  struct Entry {
    Image image;
    std::string key;  // name, format, extent, layers, usage
  };
  std::map<std::string, Entry> transient;  // by image name, memory of their own
  std::map<std::string, Image> aliased;    // by image name, bound into `blocks`
  std::vector<VkDeviceMemory> blocks;
  std::string aliased_key;  // every aliased image's key, block and offset, every block's size
  std::map<uint32_t, Image*> bound;           // image id -> physical image for this frame
  std::map<uint32_t, const Buffer*> buffers;  // imported buffer id -> the caller's buffer
};

// The device's memory requirements of a graph image as prepare_images will
// create it (for CompileOptions::memory).
MemoryQuery device_memory_query(const Device& d);

// The image a graph image needs: its description at the plan's extent and
// layers, with the usage its uses in the plan derive (and a copy out, so that
// any image can be read back). Transient images and the renderer's
// persistent ones are made from it.
ImageCreateInfo graph_image_info(const ImageDesc& desc, const PhysicalImage& ph);

// Creates (or reuses) every transient image of `c` and binds the imported
// ones; `imports` maps image ids of imported images to the caller's images,
// `buffer_imports` the ids of imported buffers (Graph::import_buffer) to the
// caller's buffers, each made with the usage its reads need.
// The device's memory peak (Device::memory_peak) is restarted once the
// previous frame's shared blocks that this frame does not reuse are
// released, before this frame's are allocated: it then counts what this
// frame holds and allocates, not the memory it takes over from a frame of
// another configuration (the bench's peak column).
void prepare_images(Device& d, const Graph& g, const CompiledGraph& c, ImagePool& pool,
                    const std::map<uint32_t, Image*>& imports,
                    const std::map<uint32_t, const Buffer*>& buffer_imports = {});
void destroy_pool(Device& d, ImagePool& pool);

// Pipelines are made on first use by the pass that needs them, keyed by name,
// so declaring a frame needs no device at all.
struct PipelineCache {
  std::map<std::string, Pipeline> by_name;
};
void destroy_pipelines(Device& d, PipelineCache& cache);

struct PassContext {
  Device& device;
  PipelineCache& pipelines;
  const Buffer& uniforms;  // gpu::FrameUniforms, set 0 binding 0 of every pass
  VkCommandBuffer cmd;
  const Graph& graph;
  const CompiledGraph& plan;
  const ImagePool& pool;
  uint32_t pass;            // index into graph.passes()
  VkExtent2D extent{0, 0};  // attachment extent (graphics) or output extent
  VkRenderPass render_pass = VK_NULL_HANDLE;
  const Image& image(ImageHandle h) const;
  const Buffer& buffer(BufferHandle h) const;  // an imported buffer the pass reads
  VkImageLayout layout(ImageHandle h) const;   // the layout the plan put the image in for this pass
  // The cached pipeline `name`, made by `make` the first time.
  const Pipeline& pipeline(const std::string& name, const std::function<Pipeline(Device&)>& make);
};

struct RecordOptions {
  GpuTimer* timer = nullptr;
  // With a timer: also count each graphics pass's triangles and fragments
  // (GpuTimer::begin_counters). Off by default, so timed frames are recorded
  // as they were before counters existed (llvmpipe builds fragment-shader
  // variants that count while an occlusion query is active).
  bool counters = false;
  // Test hook: leave out barrier `barrier` before the pass at position `position`
  // of the plan, to show that synchronization validation notices.
  std::optional<std::pair<uint32_t, uint32_t>> drop_barrier;
  // Read every image back after the frame (RenderResult::intermediates).
  bool read_back_intermediates = false;
};

void record_graph(Device& d, PipelineCache& pipelines, const Buffer& uniforms, const Graph& g,
                  const CompiledGraph& c, const ImagePool& pool, VkCommandBuffer cmd,
                  const RecordOptions& options = {});

// Every image of a recorded frame, read back after it completed, for
// `render --dump-intermediates`: named after the pass that last wrote it.
struct IntermediateImage {
  std::string file_stem;  // "03_terrain_hdr" (position of the writing pass, pass, image)
  uint32_t width = 0, height = 0;
  std::vector<float> rgba;  // 4 floats per texel (depth and one-channel formats in r)
};
// Reads each kept 2D image (each layer of a layered one) in the state the plan
// left it in; 3D images are skipped (they would need a slice choice).
std::vector<IntermediateImage> read_back_images(Device& d, const Graph& g, const CompiledGraph& c,
                                                const ImagePool& pool);

// The image usage flags a graph image needs, as planned (for persistent imports).
VkImageUsageFlags planned_usage(const CompiledGraph& c, ImageHandle h);

}  // namespace shafts
