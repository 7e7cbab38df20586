// Finding one of a render's kept intermediate images (RenderResult::
// intermediates, written with keep_intermediates) by its image's name.
#pragma once
#include <stdexcept>
#include <string>

#include "engine/frame/renderer.h"

namespace shafts::test {

// The kept image whose stem ends with `image` ("NN_pass_image"), as a copy:
// callers name the image with a temporary string, so a reference returned
// here would be one the compiler cannot prove outlives it.
inline IntermediateImage intermediate(const RenderResult& r, const std::string& image) {
  for (const IntermediateImage& i : r.intermediates)
    if (i.file_stem.size() > image.size() &&
        i.file_stem.compare(i.file_stem.size() - image.size() - 1, std::string::npos,
                            "_" + image) == 0)
      return i;
  throw std::runtime_error("no intermediate image " + image);
}

}  // namespace shafts::test
