#include "passes/output.h"

#include "engine/vk/pass_builder.h"

namespace shafts {

ImageHandle output_pass(Graph& g, ImageHandle hdr, ImageHandle ldr) {
  ImageHandle out = ldr;
  ComputePass(g, "output", "output.comp")
      .uniforms()
      .sampled(hdr, Access::SampledCompute, Sampler::Nearest)
      .storage(out, Access::StorageWriteCompute)
      .dispatch_over(out);
  return out;
}

}  // namespace shafts
