// The render graph: images and passes are declared each frame, then compiled
// in named phases (validate, cull, order, lifetimes, allocate, alias, plan barriers) into a plan
// that engine/vk/record.cpp turns into Vulkan calls. Everything here is plain
// C++: it includes vulkan_core.h for enum values and links nothing, so every
// phase is unit-tested on the CPU (engine/graph/graph_test.cpp).
//
// Handles are versioned (Filament's idea): a write returns a new version of the
// image's handle, and using an older version after a newer one exists is a
// stale-handle error, so the data flow is explicit and ordering follows from it.
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/graph/access.h"

namespace shafts {

struct PassContext;  // engine/vk/record.h: command buffer, views, extent

struct ImageHandle {
  uint32_t id = UINT32_MAX;
  uint32_t version = 0;
  bool valid() const { return id != UINT32_MAX; }
  bool operator==(const ImageHandle&) const = default;
};

// An imported buffer (the terrain's mesh): made and filled by the caller
// before the frame, only read by its passes, bound by id when the frame is
// recorded, as imported images are.
struct BufferHandle {
  uint32_t id = UINT32_MAX;
  bool valid() const { return id != UINT32_MAX; }
  bool operator==(const BufferHandle&) const = default;
};

// A declared pass: its index into Graph::passes(), as a type of its own so
// that a pass is never confused with an image id, a count or a plan position.
struct PassId {
  uint32_t index = UINT32_MAX;
  bool operator==(const PassId&) const = default;
};

// How a colour attachment write starts: cleared to the write's ClearValue, or
// with undefined contents (every texel is then written, e.g. a full-screen
// pass). Depth attachment writes always clear.
enum class LoadOp : uint8_t { Clear, DontCare };

struct ImageExtent {
  enum class Kind : uint8_t { Absolute, OutputRelative };
  Kind kind = Kind::OutputRelative;
  uint32_t width = 0, height = 0, depth = 1;  // Absolute
  float scale_x = 1.f, scale_y = 1.f;         // OutputRelative
  static ImageExtent absolute(uint32_t w, uint32_t h, uint32_t d = 1) {
    return {Kind::Absolute, w, h, d, 1.f, 1.f};
  }
  static ImageExtent relative(float sx = 1.f, float sy = 1.f) {
    return {Kind::OutputRelative, 0, 0, 1, sx, sy};
  }
};

struct ImageDesc {
  std::string name;
  VkFormat format = VK_FORMAT_R16G16B16A16_SFLOAT;
  ImageExtent extent = ImageExtent::relative();
  uint32_t layers = 1;                  // array layers (a layered 2D image when > 1)
  VkImageType type = VK_IMAGE_TYPE_2D;  // VK_IMAGE_TYPE_3D: extent.depth is the depth
};

// The state an imported image is in when the frame starts, and whether its
// contents are meaningful (a persistent LUT from an earlier frame) or not.
struct ImportState {
  Access last_access = Access::None;  // None: layout UNDEFINED, contents undefined
  bool contents_valid = false;
};

enum class PassType : uint8_t { Compute, Graphics, Transfer };

struct ClearValue {
  float color[4] = {0, 0, 0, 0};
  float depth = 1.f;
};

struct ImageUse {
  ImageHandle image;  // the version used (for a write: the version written over)
  Access access = Access::None;
  ClearValue clear;             // for ColorAttachmentWrite / DepthAttachmentWrite (CLEAR)
  LoadOp load = LoadOp::Clear;  // ColorAttachmentWrite: how the pass starts
  uint32_t base_layer = 0, layer_count = UINT32_MAX;  // subresource range (UINT32_MAX: all)
};

struct BufferUse {
  BufferHandle buffer;
  Access access = Access::None;  // a buffer access (AccessInfo::buffer)
};

struct Pass {
  std::string name;
  PassType type = PassType::Compute;
  std::vector<ImageUse> uses;  // reads and writes, in declaration order
  std::vector<BufferUse> buffer_reads;
  std::vector<ImageHandle> outputs;  // versions this pass produced (parallel to its writes)
  std::function<void(PassContext&)> record;
  bool side_effect = false;  // never culled (e.g. writes a host buffer)
  // Whether the pass declared this version of the image: a version it reads,
  // writes over or produced.
  bool declares(ImageHandle h) const {
    for (const ImageUse& u : uses)
      if (u.image == h) return true;
    for (const ImageHandle& o : outputs)
      if (o == h) return true;
    return false;
  }
};

struct ImageNode {
  ImageDesc desc;
  bool imported = false;
  ImportState import_state;
  uint32_t latest_version = 0;
  std::optional<Access> export_access;  // exported: must be in this state at the end
  // The format the code declared, when a format override replaced it in desc.
  std::optional<VkFormat> declared_format;
};

// An imported buffer. Frames only read it, and the caller's upload made it
// visible to the reads' stages (engine/vk/resources.h, upload_buffer), so it
// needs no barriers and has no lifetime in the plan.
struct BufferNode {
  std::string name;
  uint64_t size = 0;  // bytes
};

// A format override (`--image-format NAME=FORMAT`): the image named `image`
// is created with `format` (a format name as parse_format reads it).
struct FormatOverride {
  std::string image;
  std::string format;
};

// What a device can do with a format; the CPU tests pass a fake.
using FormatFeatureQuery = std::function<VkFormatFeatureFlags2(VkFormat)>;

// What an image needs of memory: its size and alignment, and the memory type
// it will be allocated from (images share a block only with the same type).
struct ImageMemory {
  uint64_t size = 0, alignment = 1;
  uint32_t memory_type = 0;
};
struct PhysicalImage;
// The device's answer (vkGetDeviceImageMemoryRequirements) for an image as
// planned; without one, compile estimates (estimated_image_memory).
using MemoryQuery = std::function<ImageMemory(const ImageDesc&, const PhysicalImage&)>;

struct CompileOptions {
  FormatFeatureQuery formats;  // null: no device, format support is not checked
  MemoryQuery memory;          // null: estimated_image_memory
  // Transient images whose lifetimes do not overlap share memory (the alias
  // phase); off: each has its own, as a baseline to compare with.
  bool aliasing = true;
};

struct Barrier {
  uint32_t image = 0;  // image id
  VkImageLayout old_layout = VK_IMAGE_LAYOUT_UNDEFINED, new_layout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkPipelineStageFlags2 src_stages = 0, dst_stages = 0;
  VkAccessFlags2 src_access = 0, dst_access = 0;
  uint32_t base_layer = 0, layer_count = UINT32_MAX;
  bool operator==(const Barrier&) const = default;
};

struct PlannedPass {
  uint32_t pass = 0;              // index into Graph::passes()
  std::vector<Barrier> barriers;  // recorded before the pass
};

struct PhysicalImage {
  uint32_t image = 0;  // image id
  uint32_t width = 1, height = 1, depth = 1, layers = 1;
  VkImageUsageFlags usage = 0;
  // The lifetime: positions in CompiledGraph::order of the first and last pass
  // that use the image (order.size() for the end-of-frame export barriers).
  uint32_t first_use = 0, last_use = 0;
  ImageMemory memory;
  // Transient: neither imported nor exported, so its memory is free outside
  // its lifetime. Only transient images alias.
  bool transient = false;
  // With aliasing: the block (index into CompiledGraph::blocks) and the byte
  // offset in it; UINT32_MAX: memory of its own.
  uint32_t block = UINT32_MAX;
  uint64_t offset = 0;
};

// One VkDeviceMemory that transient images share (the alias phase).
struct MemoryBlock {
  uint32_t memory_type = 0;
  uint64_t size = 0;
  std::vector<uint32_t> images;  // image ids, by offset
};

struct CulledPass {
  uint32_t pass = 0;
  std::string reason;
};

struct CompiledGraph {
  uint32_t output_width = 0, output_height = 0;
  std::vector<PlannedPass> order;       // kept passes in execution order
  std::vector<Barrier> final_barriers;  // to the export states, after the last pass
  std::vector<CulledPass> culled;
  std::vector<uint32_t> culled_images;  // image ids no kept pass touches
  std::vector<PhysicalImage> images;    // one per kept image
  std::vector<MemoryBlock> blocks;      // empty with aliasing off
  bool aliasing = false;
  bool device_memory = false;  // sizes from the device (CompileOptions::memory), not estimated
  // The transient images' memory without aliasing (the sum of their sizes)
  // and with it (the sum of the blocks the packing gives, computed even when
  // aliasing is off, for comparison).
  uint64_t transient_bytes = 0, aliased_transient_bytes = 0;
  const PhysicalImage* physical(uint32_t image_id) const;
};

struct CompileError {
  std::string phase;    // "validate", ...
  std::string message;  // names the pass and the image
};

struct CompileResult {
  std::optional<CompiledGraph> graph;
  std::vector<CompileError> errors;
  bool ok() const { return graph.has_value(); }
  std::string error_text() const;
};

class Graph {
 public:
  explicit Graph(std::string name = "frame") : name_(std::move(name)) {}

  [[nodiscard]] ImageHandle create_image(ImageDesc desc);
  [[nodiscard]] ImageHandle import_image(ImageDesc desc, ImportState state);
  // The image (at this version) must be in `access`'s state when the frame ends.
  void export_image(ImageHandle h, Access access);

  [[nodiscard]] BufferHandle import_buffer(std::string name, uint64_t size);

  [[nodiscard]] PassId add_pass(std::string name, PassType type);
  // Reads buffer `b` in pass `p` (a buffer access). Returns b.
  BufferHandle read(PassId p, BufferHandle b, Access access);
  // Reads `h` in pass `p`. Returns h.
  ImageHandle read(PassId p, ImageHandle h, Access access, uint32_t base_layer = 0,
                   uint32_t layer_count = UINT32_MAX);
  // Writes `h` in pass `p` (an access with writes == true); returns the new version.
  [[nodiscard]] ImageHandle write(PassId p, ImageHandle h, Access access, ClearValue clear = {},
                                  LoadOp load = LoadOp::Clear);
  void set_record(PassId p, std::function<void(PassContext&)> fn);
  void set_side_effect(PassId p) { passes_.at(p.index).side_effect = true; }

  CompileResult compile(uint32_t output_width, uint32_t output_height,
                        const FormatFeatureQuery& formats) const;
  CompileResult compile(uint32_t output_width, uint32_t output_height,
                        const CompileOptions& options) const;

  // Images created from now on whose name an override names get its format
  // (the validate phase reports unknown formats, names no image has, and
  // formats the image's accesses do not allow). Set before declaring, so that
  // passes see the format they will run with (pipelines depend on it).
  void set_format_overrides(std::vector<FormatOverride> overrides);
  const std::vector<FormatOverride>& format_overrides() const { return overrides_; }

  const std::string& name() const { return name_; }
  const std::vector<Pass>& passes() const { return passes_; }
  const std::vector<ImageNode>& images() const { return images_; }
  const ImageNode& image(ImageHandle h) const { return images_.at(h.id); }
  const std::vector<BufferNode>& buffers() const { return buffers_; }

 private:
  std::string name_;
  std::vector<ImageNode> images_;
  std::vector<Pass> passes_;
  std::vector<BufferNode> buffers_;
  std::vector<CompileError> declare_errors_;  // misuse found while declaring, reported by compile
  std::vector<FormatOverride> overrides_;
};

// The memory an image needs, estimated without a device: texel size x extent
// x layers, aligned to 4 KiB. A device may need more (padding, compression
// metadata); the dump says which it shows.
ImageMemory estimated_image_memory(const ImageDesc& desc, const PhysicalImage& ph);
// Bytes per texel of the format; 16 (the largest colour format here) for
// formats this estimate does not know.
uint32_t estimated_texel_bytes(VkFormat format);

// Printing is a phase of its own: a stable text dump (golden-file material)
// and Graphviz DOT with culled passes greyed out.
std::string dump_text(const Graph& g, const CompiledGraph& c);
std::string dump_dot(const Graph& g, const CompiledGraph& c);
// The same content as dump_text as JSON, for tools.
std::string dump_json(const Graph& g, const CompiledGraph& c);

}  // namespace shafts
