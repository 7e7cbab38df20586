#include "passes/shafts_blur.h"

#include <string>

#include "engine/vk/pass_builder.h"

namespace shafts {

namespace {

ImageHandle blur_axis(Graph& g, const char* pass, ImageHandle src, ImageHandle ray_end,
                      std::optional<ImageHandle> moments, ImageDesc desc, int axis) {
  // RGBA32F for an RGBA32F sum (subtract32, or the sum overridden to it),
  // else RGBA16F: a sum overridden to a format the device cannot use is
  // refused by the graph's validation, in one line, before anything runs.
  const bool fp32 = g.image(src).desc.format == VK_FORMAT_R32G32B32A32_SFLOAT;
  desc.format = fp32 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R16G16B16A16_SFLOAT;
  const bool clouds = moments.has_value();
  ImageHandle out = g.create_image(desc);
  ComputePass b(g, pass,
                fp32 ? (clouds ? "shafts_blur32_clouds.comp" : "shafts_blur32.comp")
                     : (clouds ? "shafts_blur_clouds.comp" : "shafts_blur.comp"));
  b.sampled(src, Access::SampledCompute, Sampler::Nearest)
      .sampled(ray_end, Access::SampledCompute, Sampler::Nearest)
      .storage(out, Access::StorageWriteCompute);
  if (moments) b.sampled(*moments, Access::SampledCompute, Sampler::Nearest);
  b.push(gpu::ShaftBlurPush{axis == 0 ? 1 : 0, axis == 0 ? 0 : 1}).dispatch_over(out);
  return out;
}

}  // namespace

ImageHandle shafts_blur_pass(Graph& g, ImageHandle sum, ImageHandle ray_end,
                             std::optional<ImageHandle> cloud_view_moments, const char* name) {
  ImageDesc desc = g.image(sum).desc;
  desc.name = "shafts_blur_x";
  ImageHandle x = blur_axis(g, "shafts_blur_x", sum, ray_end, cloud_view_moments, desc, 0);
  desc.name = name;
  return blur_axis(g, "shafts_blur_y", x, ray_end, cloud_view_moments, desc, 1);
}

}  // namespace shafts
