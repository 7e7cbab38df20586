// The commands that make one frame (`render`, `graph`, `view`) and `devices`:
// their own options, the frame's from the settings registry
// (engine/app/settings.h). Each returns the exit code (README) and throws
// cli::UsageError for a bad command line; the caller adds the validation
// messages' exit code.
#pragma once
#include <string>
#include <vector>

namespace shafts {

int run_render(const std::vector<std::string>& args);
int run_graph(const std::vector<std::string>& args);
int run_devices(const std::vector<std::string>& args);
#ifdef SHAFTS_HAVE_VIEWER
int run_view(const std::vector<std::string>& args);
#endif

}  // namespace shafts
