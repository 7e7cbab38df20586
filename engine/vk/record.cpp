#include "engine/vk/record.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "engine/vk/barrier.h"
#include "engine/vk/gpu_timer.h"
#include "engine/vk/pipelines.h"
#include "engine/vk/vk_check.h"

namespace shafts {
namespace {

std::string pool_key(const ImageDesc& d, const PhysicalImage& ph) {
  std::ostringstream o;
  o << d.name << '|' << int(d.format) << '|' << int(d.type) << '|' << ph.width << 'x' << ph.height
    << 'x' << ph.depth << '|' << ph.layers << '|' << ph.usage;
  return o.str();
}

VkImageAspectFlags aspect_of(VkFormat f) {
  if (has_stencil_format(f)) return VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT;
  return is_depth_format(f) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
}

VkImageMemoryBarrier2 to_vk(const Barrier& b, const Image& img) {
  const uint32_t layers = b.layer_count == UINT32_MAX ? VK_REMAINING_ARRAY_LAYERS : b.layer_count;
  return image_barrier(img.image, image_layers(aspect_of(img.format), b.base_layer, layers),
                       b.old_layout, b.new_layout, b.src_stages, b.src_access, b.dst_stages,
                       b.dst_access);
}

void emit_barriers(Device& d, VkCommandBuffer cmd, const ImagePool& pool,
                   const std::vector<Barrier>& barriers, std::optional<uint32_t> skip) {
  (void)d;
  std::vector<VkImageMemoryBarrier2> vk;
  for (uint32_t i = 0; i < barriers.size(); ++i) {
    if (skip && *skip == i) continue;
    vk.push_back(to_vk(barriers[i], *pool.bound.at(barriers[i].image)));
  }
  if (!vk.empty()) pipeline_barrier(cmd, vk);
}

}  // namespace

const Image& PassContext::image(ImageHandle h) const {
  // A record function sees only what its pass declared: an image it reads
  // without declaring would get no barrier.
  const Pass& p = graph.passes()[pass];
  if (!p.declares(h))
    throw std::logic_error("pass '" + p.name + "' records with " +
                           (h.id < graph.images().size() ? "'" + graph.images()[h.id].desc.name +
                                                               "' v" + std::to_string(h.version)
                                                         : std::string("an invalid image handle")) +
                           ", which it did not declare");
  return *pool.bound.at(h.id);
}

const Buffer& PassContext::buffer(BufferHandle h) const {
  const Pass& p = graph.passes()[pass];
  for (const BufferUse& u : p.buffer_reads)
    if (u.buffer == h) return *pool.buffers.at(h.id);
  throw std::logic_error("pass '" + p.name + "' records with " +
                         (h.id < graph.buffers().size()
                              ? "buffer '" + graph.buffers()[h.id].name + "'"
                              : std::string("an invalid buffer handle")) +
                         ", which it did not declare");
}

VkImageLayout PassContext::layout(ImageHandle h) const {
  for (const ImageUse& u : graph.passes()[pass].uses)
    if (u.image.id == h.id) return access_info(u.access).layout;
  throw std::logic_error("pass '" + graph.passes()[pass].name + "' does not use image '" +
                         graph.images()[h.id].desc.name + "'");
}

const Pipeline& PassContext::pipeline(const std::string& name,
                                      const std::function<Pipeline(Device&)>& make) {
  auto it = pipelines.by_name.find(name);
  if (it == pipelines.by_name.end()) it = pipelines.by_name.emplace(name, make(device)).first;
  return it->second;
}

void destroy_pipelines(Device& d, PipelineCache& cache) {
  for (auto& [name, p] : cache.by_name) destroy_pipeline(d, p);
  cache.by_name.clear();
}

std::vector<IntermediateImage> read_back_images(Device& d, const Graph& g, const CompiledGraph& c,
                                                const ImagePool& pool) {
  std::vector<IntermediateImage> out;
  for (const PhysicalImage& ph : c.images) {
    const ImageNode& node = g.images()[ph.image];
    if (node.desc.type == VK_IMAGE_TYPE_3D) continue;
    // Replay the plan for this image: its last access, and who last wrote it.
    Access last = node.imported ? node.import_state.last_access : Access::None;
    std::string writer = node.imported ? "imported" : "";
    int writer_pos = -1;
    for (uint32_t pos = 0; pos < c.order.size(); ++pos)
      for (const ImageUse& u : g.passes()[c.order[pos].pass].uses)
        if (u.image.id == ph.image) {
          last = u.access;
          if (access_info(u.access).writes) {
            writer = g.passes()[c.order[pos].pass].name;
            writer_pos = int(pos);
          }
        }
    if (node.export_access) last = *node.export_access;
    if (last == Access::None) continue;  // never holds defined contents
    const AccessInfo& info = access_info(last);
    const Image& img = *pool.bound.at(ph.image);
    if (!(img.usage & VK_IMAGE_USAGE_TRANSFER_SRC_BIT)) continue;  // an import made without it
    for (uint32_t layer = 0; layer < ph.layers; ++layer) {
      IntermediateImage im;
      char pos[16];
      std::snprintf(pos, sizeof pos, "%02d", writer_pos + 1);
      im.file_stem = std::string(pos) + "_" + writer + "_" + node.desc.name;
      if (ph.layers > 1) im.file_stem += "_layer" + std::to_string(layer);
      im.width = ph.width;
      im.height = ph.height;
      im.rgba = to_rgba32f(readback_image(d, img, info.layout, info.stages, info.access, layer),
                           img.format);
      out.push_back(std::move(im));
    }
  }
  return out;
}

VkImageUsageFlags planned_usage(const CompiledGraph& c, ImageHandle h) {
  const PhysicalImage* ph = c.physical(h.id);
  return ph ? ph->usage : 0;
}

ImageCreateInfo graph_image_info(const ImageDesc& desc, const PhysicalImage& ph) {
  ImageCreateInfo info;
  info.name = desc.name;
  info.format = desc.format;
  info.type = desc.type;
  info.extent = {ph.width, ph.height, ph.depth};
  info.layers = ph.layers;
  // Every graph image can also be copied out, so any of them can be
  // read back (`render --dump-intermediates`, tests) without recreating
  // the pool; on lavapipe and desktop GPUs the extra usage costs nothing
  // measurable, on tilers it may disable lossless compression.
  info.usage = ph.usage | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  return info;
}

namespace {

ImageCreateInfo transient_info(const ImageDesc& desc, const PhysicalImage& ph) {
  ImageCreateInfo info = graph_image_info(desc, ph);
  // Transient images may share memory (aliasing). Synchronization validation
  // in layer 1.3.239 tracks images by the memory they are bound to, so it sees
  // hazards between any two aliases; 1.4.309 tracks each optimally tiled image
  // in an address range of its own, shared by two images only when both carry
  // this flag, have equal create infos and are bound at one place. With the
  // flag it sees hazards between such pairs; the CPU verifier covers the rest.
  info.flags = VK_IMAGE_CREATE_ALIAS_BIT;
  return info;
}

void destroy_aliased(Device& d, ImagePool& pool) {
  for (auto& [name, image] : pool.aliased) destroy_image(d, image);
  pool.aliased.clear();
  for (VkDeviceMemory m : pool.blocks) free_memory(d, m);
  pool.blocks.clear();
  pool.aliased_key.clear();
}

}  // namespace

MemoryQuery device_memory_query(const Device& d) {
  return [&d](const ImageDesc& desc, const PhysicalImage& ph) {
    ImageRequirements r = image_requirements(d, transient_info(desc, ph));
    return ImageMemory{r.size, r.alignment, r.memory_type};
  };
}

namespace {

// The usage a buffer access needs of the buffer.
VkBufferUsageFlags buffer_usage(Access a) {
  switch (a) {
    case Access::VertexBufferRead:
      return VK_BUFFER_USAGE_VERTEX_BUFFER_BIT;
    case Access::IndexBufferRead:
      return VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
    default:
      return 0;
  }
}

void bind_buffers(const Graph& g, ImagePool& pool,
                  const std::map<uint32_t, const Buffer*>& buffer_imports) {
  pool.buffers.clear();
  for (uint32_t id = 0; id < g.buffers().size(); ++id) {
    const BufferNode& node = g.buffers()[id];
    auto it = buffer_imports.find(id);
    if (it == buffer_imports.end() || !it->second || !it->second->buffer)
      throw std::logic_error("imported buffer '" + node.name + "' has no buffer");
    if (it->second->size < node.size)
      throw std::logic_error("imported buffer '" + node.name + "' is smaller than declared");
    for (const Pass& p : g.passes())
      for (const BufferUse& u : p.buffer_reads)
        if (u.buffer.id == id &&
            (it->second->usage & buffer_usage(u.access)) != buffer_usage(u.access))
          throw std::logic_error("imported buffer '" + node.name + "' lacks the usage " +
                                 std::string(access_name(u.access)) + " needs");
    pool.buffers[id] = it->second;
  }
}

}  // namespace

void prepare_images(Device& d, const Graph& g, const CompiledGraph& c, ImagePool& pool,
                    const std::map<uint32_t, Image*>& imports,
                    const std::map<uint32_t, const Buffer*>& buffer_imports) {
  bind_buffers(g, pool, buffer_imports);
  pool.bound.clear();
  // The shared blocks and what they hold: recreated as a whole when the plan
  // changes (a frame of another size, method or override), kept otherwise;
  // one set, so the memory held is the current frame's (the bench's peak).
  // The bench interleaves configurations, so each of its frames recreates the
  // set: valley 640x480, subtract and subtract32 (n = 16) alternating, 10
  // frames each way on lavapipe, loaded: wall 570 (483-670) ms a frame with
  // aliasing, 587 (503-643) without; the recreation is lost in the noise.
  std::ostringstream plan;
  for (const MemoryBlock& b : c.blocks) plan << "block " << b.memory_type << ':' << b.size << ';';
  for (const PhysicalImage& ph : c.images)
    if (ph.block != UINT32_MAX)
      plan << pool_key(g.images()[ph.image].desc, ph) << '@' << ph.block << ':' << ph.offset << ';';
  const bool new_plan = plan.str() != pool.aliased_key;
  if (new_plan) destroy_aliased(d, pool);
  // Measured before this was restarted here, the bench's interleaved runs
  // gave each configuration the peak of the one before it while its blocks
  // were still held (cumulus 1280x720: epipolar n = 64 254 MiB after froxel
  // n = 128, 146.5 MiB on its own).
  d.memory_peak = d.memory_current;
  if (new_plan) {
    for (size_t b = 0; b < c.blocks.size(); ++b) {
      std::string name = "aliased block " + std::to_string(b);
      pool.blocks.push_back(
          allocate_block(d, c.blocks[b].size, c.blocks[b].memory_type, name.c_str()));
    }
    pool.aliased_key = plan.str();
  }
  for (const PhysicalImage& ph : c.images) {
    const ImageNode& node = g.images()[ph.image];
    if (node.imported) {
      auto it = imports.find(ph.image);
      if (it == imports.end() || !it->second)
        throw std::logic_error("imported image '" + node.desc.name + "' has no physical image");
      if ((it->second->usage & ph.usage) != ph.usage)
        throw std::logic_error("imported image '" + node.desc.name +
                               "' lacks usage flags the graph needs");
      pool.bound[ph.image] = it->second;
      continue;
    }
    if (ph.block != UINT32_MAX) {
      if (auto own = pool.transient.find(node.desc.name); own != pool.transient.end()) {
        destroy_image(d, own->second.image);  // from a frame that gave it memory of its own
        pool.transient.erase(own);
      }
      auto it = pool.aliased.find(node.desc.name);
      if (it == pool.aliased.end()) {
        SharedMemory at{pool.blocks.at(ph.block), ph.offset, ph.memory.size,
                        c.blocks[ph.block].memory_type};
        // An image the block cannot take (the device asks more of the real
        // image than of its description) gets memory of its own: still
        // correct, only without the saving.
        it =
            pool.aliased.emplace(node.desc.name, create_image(d, transient_info(node.desc, ph), at))
                .first;
      }
      pool.bound[ph.image] = &it->second;
      continue;
    }
    std::string key = pool_key(node.desc, ph);
    auto it = pool.transient.find(node.desc.name);
    if (it != pool.transient.end() && it->second.key != key) {
      destroy_image(d, it->second.image);
      pool.transient.erase(it);
      it = pool.transient.end();
    }
    if (it == pool.transient.end())
      it = pool.transient
               .emplace(node.desc.name,
                        ImagePool::Entry{create_image(d, transient_info(node.desc, ph)), key})
               .first;
    pool.bound[ph.image] = &it->second.image;
  }
}

void destroy_pool(Device& d, ImagePool& pool) {
  for (auto& [name, e] : pool.transient) destroy_image(d, e.image);
  pool.transient.clear();
  destroy_aliased(d, pool);
  pool.bound.clear();
}

void record_graph(Device& d, PipelineCache& pipelines, const Buffer& uniforms, const Graph& g,
                  const CompiledGraph& c, const ImagePool& pool, VkCommandBuffer cmd,
                  const RecordOptions& options) {
  for (uint32_t pos = 0; pos < c.order.size(); ++pos) {
    const PlannedPass& pp = c.order[pos];
    const Pass& pass = g.passes()[pp.pass];
    std::optional<uint32_t> skip;
    if (options.drop_barrier && options.drop_barrier->first == pos)
      skip = options.drop_barrier->second;

    begin_label(d, cmd, pass.name.c_str());
    emit_barriers(d, cmd, pool, pp.barriers, skip);
    if (options.timer) options.timer->begin(cmd, pass.name);

    PassContext ctx{d, pipelines, uniforms, cmd, g, c, pool, pp.pass};
    ctx.extent = {c.output_width, c.output_height};
    if (pass.type == PassType::Graphics) {
      // The pass's attachments, in declaration order; colour first, then depth.
      std::vector<RenderPassAttachment> colors;
      std::optional<RenderPassAttachment> depth;
      std::vector<VkImageView> views;
      std::vector<VkClearValue> clears;
      VkImageView depth_view = VK_NULL_HANDLE;
      VkClearValue depth_clear{};
      for (const ImageUse& u : pass.uses) {
        const AccessInfo& info = access_info(u.access);
        if (!info.attachment) continue;
        const Image& img = *pool.bound.at(u.image.id);
        VkAttachmentLoadOp load = VK_ATTACHMENT_LOAD_OP_LOAD;
        if (u.access == Access::ColorAttachmentWrite)
          load = u.load == LoadOp::Clear ? VK_ATTACHMENT_LOAD_OP_CLEAR
                                         : VK_ATTACHMENT_LOAD_OP_DONT_CARE;
        if (u.access == Access::DepthAttachmentWrite ||
            u.access == Access::DepthStencilAttachmentWrite)
          load = VK_ATTACHMENT_LOAD_OP_CLEAR;
        VkImageView view = img.view;
        if (u.layer_count != UINT32_MAX && img.layers > 1) view = img.layer_views.at(u.base_layer);
        ctx.extent = {img.extent.width, img.extent.height};
        if (info.depth) {
          depth = RenderPassAttachment{
              img.format, load, info.layout,
              info.writes ? VK_ATTACHMENT_STORE_OP_STORE : VK_ATTACHMENT_STORE_OP_NONE};
          depth_view = view;
          depth_clear.depthStencil = {u.clear.depth, 0};
        } else {
          colors.push_back({img.format, load, info.layout});
          views.push_back(view);
          VkClearValue cv{};
          for (int k = 0; k < 4; ++k) cv.color.float32[k] = u.clear.color[k];
          clears.push_back(cv);
        }
      }
      if (depth) {
        views.push_back(depth_view);
        clears.push_back(depth_clear);
      }
      ctx.render_pass = get_render_pass(d, colors, depth);
      VkFramebuffer fb =
          get_framebuffer(d, ctx.render_pass, views, ctx.extent.width, ctx.extent.height);
      VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
      begin.renderPass = ctx.render_pass;
      begin.framebuffer = fb;
      begin.renderArea = {{0, 0}, ctx.extent};
      begin.clearValueCount = uint32_t(clears.size());
      begin.pClearValues = clears.data();
      vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
      VkViewport vp{0, 0, float(ctx.extent.width), float(ctx.extent.height), 0, 1};
      VkRect2D sc{{0, 0}, ctx.extent};
      vkCmdSetViewport(cmd, 0, 1, &vp);
      vkCmdSetScissor(cmd, 0, 1, &sc);
      // Queries begun inside a render pass end in the same subpass.
      const bool count = options.timer && options.counters;
      if (count) options.timer->begin_counters(cmd);
      if (pass.record) pass.record(ctx);
      if (count) options.timer->end_counters(cmd);
      vkCmdEndRenderPass(cmd);
    } else {
      if (pass.record) pass.record(ctx);
    }
    if (options.timer) options.timer->end(cmd);
    end_label(d, cmd);
  }
  begin_label(d, cmd, "end of frame");
  std::optional<uint32_t> skip;
  if (options.drop_barrier && options.drop_barrier->first == c.order.size())
    skip = options.drop_barrier->second;
  emit_barriers(d, cmd, pool, c.final_barriers, skip);
  end_label(d, cmd);
}

}  // namespace shafts
