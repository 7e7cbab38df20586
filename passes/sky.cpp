#include "passes/sky.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/vk/pass_builder.h"
#include "glsl/shared_types.h"

namespace shafts {

ImageDesc sky_dome_desc(const char* name) {
  return {name, VK_FORMAT_R16G16B16A16_SFLOAT,
          ImageExtent::absolute(SHAFTS_DOME_WIDTH, SHAFTS_DOME_HEIGHT)};
}

SkyDome sky_integrate_pass(Graph& g, ImageHandle gsun_table, SkyDome dome) {
  PassBuilder b(g, "sky_integrate", PassType::Graphics);
  b.uniforms(VK_SHADER_STAGE_FRAGMENT_BIT)
      .sampled(gsun_table, Access::SampledFragment, Sampler::Linear);
  SkyDome out;
  out.rayleigh = b.attach(dome.rayleigh, Access::ColorAttachmentWrite, {}, LoadOp::DontCare);
  out.mie = b.attach(dome.mie, Access::ColorAttachmentWrite, {}, LoadOp::DontCare);
  b.record([](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = ctx.pipeline("sky_integrate", [&](Device& d) {
      GraphicsPipelineDesc desc;
      desc.name = "sky_integrate";
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = "sky_integrate.frag";
      desc.bindings = bind.layout();
      desc.color_formats = {VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT};
      return create_graphics_pipeline(d, desc);
    });
    bind.push(ctx, pipe);
    vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  return out;
}

ImageHandle sky_pass(Graph& g, SkyDome dome, ImageHandle gsun_table, ImageHandle hdr,
                     std::optional<ImageHandle> depth, bool perspective) {
  PassBuilder b(g, "sky", PassType::Graphics);
  b.uniforms(VK_SHADER_STAGE_FRAGMENT_BIT)
      .sampled(dome.rayleigh, Access::SampledFragment, Sampler::Linear)
      .sampled(dome.mie, Access::SampledFragment, Sampler::Linear)
      .sampled(gsun_table, Access::SampledFragment, Sampler::Linear);  // the disc's transmittance
  ImageHandle out;
  if (depth) {
    // Geometry was drawn first into hdr: keep it, and shade only uncovered pixels.
    b.attach_read(*depth, Access::DepthAttachmentRead);
    out = b.attach(hdr, Access::ColorAttachmentBlend);
  } else {
    out = b.attach(hdr, Access::ColorAttachmentWrite, {}, LoadOp::DontCare);
  }
  bool tested = depth.has_value();
  VkFormat depth_format = depth ? g.image(*depth).desc.format : VK_FORMAT_UNDEFINED;
  // A pipeline of its own for a perspective view (kPerspectiveOnly, and the
  // disc's loop not unrolled): it about halves the sky's GPU time on
  // lavapipe against the one that also serves the fisheye (valley).
  b.record([tested, depth_format, perspective](PassContext& ctx, const PassBindings& bind) {
    const std::string name =
        std::string(tested ? "sky_depth_tested" : "sky") + (perspective ? "_perspective" : "");
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& d) {
      GraphicsPipelineDesc desc;
      desc.name = name;
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = "sky.frag";
      desc.bindings = bind.layout();
      desc.specialization = {{0, perspective ? 1u : 0u}};  // kPerspectiveOnly
      desc.color_formats = {VK_FORMAT_R16G16B16A16_SFLOAT};
      if (tested) {
        desc.depth_format = depth_format;
        desc.depth_test = true;
        desc.depth_compare = VK_COMPARE_OP_EQUAL;  // reverse-Z: 0 is the cleared far plane
      }
      return create_graphics_pipeline(d, desc);
    });
    bind.push(ctx, pipe);
    vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  return out;
}

double sun_disc_solid_angle(double r) {
  // 2 pi (1 - cos r) without cancellation for small r.
  const double s = std::sin(0.5 * r);
  return 4.0 * std::numbers::pi * s * s;
}

glm::dvec3 sun_disc_radiance(const AtmosphereParams& a) {
  if (!(a.sun_angular_radius > 0.0)) return glm::dvec3(0.0);
  return a.sun_irradiance / sun_disc_solid_angle(a.sun_angular_radius);
}

double sun_disc_pixel_peak(const FrameSpec& s) {
  const AtmosphereParams& a = s.atmosphere;
  const double r = a.sun_angular_radius;
  if (!s.sun_disc || !(r > 0.0)) return 0.0;
  const double irradiance = std::max({a.sun_irradiance.x, a.sun_irradiance.y, a.sun_irradiance.z});
  if (!(irradiance > 0.0)) return 0.0;
  const glm::dvec3 sun = glm::normalize(s.sun_direction);
  double pixel = 0;  // the smallest pixel's solid angle (sr)
  if (s.projection == Projection::Fisheye) {
    // Equidistant over the upward hemisphere: dtheta = pi / min(w, h) per
    // pixel radially, sin(theta) / theta of it across, smallest at the rim.
    const double d = std::numbers::pi / double(std::max(1u, std::min(s.width, s.height)));
    pixel = d * d * (2.0 / std::numbers::pi);
  } else {
    // Perspective: d = 2 tan(fov / 2) / height on the image plane, and a
    // pixel at angle theta off the axis subtends d^2 cos^3 theta.
    const double ty = std::tan(0.5 * s.camera.yfov), tx = ty * double(s.width) / double(s.height);
    const double d = 2.0 * ty / double(std::max(1u, s.height));
    const double cos_corner = 1.0 / std::sqrt(1.0 + tx * tx + ty * ty);
    pixel = d * d * cos_corner * cos_corner * cos_corner;
    // Out of view: behind the camera, or outside the frustum by more than
    // the disc's radius and a few pixels.
    const glm::dvec3 f = glm::normalize(s.camera.forward), u = glm::normalize(s.camera.up);
    const glm::dvec3 right = glm::normalize(glm::cross(f, u));
    const double z = glm::dot(sun, f);
    const double margin = std::tan(r) + 4.0 * d;
    if (!(z > 0.0)) return 0.0;
    if (std::abs(glm::dot(sun, right)) / z > tx + margin ||
        std::abs(glm::dot(sun, u)) / z > ty + margin)
      return 0.0;
  }
  return irradiance / std::max(sun_disc_solid_angle(r), pixel);
}

}  // namespace shafts
