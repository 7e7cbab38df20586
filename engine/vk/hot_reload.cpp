#include "engine/vk/hot_reload.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "engine/vk/pipelines.h"

extern char** environ;

namespace shafts {
namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

bool is_include(const std::string& name) {
  std::string ext = fs::path(name).extension().string();
  return ext == ".glsl" || ext == ".h";
}

// The files `text` includes with #include "NAME".
std::vector<std::string> includes_of(const std::string& text) {
  static const std::regex re(R"re(^[ \t]*#[ \t]*include[ \t]*"([^"]+)")re", std::regex::multiline);
  std::vector<std::string> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator();
       ++it)
    out.push_back((*it)[1].str());
  return out;
}

// Runs `argv` (argv[0] is the program's path) with stdout and stderr into
// `log`; returns the exit status (-1 when it could not be started or died).
int run_to_file(const std::vector<std::string>& argv, const fs::path& log) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

bool is_shader_stage(const std::string& name) {
  std::string ext = fs::path(name).extension().string();
  return ext == ".vert" || ext == ".frag" || ext == ".comp";
}

std::optional<fs::path> ShaderReloader::find_in_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::stringstream s(path);
  std::string dir;
  while (std::getline(s, dir, ':')) {
    if (dir.empty()) continue;
    fs::path candidate = fs::path(dir) / name;
    if (access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate)) return candidate;
  }
  return std::nullopt;
}

ShaderReloader::ShaderReloader(fs::path source_dir, fs::path out_dir, fs::path compiler)
    : source_dir_(std::move(source_dir)),
      out_dir_(std::move(out_dir)),
      compiler_(std::move(compiler)) {
  if (!fs::is_directory(source_dir_))
    throw std::runtime_error("hot reload: " + source_dir_.string() + " is not a folder");
  fs::create_directories(out_dir_);
  for (const EmbeddedShader& e : embedded_shaders()) {
    Shader shader{e.name, e.source, {}};
    for (std::string_view d = e.defines; !d.empty();) {
      const size_t end = std::min(d.find(' '), d.size());
      if (end > 0) shader.defines.push_back("-D" + std::string(d.substr(0, end)));
      d.remove_prefix(std::min(end + 1, d.size()));
    }
    shaders_.push_back(std::move(shader));
  }
  mtimes_ = scan();
}

std::map<std::string, fs::file_time_type> ShaderReloader::scan() const {
  std::map<std::string, fs::file_time_type> out;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(source_dir_, ec)) {
    std::string name = e.path().filename().string();
    if (!e.is_regular_file(ec) || !(is_shader_stage(name) || is_include(name))) continue;
    fs::file_time_type t = e.last_write_time(ec);
    if (!ec) out[name] = t;
  }
  return out;
}

ShaderReloadResult ShaderReloader::poll() {
  std::map<std::string, fs::file_time_type> now = scan();
  std::set<std::string> changed;
  for (const auto& [name, t] : now) {
    auto it = mtimes_.find(name);
    if (it == mtimes_.end() || it->second != t) changed.insert(name);
  }
  mtimes_ = std::move(now);
  if (changed.empty()) return {};

  // Which stage files see a changed file, through any chain of includes.
  std::map<std::string, std::vector<std::string>> includes;
  for (const auto& [name, t] : mtimes_) includes[name] = includes_of(read_text(source_dir_ / name));
  std::set<std::string> affected_sources;
  for (const auto& [name, t] : mtimes_) {
    if (!is_shader_stage(name)) continue;
    std::set<std::string> seen{name};
    std::vector<std::string> todo{name};
    bool affected = false;
    while (!todo.empty() && !affected) {
      std::string f = todo.back();
      todo.pop_back();
      affected = changed.count(f) > 0;
      for (const std::string& inc : includes[f])
        if (seen.insert(inc).second) todo.push_back(inc);
    }
    if (affected) affected_sources.insert(name);
  }
  std::vector<const Shader*> shaders;
  for (const Shader& s : shaders_)
    if (affected_sources.count(s.source)) shaders.push_back(&s);
  ShaderReloadResult r = compile(shaders);
  r.changed = true;
  return r;
}

ShaderReloadResult ShaderReloader::rebuild_all() {
  mtimes_ = scan();
  std::vector<const Shader*> shaders;
  for (const Shader& s : shaders_)
    if (mtimes_.count(s.source)) shaders.push_back(&s);
  ShaderReloadResult r = compile(shaders);
  r.changed = true;
  return r;
}

ShaderReloadResult ShaderReloader::compile(const std::vector<const Shader*>& shaders) {
  ShaderReloadResult r;
  for (const Shader* s : shaders) r.compiled.push_back(s->name);
  if (shaders.empty()) return r;
  const fs::path log = out_dir_ / "glslang.log";
  std::vector<std::pair<fs::path, fs::path>> staged;  // temporary -> final
  for (const Shader* s : shaders) {
    fs::path tmp = out_dir_ / (s->name + ".spv.new");
    std::vector<std::string> argv = {compiler_.string(), "--quiet", "--target-env", "vulkan1.3",
                                     "-I" + source_dir_.string()};
    argv.insert(argv.end(), s->defines.begin(), s->defines.end());
    argv.insert(argv.end(), {"-o", tmp.string(), (source_dir_ / s->source).string()});
    int status = run_to_file(argv, log);
    std::string text = read_text(log);
    if (status != 0) {
      r.ok = false;
      r.log += s->name + ": " +
               (status < 0 ? "could not run " + compiler_.string() + "\n"
                           : (text.empty() ? "compile failed\n" : text));
    } else {
      staged.emplace_back(tmp, out_dir_ / (s->name + ".spv"));
    }
  }
  std::error_code ec;
  fs::remove(log, ec);
  if (!r.ok) {
    for (const auto& [tmp, final_path] : staged) fs::remove(tmp, ec);
    return r;
  }
  previous_.clear();
  for (const auto& [tmp, final_path] : staged) {
    std::string name = final_path.filename().string();
    previous_[name] = fs::exists(final_path) ? std::optional(read_text(final_path)) : std::nullopt;
    fs::rename(tmp, final_path);  // atomic: a reader sees the old file or the new one
  }
  return r;
}

void ShaderReloader::revert_last() {
  for (const auto& [name, old] : previous_) {
    fs::path p = out_dir_ / name;
    std::error_code ec;
    if (!old) {
      fs::remove(p, ec);
      continue;
    }
    fs::path tmp = out_dir_ / (name + ".old");
    std::ofstream(tmp, std::ios::binary) << *old;
    fs::rename(tmp, p, ec);
  }
  previous_.clear();
}

}  // namespace shafts
