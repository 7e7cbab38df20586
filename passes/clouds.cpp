#include "passes/clouds.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/vk/pass_builder.h"
#include "glsl/shared_types.h"

namespace shafts {

void set_cloud_uniforms(const FrameSpec& spec, gpu::FrameUniforms& u) {
  if (!spec.has_clouds()) return;
  const CloudVolume& vol = *spec.scene->clouds;
  const CloudSlicing sl = cloud_slicing(spec);
  const glm::dmat4 shift = camera_shift(spec);
  u.cloud_box_to_rel = glm::mat4(shift * cloud_box_to_world(vol));
  u.cloud_rel_to_unit = glm::mat4(glm::inverse(shift * vol.unit_cube_to_world));
  u.cloud_sun_view = glm::mat4(sl.sun_view);
  u.cloud_sun_view_inv = glm::mat4(glm::inverse(sl.sun_view));
  // The ambient term as a phase-function-like source: a / (4 pi) per sr.
  u.cloud_voxels = glm::uvec3(vol.dims);
  u.cloud_ambient = float(spec.cloud_ambient / (4.0 * std::numbers::pi));
  u.cloud_slice_normal = glm::vec3(sl.normal);
  u.cloud_d_max = float(sl.d_max);
  u.cloud_slab_thickness = float(sl.spacing);
  u.cloud_slice_count = sl.count;
  u.cloud_slab_light_path = float(sl.light_path);
  u.cloud_order = sl.back_to_front ? SHAFTS_CLOUDS_BACK_TO_FRONT : SHAFTS_CLOUDS_FRONT_TO_BACK;
  // The view moments' reference distance (glsl/cloud_view_moments.glsl): the
  // camera's distance to the box's centre.
  const auto corners = cloud_box_rel(spec);
  glm::dvec3 centre(0.0);
  for (const glm::dvec3& c : corners) centre += c / 8.0;
  u.cloud_moments_reference = float(glm::length(centre));
}

ImageDesc cloud_density_desc(const CloudVolume& v) {
  ImageDesc d;
  d.name = "cloud_density";
  d.format = VK_FORMAT_R32_SFLOAT;
  d.extent = ImageExtent::absolute(v.dims.x + 2, v.dims.y + 2, v.dims.z + 2);
  d.type = VK_IMAGE_TYPE_3D;
  return d;
}

std::vector<float> padded_cloud_density(const CloudVolume& v) {
  const size_t nx = v.dims.x + 2, ny = v.dims.y + 2, nz = v.dims.z + 2;
  std::vector<float> out(nx * ny * nz, 0.f);
  for (uint32_t z = 0; z < v.dims.z; ++z)
    for (uint32_t y = 0; y < v.dims.y; ++y)
      for (uint32_t x = 0; x < v.dims.x; ++x)
        out[((z + 1) * ny + (y + 1)) * nx + (x + 1)] = v.voxel(x, y, z);
  return out;
}

Image upload_cloud_density(Device& d, const CloudVolume& v) {
  const ImageDesc desc = cloud_density_desc(v);
  ImageCreateInfo info;
  info.name = desc.name;
  info.format = desc.format;
  info.type = desc.type;
  info.extent = {desc.extent.width, desc.extent.height, desc.extent.depth};
  info.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  Image img = create_image(d, info);
  std::vector<float> texels = padded_cloud_density(v);
  upload_image(d, img, texels.data(), texels.size() * sizeof(float),
               VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
               VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
               VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  return img;
}

ImageDesc cloud_attenuation_desc(uint32_t slices) {
  ImageDesc d;
  d.name = "cloud_attenuation";
  // One channel: G_p is grey (the clouds' extinction is the same for every
  // wavelength), and every reader takes .r (glsl/cloud_attenuation.glsl).
  // fp16; against four channels of the same value the buffer is 4x smaller
  // (cumulus: 2.6 against 10.4 MiB) and lavapipe filters one channel instead
  // of four (the cumulus frame a few per cent faster).
  d.format = VK_FORMAT_R16_SFLOAT;
  d.extent = ImageExtent::absolute(kCloudAttenuationSize, kCloudAttenuationSize);
  d.layers = std::max(2u, slices);
  return d;
}

ImageDesc cloud_view_moments_desc() {
  return {"cloud_view_moments", VK_FORMAT_R32G32B32A32_SFLOAT, ImageExtent::relative()};
}

ImageHandle cloud_attenuation_pass(Graph& g, ImageHandle density, ImageHandle attenuation) {
  ImageHandle out = attenuation;
  // One thread per texel of a layer; each marches every layer (the shader).
  ComputePass(g, "cloud_attenuation", "clouds_attenuation.comp")
      .uniforms()
      .sampled(density, Access::SampledCompute, Sampler::Linear)
      .storage(out, Access::StorageWriteCompute)
      .dispatch_over(out);
  return out;
}

CloudSlicesResult cloud_slices_pass(Graph& g, ImageHandle gsun_table, ImageHandle density,
                                    ImageHandle attenuation, ImageHandle accum,
                                    std::optional<ImageHandle> depth, const CloudSlicing& slicing,
                                    std::optional<ImageHandle> view_moments) {
  PassBuilder b(g, "cloud_slices", PassType::Graphics);
  b.uniforms(VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT)
      .sampled(gsun_table, Access::SampledVertex, Sampler::Linear)
      .sampled(density, Access::SampledFragment, Sampler::Linear)
      .sampled(attenuation, Access::SampledFragment, Sampler::Linear);
  if (depth) b.attach_read(*depth, Access::DepthAttachmentRead);
  ImageHandle out = b.attach(accum, Access::ColorAttachmentWrite);  // cleared to 0
  // Attachment 1: the view moments, cleared to 0 (glsl/cloud_view_moments.glsl
  // has why the colour's blend then weights each slab by T_c in front of it).
  const bool moments = view_moments.has_value();
  if (moments) view_moments = b.attach(*view_moments, Access::ColorAttachmentWrite);
  const bool tested = depth.has_value();
  const VkFormat depth_format = depth ? g.image(*depth).desc.format : VK_FORMAT_UNDEFINED;
  const bool over = slicing.back_to_front;
  const uint32_t count = slicing.count;
  b.record([=](PassContext& ctx, const PassBindings& bind) {
    const std::string name = std::string("clouds_slice_") + (over ? "over" : "under") +
                             (tested ? "_depth" : "") + (moments ? "_moments" : "");
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& d) {
      GraphicsPipelineDesc desc;
      desc.name = name;
      desc.vertex_shader = "clouds_slice.vert";
      desc.fragment_shader = moments ? "clouds_slice_moments.frag" : "clouds_slice.frag";
      desc.bindings = bind.layout();
      desc.color_formats = {VK_FORMAT_R32G32B32A32_SFLOAT};
      if (moments) desc.color_formats.push_back(VK_FORMAT_R32G32B32A32_SFLOAT);
      // Back to front: dst = src + (1 - src.a) dst. Front to back: dst = dst +
      // (1 - dst.a) src. Both on premultiplied slices, alpha = opacity.
      desc.blend = over ? Blend::PremultipliedOver : Blend::Under;
      if (tested) {
        desc.depth_format = depth_format;
        desc.depth_test = true;
        desc.depth_compare = VK_COMPARE_OP_GREATER;  // reverse-Z: in front of the terrain
      }
      return create_graphics_pipeline(d, desc);
    });
    bind.push(ctx, pipe);
    // Instance k is slice k, sun side first; instances rasterize in order.
    vkCmdDraw(ctx.cmd, 12, count, 0, 0);
  });
  return {out, view_moments};
}

ImageHandle cloud_composite_pass(Graph& g, ImageHandle accum, ImageHandle hdr,
                                 std::array<uint32_t, 4> scissor) {
  PassBuilder b(g, "cloud_composite", PassType::Graphics);
  b.sampled(accum, Access::SampledFragment, Sampler::Nearest);
  ImageHandle out = b.attach(hdr, Access::ColorAttachmentBlend);
  b.record([scissor](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = ctx.pipeline("clouds_composite", [&](Device& d) {
      GraphicsPipelineDesc desc;
      desc.name = "clouds_composite";
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = "clouds_composite.frag";
      desc.bindings = bind.layout();
      desc.color_formats = {VK_FORMAT_R16G16B16A16_SFLOAT};
      desc.blend = Blend::PremultipliedOver;
      return create_graphics_pipeline(d, desc);
    });
    bind.push(ctx, pipe);
    VkRect2D rect{{int32_t(std::min(scissor[0], ctx.extent.width)),
                   int32_t(std::min(scissor[1], ctx.extent.height))},
                  {scissor[2], scissor[3]}};
    rect.extent.width = std::min(rect.extent.width, ctx.extent.width - uint32_t(rect.offset.x));
    rect.extent.height = std::min(rect.extent.height, ctx.extent.height - uint32_t(rect.offset.y));
    if (rect.extent.width == 0 || rect.extent.height == 0) return;
    vkCmdSetScissor(ctx.cmd, 0, 1, &rect);
    vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  return out;
}

ImageHandle cloud_march_pass(Graph& g, ImageHandle gsun_table, ImageHandle density,
                             ImageHandle attenuation, ImageHandle accum,
                             std::optional<ImageHandle> depth) {
  PassBuilder b(g, "cloud_march", PassType::Graphics);
  b.uniforms(VK_SHADER_STAGE_FRAGMENT_BIT)
      .sampled(gsun_table, Access::SampledFragment, Sampler::Linear)
      .sampled(density, Access::SampledFragment, Sampler::Linear)
      .sampled(attenuation, Access::SampledFragment, Sampler::Linear);
  if (depth) b.sampled(*depth, Access::DepthSampledFragment, Sampler::Nearest);
  ImageHandle out = b.attach(accum, Access::ColorAttachmentWrite);
  const bool tested = depth.has_value();
  b.record([tested](PassContext& ctx, const PassBindings& bind) {
    const std::string name = tested ? "clouds_march_depth" : "clouds_march";
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& d) {
      GraphicsPipelineDesc desc;
      desc.name = name;
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = tested ? "clouds_march_depth.frag" : "clouds_march.frag";
      desc.bindings = bind.layout();
      desc.color_formats = {VK_FORMAT_R32G32B32A32_SFLOAT};
      return create_graphics_pipeline(d, desc);
    });
    bind.push(ctx, pipe);
    vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  return out;
}

ImageHandle cloud_attenuation(Graph& g, const FrameSpec& spec, ImageHandle density) {
  ImageHandle attenuation = g.create_image(cloud_attenuation_desc(cloud_slicing(spec).count));
  return cloud_attenuation_pass(g, density, attenuation);
}

CloudOutputs clouds_pass(Graph& g, const FrameSpec& spec, ImageHandle gsun_table,
                         ImageHandle density, ImageHandle hdr, std::optional<ImageHandle> depth,
                         bool view_moments, std::optional<ImageHandle> attenuation) {
  if (!spec.has_clouds()) throw std::logic_error("clouds_pass: the frame has no clouds");
  const CloudSlicing slicing = cloud_slicing(spec);
  CloudOutputs out;
  out.attenuation = attenuation ? *attenuation : cloud_attenuation(g, spec, density);
  ImageHandle accum =
      g.create_image({"cloud_accum", VK_FORMAT_R32G32B32A32_SFLOAT, ImageExtent::relative()});
  if (spec.projection == Projection::Fisheye) {
    // No slicing serves a hemisphere of rays: each pixel marches its own.
    // (No shafts in a fisheye, so no view moments either.)
    accum = cloud_march_pass(g, gsun_table, density, out.attenuation, accum, depth);
    out.hdr = cloud_composite_pass(g, accum, hdr, cloud_screen_rect(spec));
    return out;
  }
  std::optional<ImageHandle> moments;
  if (view_moments) moments = g.create_image(cloud_view_moments_desc());
  const CloudSlicesResult slices =
      cloud_slices_pass(g, gsun_table, density, out.attenuation, accum, depth, slicing, moments);
  out.view_moments = slices.view_moments;
  out.hdr = cloud_composite_pass(g, slices.accum, hdr, cloud_screen_rect(spec));
  return out;
}

}  // namespace shafts
