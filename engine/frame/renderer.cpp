#include "engine/frame/renderer.h"

#include <chrono>
#include <cstring>
#include <stdexcept>

#include "engine/vk/vk_check.h"
#include "passes/clouds.h"

namespace shafts {

Renderer::Renderer(const DeviceOptions& options) : device_(create_device(options)) {
  uniforms_ = create_buffer(*device_, "frame_uniforms", sizeof(gpu::FrameUniforms),
                            VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
  timer_ = create_gpu_timer(*device_, "pass_timer", 64);
}

Renderer::~Renderer() {
  if (!device_) return;
  vkDeviceWaitIdle(device_->device);
  destroy_pool(*device_, pool_);
  destroy_pipelines(*device_, pipelines_);
  for (Image& img : persistent_)
    if (img.image) destroy_image(*device_, img);
  destroy_gpu_timer(*device_, timer_);
  if (terrain_vertices_.buffer) destroy_buffer(*device_, terrain_vertices_);
  if (terrain_indices_.buffer) destroy_buffer(*device_, terrain_indices_);
  if (cloud_density_.image) destroy_image(*device_, cloud_density_);
  destroy_buffer(*device_, uniforms_);
}

bool Renderer::make_persistent_images(const FrameGraph& f, const CompiledGraph& c) {
  bool rebuild = false;
  for (size_t p = 0; p < kPersistentCount; ++p) {
    const PhysicalImage* ph =
        f.persistent_ids[p] == UINT32_MAX ? nullptr : c.physical(f.persistent_ids[p]);
    if (!ph) continue;  // not in this frame, or no kept pass uses it
    const ImageNode& node = f.graph.images()[ph->image];
    ImageCreateInfo info = graph_image_info(node.desc, *ph);
    Image& img = persistent_[p];
    const bool fits = img.image && img.format == info.format &&
                      img.extent.width == info.extent.width &&
                      img.extent.height == info.extent.height &&
                      img.extent.depth == info.extent.depth && img.layers == info.layers;
    if (fits && (img.usage & info.usage) == info.usage) continue;
    if (img.image) {
      // Keep the usage of the frames before, so that frames that use the
      // image differently do not make it again and again.
      if (fits) info.usage |= img.usage;
      // render() waits for each frame; the wait is for work recorded outside
      // it (as upload_terrain does before freeing the terrain's buffers).
      VK_CHECK(vkDeviceWaitIdle(device_->device));
      destroy_image(*device_, img);
    }
    // Its layout is UNDEFINED, not the state frames import it in; that is
    // safe because the frame that finds it invalid (its key dropped here)
    // starts by drawing all of it, and the graph discards the old contents on
    // that write (the barrier's old layout is UNDEFINED).
    img = create_image(*device_, info);
    invalidate(Persistent(p));
    rebuild = rebuild || node.import_state.contents_valid;
  }
  return rebuild;
}

void Renderer::invalidate(Persistent p) {
  persistent_key_[size_t(p)].clear();
  for (size_t q = 0; q < kPersistentCount; ++q)
    for (Persistent from : persistent_image(Persistent(q)).made_from)
      if (from == p) invalidate(Persistent(q));
}

void Renderer::upload_terrain(const FrameSpec& spec) {
  if (!spec.has_terrain() || terrain_scene_ == spec.scene) return;
  vkDeviceWaitIdle(device_->device);
  if (terrain_vertices_.buffer) destroy_buffer(*device_, terrain_vertices_);
  if (terrain_indices_.buffer) destroy_buffer(*device_, terrain_indices_);
  const TriangleMesh& m = spec.scene->terrain->mesh;
  const std::vector<float> vertices = terrain_vertex_data(m);
  terrain_vertices_ =
      create_buffer(*device_, "terrain_vertices", vertices.size() * sizeof(float),
                    VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, false);
  upload_buffer(*device_, terrain_vertices_, vertices.data(), vertices.size() * sizeof(float),
                VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT,
                VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT);
  // Already grouped by chunk (Terrain::chunks), as the camera's pass draws them.
  terrain_indices_ =
      create_buffer(*device_, "terrain_indices", m.indices.size() * sizeof(uint32_t),
                    VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, false);
  upload_buffer(*device_, terrain_indices_, m.indices.data(), m.indices.size() * sizeof(uint32_t),
                VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, VK_ACCESS_2_INDEX_READ_BIT);
  terrain_scene_ = spec.scene;
  invalidate(Persistent::ShadowMap);  // drawn from the old terrain, and what is made from it
}

void Renderer::upload_clouds(const FrameSpec& spec) {
  if (!spec.has_clouds() || cloud_scene_ == spec.scene) return;
  vkDeviceWaitIdle(device_->device);
  if (cloud_density_.image) destroy_image(*device_, cloud_density_);
  cloud_density_ = upload_cloud_density(*device_, *spec.scene->clouds);
  cloud_scene_ = spec.scene;
}

void Renderer::invalidate_persistent() {
  for (auto& k : persistent_key_) k.clear();
}

void Renderer::reload_shaders() {
  VK_CHECK(vkDeviceWaitIdle(device_->device));
  destroy_pipelines(*device_, pipelines_);
  invalidate_persistent();
}

std::array<bool, kPersistentCount> Renderer::valid_for(const FrameSpec& spec) const {
  // In the order they are made, so that what an image is made from is decided first.
  std::array<bool, kPersistentCount> v{};
  for (size_t p = 0; p < kPersistentCount; ++p) {
    const PersistentImage& decl = persistent_image(Persistent(p));
    v[p] =
        persistent_[p].image && !persistent_key_[p].empty() && persistent_key_[p] == decl.key(spec);
    // The shadow map is made from the terrain too: this scene's (the one
    // uploaded). The camera is not in it (engine/scene/shadow_fit.h).
    if (Persistent(p) == Persistent::ShadowMap)
      v[p] = v[p] && spec.has_terrain() && terrain_scene_ == spec.scene;
    for (Persistent from : decl.made_from) v[p] = v[p] && v[size_t(from)];
  }
  return v;
}

namespace {

FormatFeatureQuery device_formats(const Device& d) {
  return [&d](VkFormat f) { return format_features(d, f); };
}

// `aliasing` is the spec's unless the caller needs every image's contents
// after the frame (RecordOptions::read_back_intermediates), which memory
// handed on to a later image no longer holds.
CompiledGraph compile_or_throw(const FrameGraph& f, const FrameSpec& spec, const Device& d,
                               bool aliasing) {
  CompileOptions options;
  options.formats = device_formats(d);
  options.memory = device_memory_query(d);
  options.aliasing = aliasing;
  CompileResult r = f.graph.compile(spec.width, spec.height, options);
  if (!r.ok()) throw std::runtime_error(r.error_text());
  return *r.graph;
}

}  // namespace

std::string Renderer::graph_text(const FrameSpec& spec, GraphFormat format) const {
  FrameGraph f = build_frame(spec, valid_for(spec));
  CompiledGraph c = compile_or_throw(f, spec, *device_, spec.aliasing);
  if (format == GraphFormat::Dot) return dump_dot(f.graph, c);
  if (format == GraphFormat::Json) return dump_json(f.graph, c);
  return dump_text(f.graph, c);
}

RenderResult Renderer::render(const FrameSpec& spec, const RecordOptions& options,
                              const FrameHook* hook) {
  if (spec.width == 0 || spec.height == 0) throw std::invalid_argument("output size is zero");
  if (std::string problem = frame_spec_problem(spec); !problem.empty())
    throw std::invalid_argument(problem);
  auto start = std::chrono::steady_clock::now();
  upload_terrain(spec);
  upload_clouds(spec);
  const bool aliasing = spec.aliasing && !options.read_back_intermediates;
  FrameGraph f = build_frame(spec, valid_for(spec));
  CompiledGraph c = compile_or_throw(f, spec, *device_, aliasing);
  while (make_persistent_images(f, c)) {
    f = build_frame(spec, valid_for(spec));
    c = compile_or_throw(f, spec, *device_, aliasing);
  }

  gpu::FrameUniforms u = make_uniforms(spec, f.slicing);
  std::memcpy(uniforms_.mapped, &u, sizeof(u));

  std::map<uint32_t, Image*> imports;
  for (size_t p = 0; p < kPersistentCount; ++p)
    if (f.persistent_ids[p] != UINT32_MAX) imports[f.persistent_ids[p]] = &persistent_[p];
  if (f.cloud_density_id != UINT32_MAX) imports[f.cloud_density_id] = &cloud_density_;
  std::map<uint32_t, const Buffer*> buffers;
  if (f.terrain_vertices_id != UINT32_MAX) buffers[f.terrain_vertices_id] = &terrain_vertices_;
  if (f.terrain_indices_id != UINT32_MAX) buffers[f.terrain_indices_id] = &terrain_indices_;
  prepare_images(*device_, f.graph, c, pool_, imports, buffers);

  VkCommandBuffer cmd = begin_commands(*device_);
  RecordOptions opts = options;
  if (!opts.timer && timer_.supported()) {
    timer_.reset(cmd);
    opts.timer = &timer_;
  }
  record_graph(*device_, pipelines_, uniforms_, f.graph, c, pool_, cmd, opts);
  if (hook && hook->record)
    hook->record(cmd, *pool_.bound.at(f.hdr.id), *pool_.bound.at(f.ldr.id), opts.timer);
  if (hook)
    submit_and_wait(*device_, cmd, {hook->wait, hook->wait_stages, hook->signal});
  else
    submit_and_wait(*device_, cmd);

  RenderResult result;
  result.wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (opts.timer == &timer_) {
    std::vector<PassCounters> counts = timer_.read_counters(*device_);
    size_t i = 0;
    for (auto& [name, ms] : timer_.read_ms(*device_))
      result.pass_ms.push_back({name, ms, counts[i++]});
  }
  result.graph_text = dump_text(f.graph, c);
  result.transient_bytes = c.transient_bytes;
  result.aliased_transient_bytes = c.aliased_transient_bytes;
  result.aliasing = c.aliasing;
  if (opts.read_back_intermediates)
    result.intermediates = read_back_images(*device_, f.graph, c, pool_);
  result.shafts = f.shafts;
  result.shaft_coverage = f.shaft_coverage;
  result.shaft_fill = f.shaft_fill;
  result.shaft_slices = f.shaft_slices;

  // The persistent images this frame imported now hold its contents.
  for (size_t p = 0; p < kPersistentCount; ++p)
    if (f.persistent_ids[p] != UINT32_MAX)
      persistent_key_[p] = persistent_image(Persistent(p)).key(spec);

  if (hook && !hook->readback) return result;
  const Image& hdr = *pool_.bound.at(f.hdr.id);
  std::vector<uint8_t> hdr_bytes =
      readback_image(*device_, hdr, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                     VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
  result.hdr.width = spec.width;
  result.hdr.height = spec.height;
  result.hdr.rgba = to_rgba32f(hdr_bytes, hdr.format);
  const float unexpose = float(1.0 / double(u.pre_exposure));
  for (size_t i = 0; i < result.hdr.rgba.size(); ++i)
    if (i % 4 != 3) result.hdr.rgba[i] *= unexpose;
  const Image& ldr = *pool_.bound.at(f.ldr.id);
  result.ldr.width = spec.width;
  result.ldr.height = spec.height;
  result.ldr.rgba = readback_image(*device_, ldr, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                   VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
  if (f.shafts) {  // clamped pixels per 8x8 tile (glsl/shafts_stats.glsl)
    const Image& stats = *pool_.bound.at(f.shaft_stats.id);
    std::vector<float> tiles =
        to_rgba32f(readback_image(*device_, stats, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                  VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT),
                   stats.format);
    result.shaft_clamped_pixels = 0;
    for (size_t i = 0; i < tiles.size(); i += 4) result.shaft_clamped_pixels += int64_t(tiles[i]);
  }
  return result;
}

}  // namespace shafts
