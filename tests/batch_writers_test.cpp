// Several `shafts batch` processes on one output folder: each image rendered
// once, its record naming and hashing the images it was written with, nothing
// left behind. The binary run as a process on tiny images.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "engine/app/sha256.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// `shafts batch ARGS`, validation on, in `dir`, its output to NAME.out and NAME.err.
std::string batch_command(const std::string& args, const TempDir& dir, const std::string& name) {
  return "cd " + q(dir.path) + " && SHAFTS_VALIDATE=1 " + q(SHAFTS_BINARY) + " batch " + args +
         " >" + name + ".out 2>" + name + ".err";
}

// The summary line's counts: rendered, up to date, failed.
std::array<int, 3> counts(const std::string& out) {
  std::smatch m;
  std::regex re("(\\d+) rendered, (\\d+) up to date, (\\d+) failed");
  if (!std::regex_search(out, m, re)) return {-1, -1, -1};
  return {std::stoi(m[1]), std::stoi(m[2]), std::stoi(m[3])};
}

// Every file of `out` is an image or a record of one of `names`, each record
// names its images and their SHA-256 as they are.
void expect_whole_pairs(const fs::path& out, const std::vector<std::string>& names) {
  std::set<std::string> files, expected;
  for (const auto& e : fs::directory_iterator(out)) files.insert(e.path().filename());
  for (const std::string& n : names)
    for (const char* ext : {".exr", ".png", ".json"}) expected.insert(n + ext);
  EXPECT_EQ(files, expected);
  for (const std::string& n : names) {
    nlohmann::json rec = nlohmann::json::parse(slurp(out / (n + ".json")), nullptr, false);
    ASSERT_TRUE(rec.is_object()) << n;
    EXPECT_EQ(rec["name"], n);
    for (const char* ext : {"exr", "png"}) {
      EXPECT_EQ(rec["files"][ext], n + "." + ext);
      EXPECT_EQ(rec["files_sha256"][ext], sha256_file(out / (n + "." + ext)).value()) << n << ext;
    }
  }
}

void write_sweep(const TempDir& dir) {
  fs::copy_file(fs::path(SHAFTS_SOURCE_DIR) / "scenes" / "sky.gltf", dir / "sky.gltf");
  std::ofstream(dir / "m.json") << R"({"scenes": ["sky.gltf"],
    "variants": {"sun_altitude": [5, 9, 20, 30, 40, 50], "size": ["16x9", "8x8"]}})";
}

std::vector<std::string> sweep_names() {
  std::vector<std::string> names;
  for (const char* alt : {"5", "9", "20", "30", "40", "50"})
    for (const char* size : {"16x9", "8x8"})
      names.push_back(std::string("sky_alt") + alt + "_" + size);
  return names;
}

// Two batches of the same sweep at once, one with two jobs, one as two
// overlapping shards' worth: between them every image is rendered once, and
// each counts every image of its own once.
TEST(BatchWriters, TwoBatchesAtOnceOnOneFolderRenderEachImageOnce) {
  TempDir dir;
  write_sweep(dir);
  const std::string both = "(" + batch_command("m.json -o out --jobs 2", dir, "a") + ") & (" +
                           batch_command("m.json -o out", dir, "b") + ") & wait";
  ASSERT_EQ(std::system(("bash -c " + q(both)).c_str()), 0);
  const std::string a = slurp(dir / "a.out"), b = slurp(dir / "b.out");
  EXPECT_EQ(slurp(dir / "a.err"), "");
  EXPECT_EQ(slurp(dir / "b.err"), "");
  std::array<int, 3> ca = counts(a), cb = counts(b);
  EXPECT_EQ(ca[0] + cb[0], 12) << a << b;
  EXPECT_EQ(ca[0] + ca[1], 12) << a;
  EXPECT_EQ(cb[0] + cb[1], 12) << b;
  EXPECT_EQ(ca[2] + cb[2], 0) << a << b;
  expect_whole_pairs(dir / "out", sweep_names());

  // Overlapping shards (0/2 and 0/1) with --force at once: each process
  // renders or finds up to date every image of its shard, the pairs stay whole.
  const std::string forced = "(" + batch_command("m.json -o out --force --shard 0/2", dir, "c") +
                             ") & (" + batch_command("m.json -o out --force", dir, "d") +
                             ") & wait";
  ASSERT_EQ(std::system(("bash -c " + q(forced)).c_str()), 0);
  std::array<int, 3> cc = counts(slurp(dir / "c.out")), cd = counts(slurp(dir / "d.out"));
  EXPECT_EQ(cc[0] + cc[1], 6) << slurp(dir / "c.out");
  EXPECT_EQ(cd[0] + cd[1], 12) << slurp(dir / "d.out");
  EXPECT_EQ(cc[2] + cd[2], 0);
  expect_whole_pairs(dir / "out", sweep_names());
}

// An image whose lock another process holds waits for it; if that process
// leaves it up to date, it is counted up to date, not rendered again.
TEST(BatchWriters, AnImageBeingRenderedElsewhereIsWaitedForAndCountedOnce) {
  TempDir dir;
  write_sweep(dir);
  // The image as another batch would leave it, made beforehand in ref/.
  ASSERT_EQ(std::system(batch_command("m.json -o ref --shard 0/12", dir, "ref").c_str()), 0)
      << slurp(dir / "ref.err");
  const std::string held = "sky_alt5_16x9";
  fs::create_directories(dir / "out");
  // O_CLOEXEC: a batch started from here must not inherit (and so keep) the lock.
  int fd = ::open((dir / "out" / (held + ".lock")).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  std::thread run([&] {
    (void)std::system(batch_command("m.json -o out --shard 0/6 --jobs 2", dir, "w").c_str());
  });
  // The batch's other image (sky_alt30_16x9), on its second job, is done while
  // this one waits.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(dir / "out" / "sky_alt30_16x9.json") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_FALSE(fs::exists(dir / "out" / (held + ".exr")));
  EXPECT_FALSE(fs::exists(dir / "out" / (held + ".json")));
  for (const char* ext : {".exr", ".png", ".json"})
    fs::copy_file(dir / "ref" / (held + ext), dir / "out" / (held + ext));
  ::unlink((dir / "out" / (held + ".lock")).c_str());
  ::close(fd);
  run.join();
  const std::string out = slurp(dir / "w.out");
  EXPECT_EQ(counts(out), (std::array<int, 3>{1, 1, 0})) << out << slurp(dir / "w.err");
  EXPECT_NE(out.find("up to date " + held + "  rendered by another batch"), std::string::npos)
      << out;
  expect_whole_pairs(dir / "out", {held, "sky_alt30_16x9"});
}

}  // namespace
}  // namespace shafts
