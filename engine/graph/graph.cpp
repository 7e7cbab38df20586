// Render graph compile phases: validate, cull, order, lifetimes, allocate,
// alias, plan barriers.
// See engine/graph/graph.h for the model. Each phase is a free function over the
// declared graph, so each can be reasoned about (and tested) on its own.
#include "engine/graph/graph.h"

#include <algorithm>
#include <map>
#include <queue>
#include <set>
#include <sstream>

namespace shafts {

const PhysicalImage* CompiledGraph::physical(uint32_t image_id) const {
  for (const auto& p : images)
    if (p.image == image_id) return &p;
  return nullptr;
}

std::string CompileResult::error_text() const {
  std::string out;
  for (const auto& e : errors) out += "graph " + e.phase + ": " + e.message + "\n";
  return out;
}

// ---------------------------------------------------------------------------
// Declaration

ImageHandle Graph::create_image(ImageDesc desc) {
  std::optional<VkFormat> declared;
  for (const FormatOverride& o : overrides_) {
    std::optional<VkFormat> f = parse_format(o.format);
    if (o.image != desc.name || !f || *f == desc.format) continue;  // validate names bad formats
    declared = desc.format;
    desc.format = *f;
  }
  images_.push_back({std::move(desc), false, {}, 0, std::nullopt, declared});
  return {uint32_t(images_.size() - 1), 0};
}

void Graph::set_format_overrides(std::vector<FormatOverride> overrides) {
  overrides_ = std::move(overrides);
}

ImageHandle Graph::import_image(ImageDesc desc, ImportState state) {
  // Imported images belong to the caller, which made them in their format:
  // an override of one is refused by validate (it names no graph-made image).
  images_.push_back({std::move(desc), true, state, 0, std::nullopt, std::nullopt});
  return {uint32_t(images_.size() - 1), 0};
}

void Graph::export_image(ImageHandle h, Access access) {
  if (h.id >= images_.size()) {
    declare_errors_.push_back({"validate", "export of an invalid image handle"});
    return;
  }
  auto& img = images_[h.id];
  if (h.version != img.latest_version)
    declare_errors_.push_back({"validate", "export of '" + img.desc.name + "' uses stale handle v" +
                                               std::to_string(h.version) + " (latest is v" +
                                               std::to_string(img.latest_version) + ")"});
  img.export_access = access;
}

BufferHandle Graph::import_buffer(std::string name, uint64_t size) {
  buffers_.push_back({std::move(name), size});
  return {uint32_t(buffers_.size() - 1)};
}

BufferHandle Graph::read(PassId p, BufferHandle b, Access access) {
  Pass& pass = passes_.at(p.index);
  if (b.id >= buffers_.size()) {
    declare_errors_.push_back(
        {"validate", "pass '" + pass.name + "' reads an invalid buffer handle"});
    return b;
  }
  const std::string what = "pass '" + pass.name + "' reads buffer '" + buffers_[b.id].name +
                           "' as " + std::string(access_name(access));
  if (!access_info(access).buffer)
    declare_errors_.push_back({"validate", what + ", an image access"});
  else if (pass.type != PassType::Graphics)
    declare_errors_.push_back({"validate", what + ", which only a graphics pass's draws do"});
  pass.buffer_reads.push_back({b, access});
  return b;
}

PassId Graph::add_pass(std::string name, PassType type) {
  Pass p;
  p.name = std::move(name);
  p.type = type;
  passes_.push_back(std::move(p));
  return PassId{uint32_t(passes_.size() - 1)};
}

namespace {
std::string handle_text(const ImageNode& img, ImageHandle h) {
  return "'" + img.desc.name + "' v" + std::to_string(h.version);
}
}  // namespace

ImageHandle Graph::read(PassId p, ImageHandle h, Access access, uint32_t base_layer,
                        uint32_t layer_count) {
  Pass& pass = passes_.at(p.index);
  if (h.id >= images_.size()) {
    declare_errors_.push_back(
        {"validate", "pass '" + pass.name + "' reads an invalid image handle"});
    return h;
  }
  const ImageNode& img = images_[h.id];
  if (access_info(access).buffer)
    declare_errors_.push_back({"validate", "pass '" + pass.name + "' reads " + handle_text(img, h) +
                                               " as " + std::string(access_name(access)) +
                                               ", a buffer access"});
  if (access_info(access).writes)
    declare_errors_.push_back({"validate", "pass '" + pass.name + "' declares " +
                                               std::string(access_name(access)) + " of " +
                                               handle_text(img, h) + " as a read; use write()"});
  if (h.version != img.latest_version)
    declare_errors_.push_back({"validate", "pass '" + pass.name + "' reads " + handle_text(img, h) +
                                               " through a stale handle (latest is v" +
                                               std::to_string(img.latest_version) + ")"});
  ImageUse u;
  u.image = h;
  u.access = access;
  u.base_layer = base_layer;
  u.layer_count = layer_count;
  pass.uses.push_back(u);
  return h;
}

ImageHandle Graph::write(PassId p, ImageHandle h, Access access, ClearValue clear, LoadOp load) {
  Pass& pass = passes_.at(p.index);
  if (h.id >= images_.size()) {
    declare_errors_.push_back(
        {"validate", "pass '" + pass.name + "' writes an invalid image handle"});
    return h;
  }
  ImageNode& img = images_[h.id];
  if (!access_info(access).writes)
    declare_errors_.push_back({"validate", "pass '" + pass.name + "' declares " +
                                               std::string(access_name(access)) + " of " +
                                               handle_text(img, h) + " as a write; use read()"});
  if (h.version != img.latest_version)
    declare_errors_.push_back({"validate", "pass '" + pass.name + "' writes " +
                                               handle_text(img, h) +
                                               " through a stale handle (latest is v" +
                                               std::to_string(img.latest_version) + ")"});
  ImageUse u;
  u.image = h;
  u.access = access;
  u.clear = clear;
  u.load = load;
  pass.uses.push_back(u);
  ImageHandle out{h.id, ++img.latest_version};
  pass.outputs.push_back(out);
  return out;
}

void Graph::set_record(PassId p, std::function<void(PassContext&)> fn) {
  passes_.at(p.index).record = std::move(fn);
}

// ---------------------------------------------------------------------------
// Compile

namespace {

struct Version {
  uint32_t image, version;
  auto operator<=>(const Version&) const = default;
};

// Who produced each image version, and who read it: the data flow that
// culling and ordering work on.
struct Flow {
  std::map<Version, uint32_t> producer;              // version -> writing pass
  std::map<Version, std::vector<uint32_t>> readers;  // version -> passes that read it
};

Flow build_flow(const Graph& g) {
  Flow f;
  for (uint32_t p = 0; p < g.passes().size(); ++p) {
    const Pass& pass = g.passes()[p];
    size_t out = 0;
    for (const ImageUse& u : pass.uses) {
      const AccessInfo& info = access_info(u.access);
      if (info.writes) {
        f.producer[{u.image.id, pass.outputs[out].version}] = p;
        ++out;
        if (info.reads) f.readers[{u.image.id, u.image.version}].push_back(p);
      } else {
        f.readers[{u.image.id, u.image.version}].push_back(p);
      }
    }
  }
  return f;
}

using ErrorSink = std::function<void(std::string)>;

// Validate, the declared images: names, extents and layers.
void validate_images(const Graph& g, uint32_t out_w, uint32_t out_h, const ErrorSink& err) {
  if (out_w == 0 || out_h == 0) err("output extent is zero");
  for (const ImageNode& img : g.images()) {
    const auto& e = img.desc.extent;
    if (img.desc.name.empty()) err("an image has no name");
    if (e.kind == ImageExtent::Kind::Absolute && (e.width == 0 || e.height == 0 || e.depth == 0))
      err("image '" + img.desc.name + "' has a zero extent");
    if (e.kind == ImageExtent::Kind::OutputRelative && !(e.scale_x > 0 && e.scale_y > 0))
      err("image '" + img.desc.name + "' has a non-positive relative scale");
    if (img.desc.layers == 0) err("image '" + img.desc.name + "' has zero layers");
  }
}

// Validate, the format overrides: each names a format, and an image the graph makes.
void validate_override_names(const Graph& g, const ErrorSink& err) {
  for (const FormatOverride& o : g.format_overrides()) {
    const std::string what = "image format override " + o.image + "=" + o.format;
    if (!parse_format(o.format)) {
      err(what + ": '" + o.format + "' is not a Vulkan format name");
      continue;
    }
    bool created = false, imported = false;
    for (const ImageNode& img : g.images()) {
      if (img.desc.name != o.image) continue;
      (img.imported ? imported : created) = true;
    }
    if (imported && !created)
      err(what + ": '" + o.image + "' is imported (made outside the graph in its own format)");
    else if (!created)
      err(what + ": this frame has no image named '" + o.image + "'");
  }
}

// Why an overridden image's new format cannot serve this use, or "".
std::string override_problem(const ImageNode& img, const Pass& pass, const AccessInfo& info,
                             const FormatFeatureQuery& formats) {
  const std::string fmt(format_name(img.desc.format));
  const std::string use = "pass '" + pass.name + "' uses it as " + std::string(info.name);
  if (info.depth != is_depth_format(img.desc.format))
    return use + ", which needs a " + (info.depth ? "depth" : "colour") + " format";
  // A storage image's format is declared in its shader (a layout qualifier
  // such as rgba16f), which must match the view: the override cannot change it.
  if (info.usage & VK_IMAGE_USAGE_STORAGE_BIT)
    return use + ", whose shader declares the storage format " +
           std::string(format_name(*img.declared_format));
  // Shaders read and write an image as float or as integer vectors by its
  // declared format (sampler2D against usampler2D, vec4 against uvec4
  // outputs); Vulkan needs the format's numeric type to match.
  auto integer = [](VkFormat f) {
    std::string_view n = format_name(f);
    return n.find("UINT") != std::string_view::npos || n.find("SINT") != std::string_view::npos;
  };
  if (integer(img.desc.format) != integer(*img.declared_format))
    return use + ", whose shader takes it as " +
           (integer(*img.declared_format) ? "integer" : "float") + " like its declared " +
           std::string(format_name(*img.declared_format));
  if (formats && (formats(img.desc.format) & info.format_feature) != info.format_feature)
    return use + ", which the device does not support for " + fmt;
  return {};
}

// Validate, one use's access against its pass's type and its image's format.
// `format_refused`: the image's override was refused already, so the format
// checks are not reported again.
void validate_use(const Pass& pass, const ImageUse& u, const ImageNode& img, bool format_refused,
                  const FormatFeatureQuery& formats, const ErrorSink& err) {
  const AccessInfo& info = access_info(u.access);
  const std::string where =
      "pass '" + pass.name + "' uses '" + img.desc.name + "' as " + std::string(info.name);
  if (u.access == Access::None || u.access == Access::Count) err(where + ": not an access");
  bool compute_access = (info.stages & VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT) != 0;
  bool graphics_access =
      info.attachment || (info.stages & (VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT |
                                         VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT));
  bool transfer_access = (info.stages & VK_PIPELINE_STAGE_2_TRANSFER_BIT) != 0;
  if (pass.type == PassType::Compute && !compute_access)
    err(where + ", which a compute pass cannot do");
  if (pass.type == PassType::Graphics && !graphics_access)
    err(where + ", which a graphics pass cannot do");
  if (pass.type == PassType::Transfer && !transfer_access)
    err(where + ", which a transfer pass cannot do");
  if (!format_refused && info.depth != is_depth_format(img.desc.format) && u.access != Access::None)
    err(where + " but its format " + std::string(format_name(img.desc.format)) +
        (info.depth ? " is not a depth format" : " is a depth format"));
  else if (!format_refused && info.depth && info.stencil != has_stencil_format(img.desc.format))
    err(where + " but its format " + std::string(format_name(img.desc.format)) +
        (info.stencil ? " has no stencil aspect"
                      : " has a stencil aspect (use a DepthStencil access)"));
  if (formats && !format_refused) {
    VkFormatFeatureFlags2 have = formats(img.desc.format);
    if ((have & info.format_feature) != info.format_feature)
      err(where + " but the device does not support that for " +
          std::string(format_name(img.desc.format)));
  }
  if (info.reads && u.image.version == 0 && !(img.imported && img.import_state.contents_valid))
    err("pass '" + pass.name + "' reads '" + img.desc.name +
        "', which no pass wrote and which was not imported with contents");
}

// Validate, each pass's uses: one access per image, each access one its pass
// and format can do, a refused override reported once (for its first use its
// new format cannot serve), and a graphics pass's attachments of one extent.
void validate_passes(const Graph& g, const FormatFeatureQuery& formats, const ErrorSink& err) {
  std::set<uint32_t> refused;
  for (const Pass& pass : g.passes()) {
    std::set<uint32_t> seen;
    std::optional<std::pair<ImageExtent, uint32_t>> attachment_extent;
    for (const ImageUse& u : pass.uses) {
      if (u.image.id >= g.images().size()) continue;  // reported at declaration
      const ImageNode& img = g.images()[u.image.id];
      const AccessInfo& info = access_info(u.access);
      if (img.declared_format && !refused.count(u.image.id))
        if (std::string why = override_problem(img, pass, info, formats); !why.empty()) {
          err("image '" + img.desc.name + "' cannot be " +
              std::string(format_name(img.desc.format)) + ": " + why);
          refused.insert(u.image.id);
        }
      if (!seen.insert(u.image.id).second)
        err("pass '" + pass.name + "' uses '" + img.desc.name +
            "' twice; declare one access that covers both (e.g. StorageReadWriteCompute)");
      validate_use(pass, u, img, refused.count(u.image.id) != 0, formats, err);
      if (info.attachment) {
        std::pair<ImageExtent, uint32_t> ext{img.desc.extent, img.desc.layers};
        auto same = [](const ImageExtent& a, const ImageExtent& b) {
          return a.kind == b.kind && a.width == b.width && a.height == b.height &&
                 a.scale_x == b.scale_x && a.scale_y == b.scale_y;
        };
        if (attachment_extent && !same(attachment_extent->first, ext.first))
          err("pass '" + pass.name + "' has attachments of different extents ('" + img.desc.name +
              "')");
        attachment_extent = ext;
      }
    }
    if (pass.type == PassType::Graphics && !attachment_extent)
      err("graphics pass '" + pass.name + "' has no attachment");
  }
}

// Validate, the exports: an exported image has contents.
void validate_exports(const Graph& g, const ErrorSink& err) {
  for (const ImageNode& img : g.images()) {
    if (img.export_access && img.latest_version == 0 &&
        !(img.imported && img.import_state.contents_valid))
      err("image '" + img.desc.name + "' is exported but no pass writes it");
  }
}

void validate(const Graph& g, uint32_t out_w, uint32_t out_h, const FormatFeatureQuery& formats,
              std::vector<CompileError>& errors) {
  const ErrorSink err = [&](std::string m) { errors.push_back({"validate", std::move(m)}); };
  validate_images(g, out_w, out_h, err);
  validate_override_names(g, err);
  validate_passes(g, formats, err);
  validate_exports(g, err);
}

// Reference counting from the exports backwards (Filament's culling): a pass
// is kept if it has side effects or produces a version that a kept pass reads
// or that is exported.
std::vector<bool> cull(const Graph& g, const Flow& flow, std::vector<CulledPass>& culled) {
  const auto& passes = g.passes();
  std::vector<bool> kept(passes.size(), false);
  std::vector<Version> work;
  for (uint32_t i = 0; i < g.images().size(); ++i)
    if (g.images()[i].export_access) work.push_back({i, g.images()[i].latest_version});
  std::vector<uint32_t> pass_work;
  for (uint32_t p = 0; p < passes.size(); ++p)
    if (passes[p].side_effect) pass_work.push_back(p);
  std::set<Version> needed;
  auto keep_pass = [&](uint32_t p) {
    if (kept[p]) return;
    kept[p] = true;
    for (const ImageUse& u : passes[p].uses)
      if (access_info(u.access).reads) work.push_back({u.image.id, u.image.version});
  };
  for (uint32_t p : pass_work) keep_pass(p);
  while (!work.empty()) {
    Version v = work.back();
    work.pop_back();
    if (!needed.insert(v).second) continue;
    auto it = flow.producer.find(v);
    if (it != flow.producer.end()) keep_pass(it->second);
  }
  for (uint32_t p = 0; p < passes.size(); ++p) {
    if (kept[p]) continue;
    std::string outs;
    for (const ImageHandle& o : passes[p].outputs) {
      if (!outs.empty()) outs += ", ";
      outs += "'" + g.images()[o.id].desc.name + "' v" + std::to_string(o.version);
    }
    culled.push_back({p, outs.empty()
                             ? "it writes nothing and has no side effect"
                             : "nothing kept reads or exports what it writes (" + outs + ")"});
  }
  return kept;
}

// Topological order of the kept passes: a read waits for the version's
// producer; a write waits for the producer and every reader of the version it
// overwrites. Ties go to declaration order, so the order is deterministic.
std::optional<std::vector<uint32_t>> order(const Graph& g, const Flow& flow,
                                           const std::vector<bool>& kept,
                                           std::vector<CompileError>& errors) {
  const auto& passes = g.passes();
  std::vector<std::set<uint32_t>> after(passes.size());  // edges p -> successors
  std::vector<int> indegree(passes.size(), 0);
  auto edge = [&](uint32_t from, uint32_t to) {
    if (from == to || !kept[from] || !kept[to]) return;
    if (after[from].insert(to).second) ++indegree[to];
  };
  for (uint32_t p = 0; p < passes.size(); ++p) {
    if (!kept[p]) continue;
    for (const ImageUse& u : passes[p].uses) {
      Version in{u.image.id, u.image.version};
      auto prod = flow.producer.find(in);
      if (prod != flow.producer.end()) edge(prod->second, p);
      if (access_info(u.access).writes) {
        auto rd = flow.readers.find(in);
        if (rd != flow.readers.end())
          for (uint32_t r : rd->second) edge(r, p);
      }
    }
  }
  std::priority_queue<uint32_t, std::vector<uint32_t>, std::greater<>> ready;
  for (uint32_t p = 0; p < passes.size(); ++p)
    if (kept[p] && indegree[p] == 0) ready.push(p);
  std::vector<uint32_t> out;
  while (!ready.empty()) {
    uint32_t p = ready.top();
    ready.pop();
    out.push_back(p);
    for (uint32_t s : after[p])
      if (--indegree[s] == 0) ready.push(s);
  }
  size_t kept_count = std::count(kept.begin(), kept.end(), true);
  if (out.size() != kept_count) {
    std::string names;
    for (uint32_t p = 0; p < passes.size(); ++p)
      if (kept[p] && indegree[p] > 0) names += (names.empty() ? "'" : ", '") + passes[p].name + "'";
    errors.push_back({"order", "cycle between passes " + names});
    return std::nullopt;
  }
  return out;
}

// Access bits that are writes: only these go in a barrier's source access mask
// (a read needs no availability operation, only an execution dependency).
VkAccessFlags2 write_bits(VkAccessFlags2 a) {
  return a & (VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT |
              VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT |
              VK_ACCESS_2_HOST_WRITE_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT);
}

// What the barrier planner knows about an image between passes.
struct ImageState {
  VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
  bool has_write = false;  // a write whose hazards later uses must respect
  VkPipelineStageFlags2 write_stages = 0;
  VkAccessFlags2 write_access = 0;
  VkPipelineStageFlags2 visible_stages = 0;  // stages the write was made visible to
  VkAccessFlags2 visible_access = 0;
  VkPipelineStageFlags2 read_stages = 0;  // reads since the write (a later write must wait)
  bool write_available = false;           // an earlier barrier already flushed the write's memory
};

ImageState initial_state(const ImageNode& img) {
  ImageState s;
  if (!img.imported || img.import_state.last_access == Access::None) return s;
  const AccessInfo& a = access_info(img.import_state.last_access);
  s.layout = a.layout;
  // Work from an earlier frame finished before this frame's submission (the
  // renderer waits on its fence), so only layout and the reads that a write
  // must wait for in this command buffer matter.
  s.read_stages = 0;
  return s;
}

// Plans the barrier (if any) that must precede `use` and updates the state.
// `whole` says whether the use covers every layer, so old contents may be
// discarded when the access does not read them.
std::optional<Barrier> plan_use(uint32_t image, ImageState& s, Access access, bool whole,
                                uint32_t base_layer, uint32_t layer_count) {
  const AccessInfo& info = access_info(access);
  const bool transition = s.layout != info.layout;
  std::optional<Barrier> b;
  auto make = [&](VkPipelineStageFlags2 src_stages, VkAccessFlags2 src_access) {
    Barrier bar;
    bar.image = image;
    bar.old_layout = s.layout;
    bar.new_layout = info.layout;
    bar.src_stages = src_stages ? src_stages : VK_PIPELINE_STAGE_2_NONE;
    bar.src_access = src_access;
    bar.dst_stages = info.stages;
    bar.dst_access = info.access;
    bar.base_layer = base_layer;
    bar.layer_count = layer_count;
    return bar;
  };
  // Source scope: once a barrier has made the last write available, later
  // barriers chain through that barrier's destination stages and need no
  // source access (the narrowest masks that are still correct); before that
  // they wait on the writing stages and flush the write.
  auto src_stages = [&] {
    return (s.write_available ? s.visible_stages : s.write_stages) | s.read_stages;
  };
  auto src_access = [&] { return s.has_write && !s.write_available ? s.write_access : 0; };
  if (info.writes) {
    if (transition || s.has_write || s.read_stages) {
      // Wait for the last write (WAW) and every read since (WAR).
      b = make(src_stages(), src_access());
      if (!info.reads && whole && transition) b->old_layout = VK_IMAGE_LAYOUT_UNDEFINED;  // discard
    }
    s.layout = info.layout;
    s.has_write = true;
    s.write_stages = info.stages;
    s.write_access = write_bits(info.access);
    s.visible_stages = s.visible_access = 0;
    s.read_stages = 0;
    s.write_available = false;
  } else {
    if (transition) {
      b = make(src_stages(), src_access());
      s.layout = info.layout;
      // The transition is itself a write, visible exactly to this use.
      s.visible_stages = info.stages;
      s.visible_access = info.access;
      s.read_stages = 0;
      s.write_available = s.has_write;
    } else if (s.has_write &&
               ((info.stages & ~s.visible_stages) || (info.access & ~s.visible_access))) {
      b = make(s.write_available ? s.visible_stages : s.write_stages, src_access());
      s.visible_stages |= info.stages;
      s.visible_access |= info.access;
      s.write_available = true;
    }
    s.read_stages |= info.stages;
  }
  return b;
}

}  // namespace

uint32_t estimated_texel_bytes(VkFormat format) { return format_texel_bytes(format).value_or(16); }

ImageMemory estimated_image_memory(const ImageDesc& desc, const PhysicalImage& ph) {
  constexpr uint64_t kAlignment = 4096;  // a page: what desktop drivers commonly ask of images
  uint64_t bytes =
      uint64_t(estimated_texel_bytes(desc.format)) * ph.width * ph.height * ph.depth * ph.layers;
  return {(bytes + kAlignment - 1) / kAlignment * kAlignment, kAlignment, 0};
}

namespace {

uint64_t align_up(uint64_t v, uint64_t a) { return a <= 1 ? v : (v + a - 1) / a * a; }

bool lifetimes_overlap(const PhysicalImage& a, const PhysicalImage& b) {
  return !(a.last_use < b.first_use || b.last_use < a.first_use);
}

bool ranges_overlap(const PhysicalImage& a, const PhysicalImage& b) {
  return a.offset < b.offset + b.memory.size && b.offset < a.offset + a.memory.size;
}

// The alias phase's packing: greedy first fit by decreasing size (the
// "greedy by size" offset planner of TFLite's arena, over lifetimes). Images
// go in order of decreasing size (ties: image id, so the plan is
// deterministic); each takes the lowest offset, aligned, at which it overlaps
// no already placed image of the same memory type whose lifetime overlaps its
// own. Candidate offsets are 0 and the end of every placed image. One block
// per memory type, as large as the highest end. Returns the blocks; sets
// block and offset of every transient image in `images`.
std::vector<MemoryBlock> pack(std::vector<PhysicalImage>& images) {
  std::vector<size_t> todo;
  for (size_t i = 0; i < images.size(); ++i)
    if (images[i].transient) todo.push_back(i);
  std::stable_sort(todo.begin(), todo.end(), [&](size_t a, size_t b) {
    if (images[a].memory.size != images[b].memory.size)
      return images[a].memory.size > images[b].memory.size;
    return images[a].image < images[b].image;
  });
  std::vector<MemoryBlock> blocks;
  std::vector<std::vector<size_t>> placed;  // per block: indices into images
  for (size_t i : todo) {
    PhysicalImage& ph = images[i];
    uint32_t b = 0;
    while (b < blocks.size() && blocks[b].memory_type != ph.memory.memory_type) ++b;
    if (b == blocks.size()) {
      blocks.push_back({ph.memory.memory_type, 0, {}});
      placed.emplace_back();
    }
    std::vector<uint64_t> candidates{0};
    for (size_t j : placed[b])
      candidates.push_back(align_up(images[j].offset + images[j].memory.size, ph.memory.alignment));
    std::sort(candidates.begin(), candidates.end());
    for (uint64_t offset : candidates) {
      ph.offset = offset;
      bool fits = true;
      for (size_t j : placed[b])
        if (lifetimes_overlap(ph, images[j]) && ranges_overlap(ph, images[j])) {
          fits = false;
          break;
        }
      if (fits) break;  // the last candidate (past every placed image) always fits
    }
    ph.block = b;
    placed[b].push_back(i);
    blocks[b].size = std::max(blocks[b].size, ph.offset + ph.memory.size);
  }
  for (uint32_t b = 0; b < blocks.size(); ++b) {
    std::vector<size_t> by_offset = placed[b];
    std::stable_sort(by_offset.begin(), by_offset.end(),
                     [&](size_t x, size_t y) { return images[x].offset < images[y].offset; });
    for (size_t i : by_offset) blocks[b].images.push_back(images[i].image);
  }
  return blocks;
}

// Lifetimes: the first and last position in the order at which each image
// is used (the export barriers count as a use at the end of the frame).
struct Lifetimes {
  std::vector<bool> touched;  // used by a kept pass, or exported
  std::vector<uint32_t> first_use, last_use;
};

Lifetimes lifetimes(const Graph& g, const std::vector<uint32_t>& ordered) {
  const size_t n = g.images().size();
  const uint32_t end_of_frame = uint32_t(ordered.size());
  Lifetimes l{std::vector<bool>(n, false), std::vector<uint32_t>(n, UINT32_MAX),
              std::vector<uint32_t>(n, 0)};
  for (uint32_t pos = 0; pos < ordered.size(); ++pos)
    for (const ImageUse& u : g.passes()[ordered[pos]].uses) {
      l.touched[u.image.id] = true;
      l.first_use[u.image.id] = std::min(l.first_use[u.image.id], pos);
      l.last_use[u.image.id] = pos;
    }
  for (uint32_t i = 0; i < n; ++i) {
    if (!g.images()[i].export_access) continue;
    l.touched[i] = true;
    if (l.first_use[i] == UINT32_MAX) l.first_use[i] = end_of_frame;
    l.last_use[i] = end_of_frame;
  }
  return l;
}

// Allocate: concrete extents, the union of the usages the kept uses need,
// and the memory each image needs. Images no kept pass touches are culled.
void allocate(const Graph& g, const std::vector<uint32_t>& ordered, const Lifetimes& life,
              const CompileOptions& options, CompiledGraph& c) {
  const auto& images = g.images();
  c.device_memory = bool(options.memory);
  for (uint32_t i = 0; i < images.size(); ++i) {
    if (!life.touched[i]) {
      c.culled_images.push_back(i);
      continue;
    }
    const ImageDesc& d = images[i].desc;
    PhysicalImage ph;
    ph.image = i;
    if (d.extent.kind == ImageExtent::Kind::Absolute) {
      ph.width = d.extent.width;
      ph.height = d.extent.height;
      ph.depth = d.extent.depth;
    } else {
      ph.width = std::max(1u, uint32_t(float(c.output_width) * d.extent.scale_x));
      ph.height = std::max(1u, uint32_t(float(c.output_height) * d.extent.scale_y));
    }
    ph.layers = d.layers;
    for (uint32_t p : ordered)
      for (const ImageUse& u : g.passes()[p].uses)
        if (u.image.id == i) ph.usage |= access_info(u.access).usage;
    if (images[i].export_access) ph.usage |= access_info(*images[i].export_access).usage;
    if (images[i].imported && images[i].import_state.last_access != Access::None)
      ph.usage |= access_info(images[i].import_state.last_access).usage;
    ph.first_use = life.first_use[i];
    ph.last_use = life.last_use[i];
    // Imported images outlive the frame; exported ones are read after it.
    ph.transient = !images[i].imported && !images[i].export_access;
    ph.memory = options.memory ? options.memory(d, ph) : estimated_image_memory(d, ph);
    if (ph.transient) c.transient_bytes += ph.memory.size;
    c.images.push_back(ph);
  }
}

// Alias: the packing is computed either way, so the dump can compare; with
// aliasing off every image keeps memory of its own.
void alias(bool aliasing, CompiledGraph& c) {
  std::vector<PhysicalImage> packed = c.images;
  std::vector<MemoryBlock> blocks = pack(packed);
  for (const MemoryBlock& b : blocks) c.aliased_transient_bytes += b.size;
  if (aliasing) {
    c.images = std::move(packed);
    c.blocks = std::move(blocks);
    c.aliasing = true;
  }
}

// Who hands memory over to whom: an aliased image's predecessors are the
// images whose bytes it overlaps in its block and whose lifetime ended
// before its own began. Indexed by image id.
std::vector<std::vector<uint32_t>> memory_predecessors(const CompiledGraph& c, size_t images) {
  std::vector<std::vector<uint32_t>> predecessors(images);
  for (const PhysicalImage& a : c.images) {
    if (a.block == UINT32_MAX) continue;
    for (const PhysicalImage& b : c.images)
      if (b.block == a.block && b.image != a.image && b.last_use < a.first_use &&
          ranges_overlap(a, b))
        predecessors[a.image].push_back(b.image);
  }
  return predecessors;
}

// The hand-over: an aliased image's first use (a write: validate refuses
// reading a transient image nobody wrote) starts from UNDEFINED, and its
// barrier also waits on every access of the images that held the memory
// before, flushing their writes, so nothing of theirs is still in flight when
// this image's layout transition reuses the bytes.
Barrier hand_over(std::optional<Barrier> b, const ImageUse& u,
                  const std::vector<uint32_t>& predecessors, const std::vector<ImageState>& state) {
  if (!b) {
    b = Barrier{};
    b->image = u.image.id;
    b->new_layout = access_info(u.access).layout;
    b->dst_stages = access_info(u.access).stages;
    b->dst_access = access_info(u.access).access;
    b->base_layer = u.base_layer;
    b->layer_count = u.layer_count;
  }
  b->old_layout = VK_IMAGE_LAYOUT_UNDEFINED;
  // Every layer: the whole image takes over the memory at once.
  b->base_layer = 0;
  b->layer_count = UINT32_MAX;
  if (b->src_stages == VK_PIPELINE_STAGE_2_NONE) b->src_stages = 0;
  for (uint32_t prev : predecessors) {
    const ImageState& ps = state[prev];
    b->src_stages |= (ps.write_available ? ps.visible_stages : ps.write_stages) | ps.read_stages;
    if (ps.has_write && !ps.write_available) b->src_access |= ps.write_access;
  }
  if (b->src_stages == 0) b->src_stages = VK_PIPELINE_STAGE_2_NONE;
  return *b;
}

// Plan barriers: each kept pass in order with the barriers before it, then
// the final barriers to the export states.
void plan_barriers(const Graph& g, const std::vector<uint32_t>& ordered, const Lifetimes& life,
                   const std::vector<std::vector<uint32_t>>& predecessors, CompiledGraph& c) {
  const auto& images = g.images();
  std::vector<ImageState> state(images.size());
  for (uint32_t i = 0; i < images.size(); ++i) state[i] = initial_state(images[i]);
  for (uint32_t pos = 0; pos < ordered.size(); ++pos) {
    uint32_t p = ordered[pos];
    PlannedPass planned{p, {}};
    for (const ImageUse& u : g.passes()[p].uses) {
      const ImageNode& img = images[u.image.id];
      bool whole =
          u.base_layer == 0 && (u.layer_count == UINT32_MAX || u.layer_count >= img.desc.layers);
      std::optional<Barrier> b =
          plan_use(u.image.id, state[u.image.id], u.access, whole, u.base_layer, u.layer_count);
      if (pos == life.first_use[u.image.id] && !predecessors[u.image.id].empty())
        b = hand_over(b, u, predecessors[u.image.id], state);
      if (b) planned.barriers.push_back(*b);
    }
    c.order.push_back(std::move(planned));
  }
  for (uint32_t i = 0; i < images.size(); ++i) {
    if (!images[i].export_access) continue;
    if (auto b = plan_use(i, state[i], *images[i].export_access, true, 0, UINT32_MAX))
      c.final_barriers.push_back(*b);
  }
}

}  // namespace

CompileResult Graph::compile(uint32_t out_w, uint32_t out_h,
                             const FormatFeatureQuery& formats) const {
  CompileOptions options;
  options.formats = formats;
  return compile(out_w, out_h, options);
}

// The phases in turn; validate's and order's errors end the compile.
CompileResult Graph::compile(uint32_t out_w, uint32_t out_h, const CompileOptions& options) const {
  CompileResult r;
  r.errors = declare_errors_;
  validate(*this, out_w, out_h, options.formats, r.errors);
  if (!r.errors.empty()) return r;

  CompiledGraph c;
  c.output_width = out_w;
  c.output_height = out_h;
  const Flow flow = build_flow(*this);
  const std::vector<bool> kept = cull(*this, flow, c.culled);
  const std::optional<std::vector<uint32_t>> ordered = order(*this, flow, kept, r.errors);
  if (!ordered) return r;
  const Lifetimes life = lifetimes(*this, *ordered);
  allocate(*this, *ordered, life, options, c);
  alias(options.aliasing, c);
  plan_barriers(*this, *ordered, life, memory_predecessors(c, images_.size()), c);
  r.graph = std::move(c);
  return r;
}

}  // namespace shafts
