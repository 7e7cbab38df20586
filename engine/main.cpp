// shafts: the command line. Subcommands: render, graph, devices, view, bench,
// stability, batch; each lives with its front end (engine/app/, bench/).
// Exit codes (README): 0 success; 1 the work failed (bad input file, device
// error); 2 bad command line; 3 validation messages were reported.
#include <iostream>
#include <string>
#include <vector>

#include "bench/bench.h"
#include "engine/app/batch.h"
#include "engine/app/cli.h"
#include "engine/app/frame_commands.h"
#include "engine/app/stability.h"
#include "engine/core/text.h"
#include "engine/vk/device.h"

namespace shafts {
namespace {

int finish(int code) {
  int messages = validation_message_count();
  if (messages > 0) {
    std::cerr << "shafts: " << messages << " validation message(s) reported\n";
    return code == 0 ? 3 : code;
  }
  return code;
}

const char* kUsage =
    "usage: shafts <command> [options]\n"
    "A Vulkan renderer for shafts of light (Moro, Miyazaki, Dobashi, Nishita 2006).\n\n"
    "commands:\n"
    "  render [SCENE] -o OUT.exr   render a frame (scenes/valley.gltf without SCENE)\n"
    "  graph [SCENE]               print the frame's compiled render graph\n"
#ifdef SHAFTS_HAVE_VIEWER  // listed only where it exists
    "  view [SCENE]                interactive viewer (GLFW window, Dear ImGui controls)\n"
#endif
    "  devices                     list Vulkan devices\n"
    "  bench [SCENE...]            fps against slices, error against run time, per method\n"
    "  stability                   the stiff and extreme cases, every method: the table\n"
    "  batch SCENES... -o OUTDIR   render scenes and manifest variants; skips up-to-date images\n\n"
    "  shafts <command> --help     options of a command\n"
    "  shafts --version            print the version\n\n"
    "See README.md.\n";

}  // namespace
}  // namespace shafts

int main(int argc, char** argv) {
  using namespace shafts;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  std::string command = args[0];
  args.erase(args.begin());
  try {
    if (command == "-h" || command == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (command == "--version") {
      std::cout << "shafts " << SHAFTS_VERSION << "\n";
      return 0;
    }
    if (command == "render") return finish(run_render(args));
    if (command == "graph") return finish(run_graph(args));
#ifdef SHAFTS_HAVE_VIEWER
    if (command == "view") return finish(run_view(args));
#endif
    if (command == "devices") return run_devices(args);
    if (command == "bench") return finish(run_bench(args));
    if (command == "stability") return finish(run_stability_command(args));
    if (command == "batch") return finish(run_batch(args));
    std::cerr << "shafts: unknown command '" << escape_controls(command)
              << "' (see shafts --help)\n";
    return 2;
  } catch (const cli::UsageError& e) {
    // One line, whatever bytes the arguments held.
    std::cerr << "shafts " << escape_controls(command) << ": " << escape_controls(e.what()) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::string msg = e.what();
    while (!msg.empty() && msg.back() == '\n') msg.pop_back();
    std::cerr << "shafts " << escape_controls(command) << ": " << escape_controls(msg) << "\n";
    return finish(1);
  }
}
