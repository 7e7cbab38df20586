// shafts_scenegen OUTDIR [--seed N] [--terrain-grid N]
//
// Writes the sample scenes (scenes/README.md describes them and the format):
//   terrain.bin    the shared terrain mesh (positions, normals, uint16 indices)
//   valley.gltf    mountains at a low sun, shafts toward the viewer (paper Fig. 5a)
//   noon.gltf      the same at a high sun (Fig. 5b)
//   cumulus.gltf   cumulus clouds over the terrain (Fig. 4a, 6), with cumulus.raw
//   sky.gltf       camera and sun only
//
// The output is a pure function of the seed: the noise and the cloud field
// use only + - * / floor and sqrt (exact in IEEE arithmetic) and integer
// hashes, never libm's transcendental functions, so every machine writes the
// same bytes. A CPU test regenerates them and compares with the committed
// files.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "engine/scene/camera.h"
#include "engine/scene/heightmap.h"
#include "engine/scene/volume.h"

namespace {

using shafts::Camera;
using shafts::Heightmap;
using Json = nlohmann::ordered_json;

constexpr uint64_t kDefaultSeed = 2006;  // the paper's year

// The terrain grid: 192 x 192 vertices (73k triangles) stays fast on
// lavapipe; 160 m spacing gives a 30.56 km square. Chosen from measured error
// and cost (README "Performance"; `--terrain-grid N` writes the same square at
// N x N vertices, prints the mesh's height error against the height function,
// and keeps the camera and sun of the 192 grid so the images compare).
constexpr uint32_t kTerrainGridVertices = 192;
constexpr double kTerrainSpacing = 160.0;
constexpr double kTerrainSize = (kTerrainGridVertices - 1) * kTerrainSpacing;

// The cloud volume: 144 x 72 x 144 uint8 voxels (1.49 MB) over a
// 12.8 x 3.2 x 12.8 km box, so voxels are 88.9 m across and 44.4 m tall.
// The largest that keeps the sample files under their 3 MB (scene_test.cpp:
// terrain.bin takes 1.32 MB). At 960 x 540, fov 15 (3.3 m a pixel at the
// clouds), the metaball field before showed voxel-sized steps on its
// silhouettes at every size tried (128 to 256 voxels across); they came from
// a cut in the falloff, not from the voxels (kBallSurface says why), and
// with the distance below the silhouettes at 144 are smooth. The
// density texture (R32F with a voxel of border) takes 6.3 MB of device
// memory (4.5 MB at 128, 14.8 MB at 192, 34.6 MB at 256). Measured against
// the 128 field before, cumulus at 640 x 480, 83 cloud slices, no shafts,
// interleaved in one bench run (lavapipe, 5 frames, median (min-max)): cloud
// passes 880 (675-911) ms against 877 (660-941), frame wall 1602 (1210-1840)
// against 1716 (1378-1848), peak device memory 55.9 against 54.0 MiB.
constexpr uint32_t kCloudDimX = 144, kCloudDimY = 72, kCloudDimZ = 144;
constexpr double kCloudBoxMinX = -6400.0, kCloudBoxMinY = 2600.0, kCloudBoxMinZ = -7600.0;
constexpr double kCloudBoxSizeX = 12800.0, kCloudBoxSizeY = 3200.0, kCloudBoxSizeZ = 12800.0;
constexpr double kCondensationLevel = 2800.0;  // m: every cloud's flat base
// A raw value of 255 is an extinction of 0.01 /m (mean free path 100 m), so a
// kilometre of cloud core has an optical depth near 10: opaque, with
// translucent edges a few voxels wide.
constexpr double kCloudDensityScale = 0.01;
// The density (make_cumulus) is a logistic of a signed distance, in metres,
// to the clouds' surface: the balls of every cloud at kBallSurface of their
// radius, joined by a smooth minimum that rounds each crease over kBlend
// metres (cloud_surface_distance). That distance is moved by kEdgeNoise
// times fBm at kEdgeNoiseScale metres and eaten by up to kErosion metres of
// noise at kErosionScale; the logistic's width is kFalloff metres; the base
// ramps up over kBaseRamp metres above the condensation level.
// Why a distance and not a metaball field: the field before was Wyvill's
// compact kernel with its distance taken to first order, (field -
// threshold) / |grad|. Toward the edge of a ball's support both go to zero
// and that ratio runs off to minus infinity within a few metres, so the
// density dropped from a few percent of the core's (where the edge noise had
// pushed the surface out) to nothing inside one voxel. The visible edge of a
// cloud lies at a few percent, so the silhouettes traced the voxel grid: of
// the voxel pairs along x whose larger value is at least 8, 8 600 had a zero
// beside it (2 284 of them at 32..63, 1 061 at 64..127). A distance to a
// union of spheres is exact far from them, grows at one metre per metre,
// and so never cuts the falloff short (the test
// CumulusDensityHasNoEdgesSharperThanItsFalloff).
// Looked at in the default cumulus view and at 960 x 540, fov 15 (balls at
// 0.57 / 0.5 / 0.45 of their radius, width 80 / 50 / 60 m): with 0.57 and
// 80 m the fringe, now never cut, made the clouds one soft mass with few
// gaps for the shafts; 0.5 and 50 m give separate puffy clouds about the
// size the metaball field gave, with soft, unstepped silhouettes.
constexpr double kBallSurface = 0.5;
constexpr double kBlend = 160.0;
constexpr double kFalloff = 50.0;
// The noises' finest octaves stay at two voxels (178 m) or more: finer
// noise sampled at 88.9 m aliases into voxel-sized blocks.
constexpr double kEdgeNoise = 200.0, kEdgeNoiseScale = 350.0;
constexpr int kEdgeNoiseOctaves = 2;
constexpr double kErosion = 120.0, kErosionScale = 360.0;
constexpr int kErosionOctaves = 2;
// Beyond this distance from a cloud's bounding box every voxel rounds to
// zero whatever the noise does: the edge noise moves the surface out by at
// most 0.75 kEdgeNoise (two octaves of noise in [-1, 1]), and the logistic
// is below half a step of 255 at kFalloff ln 509 = 312 m out (the rest to
// spare for the smooth minimum, which only lowers the distance).
constexpr double kCloudReach = 0.75 * kEdgeNoise + 600.0;
constexpr double kBaseRamp = 100.0;

constexpr double kDegree = std::numbers::pi / 180.0;

// ---- deterministic randomness ------------------------------------------------

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

struct Rng {
  uint64_t state;
  double uniform() {  // [0, 1)
    state = splitmix64(state);
    return double(state >> 11) * 0x1p-53;
  }
  double range(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Draws in a stated order: the order in which a constructor's arguments
  // are evaluated differs between compilers, and so would the scenes.
  glm::dvec2 pair(glm::dvec2 lo, glm::dvec2 hi) {
    double x = range(lo.x, hi.x);
    double y = range(lo.y, hi.y);
    return {x, y};
  }
  glm::dvec3 triple(glm::dvec3 lo, glm::dvec3 hi) {
    double x = range(lo.x, hi.x);
    double y = range(lo.y, hi.y);
    double z = range(lo.z, hi.z);
    return {x, y, z};
  }
};

// Improved Perlin noise over an integer-hashed lattice; about [-1, 1].
double gradient(uint64_t hash, double x, double y, double z) {
  switch (hash & 15) {
    case 0:
      return x + y;
    case 1:
      return -x + y;
    case 2:
      return x - y;
    case 3:
      return -x - y;
    case 4:
      return x + z;
    case 5:
      return -x + z;
    case 6:
      return x - z;
    case 7:
      return -x - z;
    case 8:
      return y + z;
    case 9:
      return -y + z;
    case 10:
      return y - z;
    case 11:
      return -y - z;
    case 12:
      return x + y;
    case 13:
      return -y + z;
    case 14:
      return -x + y;
    default:
      return -y - z;
  }
}

double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
double lerp(double a, double b, double t) { return a + t * (b - a); }
double clamp01(double v) { return v < 0.0 ? 0.0 : v > 1.0 ? 1.0 : v; }
double smoothstep(double e0, double e1, double x) {
  double t = clamp01((x - e0) / (e1 - e0));
  return t * t * (3.0 - 2.0 * t);
}

// e^x from + - * / and an exact power of two (std::ldexp), so every machine
// gets the same bits: x = k ln 2 + r with |r| <= ln 2 / 2, and e^r by its
// Taylor series to degree 13 (truncation below 1e-16 relative).
double exp_exact(double x) {
  if (x < -700.0) return 0.0;
  const double ln2 = 0.6931471805599453;
  const double k = std::floor(x / ln2 + 0.5);
  const double r = x - k * ln2;
  double term = 1.0, sum = 1.0;
  for (int n = 1; n <= 13; ++n) {
    term *= r / n;
    sum += term;
  }
  return std::ldexp(sum, int(k));
}

double noise(glm::dvec3 p, uint64_t seed) {
  glm::dvec3 cell = glm::floor(p);
  glm::dvec3 f = p - cell;
  int64_t ix = int64_t(cell.x), iy = int64_t(cell.y), iz = int64_t(cell.z);
  auto h = [&](int64_t dx, int64_t dy, int64_t dz) {
    uint64_t k = seed;
    k = splitmix64(k ^ uint64_t(ix + dx));
    k = splitmix64(k ^ uint64_t(iy + dy));
    k = splitmix64(k ^ uint64_t(iz + dz));
    return k;
  };
  double u = fade(f.x), v = fade(f.y), w = fade(f.z);
  double x0 = lerp(gradient(h(0, 0, 0), f.x, f.y, f.z), gradient(h(1, 0, 0), f.x - 1, f.y, f.z), u);
  double x1 =
      lerp(gradient(h(0, 1, 0), f.x, f.y - 1, f.z), gradient(h(1, 1, 0), f.x - 1, f.y - 1, f.z), u);
  double x2 =
      lerp(gradient(h(0, 0, 1), f.x, f.y, f.z - 1), gradient(h(1, 0, 1), f.x - 1, f.y, f.z - 1), u);
  double x3 = lerp(gradient(h(0, 1, 1), f.x, f.y - 1, f.z - 1),
                   gradient(h(1, 1, 1), f.x - 1, f.y - 1, f.z - 1), u);
  return lerp(lerp(x0, x1, v), lerp(x2, x3, v), w);
}

// Octaves double in frequency (exact) and are shifted apart so their
// lattices do not line up.
double fbm(glm::dvec3 p, int octaves, uint64_t seed) {
  double sum = 0.0, amplitude = 0.5;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * noise(p + glm::dvec3(17.31 * o, 3.77 * o, 11.13 * o), seed + uint64_t(o));
    p *= 2.0;
    amplitude *= 0.5;
  }
  return sum;
}

// Musgrave's ridged multifractal: sharp crests, each octave weighted by the
// one before so detail gathers on the ridges; about [0, 1].
double ridged(glm::dvec2 p, int octaves, uint64_t seed) {
  double sum = 0.0, amplitude = 0.6, weight = 1.0;
  glm::dvec3 q(p.x, 0.0, p.y);
  for (int o = 0; o < octaves; ++o) {
    double n =
        1.0 - std::abs(noise(q + glm::dvec3(5.19 * o, 0.5, 9.71 * o), seed + 101 + uint64_t(o)));
    n *= n * weight;
    weight = clamp01(2.0 * n);
    sum += amplitude * n;
    q *= 2.0;
    amplitude *= 0.5;
  }
  return sum;
}

// ---- terrain -------------------------------------------------------------------

// A valley floor near the viewer (z > 8 km), ridged mountains rising beyond
// it toward -Z, where the sun of the valley scene stands, and lower ridges on
// the flanks.
double terrain_height(double x, double z, uint64_t seed) {
  glm::dvec2 p(x / 9000.0, z / 9000.0);
  double far_side = smoothstep(8000.0, 1000.0, z);
  double flanks = 0.55 * smoothstep(7000.0, 14000.0, std::abs(x));
  double mountains = far_side > flanks ? far_side : flanks;
  double r = ridged(p, 6, seed);
  double hills = 110.0 * (1.0 + fbm(glm::dvec3(2.7 * p.x, 0.0, 2.7 * p.y), 4, seed + 7));
  return 40.0 + hills * (1.0 - 0.6 * mountains) + 1500.0 * mountains * r * r;
}

Heightmap make_terrain(uint64_t seed, uint32_t grid = kTerrainGridVertices) {
  Heightmap m;
  m.nx = m.nz = grid;
  const double spacing = grid == kTerrainGridVertices ? kTerrainSpacing : kTerrainSize / (grid - 1);
  double half = 0.5 * kTerrainSize;
  m.origin = {-half, -half};
  m.spacing = {spacing, spacing};
  m.heights.resize(size_t(m.nx) * m.nz);
  for (uint32_t iz = 0; iz < m.nz; ++iz)
    for (uint32_t ix = 0; ix < m.nx; ++ix)
      m.heights[size_t(iz) * m.nx + ix] =
          float(terrain_height(m.origin.x + ix * spacing, m.origin.y + iz * spacing, seed));
  return m;
}

// How far the mesh (what the GPU draws and the CPU tests intersect) departs
// from the height function it samples: RMS and max over a 1024 x 1024 grid of
// points inside the square, at cell-interior positions (offset by a fraction
// that no grid size shares), in metres.
struct MeshError {
  double rms = 0, max = 0;
};
MeshError mesh_height_error(const Heightmap& m, uint64_t seed) {
  const int n = 1024;
  double se = 0, mx = 0;
  long count = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      double x = m.origin.x + (i + 0.3183) / n * kTerrainSize;
      double z = m.origin.y + (j + 0.7071) / n * kTerrainSize;
      auto h = m.height_at(x, z);
      if (!h) continue;
      double d = *h - terrain_height(x, z, seed);
      se += d * d;
      mx = std::max(mx, std::abs(d));
      ++count;
    }
  return {count ? std::sqrt(se / double(count)) : 0.0, mx};
}

// ---- clouds ----------------------------------------------------------------------

struct Ball {
  glm::dvec3 centre;
  double radius;
};

struct Cloud {
  std::vector<Ball> balls;
  glm::dvec3 lo, hi;  // bounds of its balls
};

// A cumulus as balls: a wide ring at the condensation level (its base
// is cut flat later), a tower of shrinking balls above, and small bubbles
// on the upper side of every ball for the cauliflower top.
Cloud make_cloud(Rng& rng, glm::dvec2 centre, double radius, double top) {
  Cloud c;
  const double base = kCondensationLevel;
  int ring = 5 + int(rng.uniform() * 4.0);
  for (int k = 0; k < ring; ++k) {
    glm::dvec2 off = rng.pair(glm::dvec2(-1.0), glm::dvec2(1.0));
    double r = radius * rng.range(0.5, 0.75);
    c.balls.push_back(
        {{centre.x + 0.7 * radius * off.x, base + 0.2 * r, centre.y + 0.7 * radius * off.y}, r});
  }
  double y = base + 0.45 * radius;
  double r = radius * 0.8;
  glm::dvec2 drift(0.0);
  while (y + 0.5 * r < top && r > 150.0) {
    drift += rng.pair(glm::dvec2(-0.15), glm::dvec2(0.15)) * radius;
    c.balls.push_back({{centre.x + drift.x, y, centre.y + drift.y}, r});
    y += r * rng.range(0.4, 0.55);
    r *= rng.range(0.8, 0.9);
  }
  const size_t body = c.balls.size();
  for (size_t b = 0; b < body; ++b) {
    Ball parent = c.balls[b];
    for (int k = 0; k < 5; ++k) {
      glm::dvec3 d;
      do {
        d = rng.triple({-1.0, 0.15, -1.0}, {1.0, 1.0, 1.0});
      } while (glm::dot(d, d) > 1.0 || glm::dot(d, d) < 0.04);
      d /= std::sqrt(glm::dot(d, d));
      double br = parent.radius * rng.range(0.35, 0.5);
      c.balls.push_back({parent.centre + d * (parent.radius * 0.75), br});
    }
  }
  c.lo = glm::dvec3(1e30);
  c.hi = glm::dvec3(-1e30);
  for (const Ball& b : c.balls) {
    c.lo = glm::min(c.lo, b.centre - b.radius);
    c.hi = glm::max(c.hi, b.centre + b.radius);
  }
  return c;
}

// The signed distance (m, negative inside) from `w` to the clouds' surface:
// every ball at kBallSurface of its radius, folded in order by a quadratic
// smooth minimum (Quilez's: min(a, b) - h^2 kBlend / 4, h the overlap
// max(kBlend - |a - b|, 0) / kBlend), which is exact where one ball is
// nearer than the next by kBlend or more, so far from the clouds it is the
// true distance. A cloud whose bounding box is farther than the running
// minimum plus kBlend changes nothing and is skipped, and beyond kCloudReach
// nothing matters: the result is then only a bound, which the caller tests.
double cloud_surface_distance(const std::vector<Cloud>& clouds, glm::dvec3 w) {
  double d = 1e30;
  for (const Cloud& c : clouds) {
    const glm::dvec3 gap = glm::max(glm::max(c.lo - w, w - c.hi), glm::dvec3(0.0));
    const double box = std::sqrt(glm::dot(gap, gap));  // <= every ball's distance
    if (box >= std::min(d + kBlend, kCloudReach)) continue;
    for (const Ball& b : c.balls) {
      const glm::dvec3 r = w - b.centre;
      const double ball = std::sqrt(glm::dot(r, r)) - kBallSurface * b.radius;
      const double h = std::max(kBlend - std::abs(d - ball), 0.0) / kBlend;
      d = std::min(d, ball) - h * h * kBlend * 0.25;
    }
  }
  return d;
}

std::vector<uint8_t> make_cumulus(uint64_t seed) {
  Rng rng{splitmix64(seed ^ 0xc10d5ull)};
  const glm::dvec3 box_min(kCloudBoxMinX, kCloudBoxMinY, kCloudBoxMinZ);
  const glm::dvec3 box_size(kCloudBoxSizeX, kCloudBoxSizeY, kCloudBoxSizeZ);
  const double box_top = box_min.y + box_size.y;

  // Scattered cumulus: up to 14 clouds with some open sky between them, so
  // light comes through the gaps.
  std::vector<Cloud> clouds;
  std::vector<glm::dvec3> placed;  // x, z, radius
  for (int attempt = 0; attempt < 400 && clouds.size() < 14; ++attempt) {
    double radius = rng.range(650.0, 1500.0);
    double margin = 1.2 * radius + 200.0;
    glm::dvec2 c = rng.pair({box_min.x + margin, box_min.z + margin},
                            {box_min.x + box_size.x - margin, box_min.z + box_size.z - margin});
    bool crowded = false;
    for (const glm::dvec3& o : placed) {
      double dx = c.x - o.x, dz = c.y - o.y, min = 1.15 * (radius + o.z);
      if (dx * dx + dz * dz < min * min) crowded = true;
    }
    if (crowded) continue;
    double top = kCondensationLevel + radius * rng.range(0.8, 1.6);
    top = top < box_top - 450.0 ? top : box_top - 450.0;
    placed.push_back({c.x, c.y, radius});
    clouds.push_back(make_cloud(rng, c, radius, top));
  }

  const uint64_t warp_seed = splitmix64(seed ^ 0x3a59ull),
                 erosion_seed = splitmix64(seed ^ 0xe705ull),
                 edge_seed = splitmix64(seed ^ 0xed9eull);
  const double warp = 160.0;  // m: how far the field is pushed around
  std::vector<uint8_t> raw(size_t(kCloudDimX) * kCloudDimY * kCloudDimZ, 0);
  for (uint32_t k = 0; k < kCloudDimZ; ++k) {
    for (uint32_t j = 0; j < kCloudDimY; ++j) {
      for (uint32_t i = 0; i < kCloudDimX; ++i) {
        glm::dvec3 p = box_min + (glm::dvec3(i, j, k) + 0.5) /
                                     glm::dvec3(kCloudDimX, kCloudDimY, kCloudDimZ) * box_size;
        if (p.y < kCondensationLevel) continue;
        // Domain warp: lumpy, billowing outlines instead of clean spheres.
        glm::dvec3 q = p / 700.0;
        glm::dvec3 w = p + warp * glm::dvec3(fbm(q, 3, warp_seed), fbm(q, 3, warp_seed + 31),
                                             fbm(q, 3, warp_seed + 67));
        const double outside = cloud_surface_distance(clouds, w);
        if (!(outside < kCloudReach)) continue;  // rounds to zero (kCloudReach)
        // The falloff: the distance (positive inside), moved in and out by
        // noise, through a logistic of width kFalloff. Its outer tail is
        // exponential, so the density's relative curvature is 1 / kFalloff^2
        // everywhere outside: trilinear filtering errs by about
        // h^2 / (8 kFalloff^2) of the local density (h the voxel), 40% at
        // 88.9 m voxels: smooth, so no grid shows. A ramp that starts at zero (a clamp, a
        // smoothstep) has no such bound near its start, and that is where the silhouette lies: a
        // tangent ray meets a kilometre of fringe, so the visible edge is where the density is a
        // few percent of the core's, and the trilinear reconstruction of a ramp's start traces the
        // voxel grid there.
        double distance = std::min(-outside, kFalloff * 40.0);
        // Noise in the edge (billows at kEdgeNoiseScale) and erosion, which
        // eats into the fringe (the core is saturated).
        const double edge = fbm(p / kEdgeNoiseScale, kEdgeNoiseOctaves, edge_seed);
        const double e =
            smoothstep(-0.5, 0.5, fbm(p / kErosionScale, kErosionOctaves, erosion_seed));
        distance += kEdgeNoise * edge - kErosion * e;
        double density = 1.0 / (1.0 + exp_exact(-distance / kFalloff));
        // The flat base: condensation starts over kBaseRamp.
        density *= smoothstep(kCondensationLevel, kCondensationLevel + kBaseRamp, p.y);
        raw[(size_t(k) * kCloudDimY + j) * kCloudDimX + i] =
            uint8_t(std::floor(density * 255.0 + 0.5));
      }
    }
  }
  return raw;
}

// The direction from `eye` with the largest optical depth through the cloud
// box, searched on a 1 x 0.5 degree grid of azimuths -40..40 and altitudes
// 15..35; the first of equals wins, so the choice is deterministic.
struct CloudSun {
  double altitude, azimuth;  // degrees
};

CloudSun sun_behind_thickest_cloud(const std::vector<uint8_t>& raw, glm::dvec3 eye) {
  shafts::CloudVolume v;
  v.dims = {kCloudDimX, kCloudDimY, kCloudDimZ};
  v.density = shafts::decode_voxels(raw, shafts::VoxelType::kUint8, kCloudDensityScale);
  const glm::dvec3 box_min(kCloudBoxMinX, kCloudBoxMinY, kCloudBoxMinZ);
  const glm::dvec3 box_size(kCloudBoxSizeX, kCloudBoxSizeY, kCloudBoxSizeZ);
  CloudSun best{25.0, 0.0};
  double best_depth = -1.0;
  for (int alt2 = 30; alt2 <= 70; ++alt2) {
    for (int az = -40; az <= 40; ++az) {
      glm::dvec3 d = shafts::sun_direction(alt2 * 0.5 * kDegree, az * kDegree);
      double depth = 0.0;
      for (double t = 25.0; t < 30000.0; t += 50.0)
        depth += 50.0 * v.density_at_unit((eye + t * d - box_min) / box_size);
      if (depth > best_depth) best_depth = depth, best = {alt2 * 0.5, double(az)};
    }
  }
  return best;
}

// ---- writing ----------------------------------------------------------------------

void write_file(const std::filesystem::path& path, const void* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), std::streamsize(size));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void write_json(const std::filesystem::path& path, const Json& doc) {
  std::string text = doc.dump(2) + "\n";
  write_file(path, text.data(), text.size());
}

Json vec(glm::dvec3 v) { return Json::array({v.x, v.y, v.z}); }
Json quat(glm::dquat q) { return Json::array({q.x, q.y, q.z, q.w}); }  // glTF order

// Rounded for readable files; the values are still exact decimals of what
// the scene means (millimetres, micro-radians do not matter).
double tidy(double v, double step) { return std::floor(v / step + 0.5) * step; }

// Terrain.bin: positions, normals, uint16 indices, each 4-byte aligned.
struct TerrainBuffer {
  std::vector<uint8_t> bytes;
  Json buffer_views, accessors;
};

TerrainBuffer pack_terrain(const shafts::TriangleMesh& mesh) {
  TerrainBuffer t;
  auto append = [&](const void* data, size_t size) {
    size_t offset = t.bytes.size();
    t.bytes.resize(offset + size);
    std::memcpy(t.bytes.data() + offset, data, size);
    while (t.bytes.size() % 4) t.bytes.push_back(0);
    return offset;
  };
  const size_t n = mesh.positions.size();
  size_t pos_off = append(mesh.positions.data(), n * 12);
  size_t nrm_off = append(mesh.normals.data(), n * 12);
  // uint16 indices where they fit (the shipped 192 grid), else uint32.
  const bool wide = n > 65536;
  std::vector<uint16_t> idx16;
  if (!wide) idx16.assign(mesh.indices.begin(), mesh.indices.end());
  const size_t index_bytes = wide ? mesh.indices.size() * 4 : idx16.size() * 2;
  size_t idx_off =
      wide ? append(mesh.indices.data(), index_bytes) : append(idx16.data(), index_bytes);

  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  t.buffer_views = Json::array({
      {{"buffer", 0}, {"byteOffset", pos_off}, {"byteLength", n * 12}, {"target", 34962}},
      {{"buffer", 0}, {"byteOffset", nrm_off}, {"byteLength", n * 12}, {"target", 34962}},
      {{"buffer", 0}, {"byteOffset", idx_off}, {"byteLength", index_bytes}, {"target", 34963}},
  });
  t.accessors = Json::array({
      {{"bufferView", 0},
       {"componentType", 5126},
       {"count", n},
       {"type", "VEC3"},
       {"min", vec(glm::dvec3(lo))},
       {"max", vec(glm::dvec3(hi))}},
      {{"bufferView", 1}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"}},
      {{"bufferView", 2},
       {"componentType", wide ? 5125 : 5123},
       {"count", mesh.indices.size()},
       {"type", "SCALAR"}},
  });
  return t;
}

struct SceneSpec {
  std::string name;
  Camera camera;
  double sun_altitude_deg, sun_azimuth_deg;
  const TerrainBuffer* terrain = nullptr;
  bool clouds = false;
  Json shafts_extras;
};

Json scene_json(const SceneSpec& s, uint64_t seed) {
  Json nodes = Json::array();
  Json camera_node = {{"name", "camera"}, {"camera", 0}};
  glm::dvec3 cp = s.camera.position;
  camera_node["translation"] = vec({tidy(cp.x, 0.001), tidy(cp.y, 0.001), tidy(cp.z, 0.001)});
  camera_node["rotation"] = quat(shafts::camera_node_rotation(s.camera));
  nodes.push_back(camera_node);
  glm::dvec3 to_sun =
      shafts::sun_direction(s.sun_altitude_deg * kDegree, s.sun_azimuth_deg * kDegree);
  nodes.push_back({{"name", "sun"},
                   {"rotation", quat(shafts::sun_node_rotation(to_sun))},
                   {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  if (s.terrain)
    nodes.push_back(
        {{"name", "terrain"}, {"mesh", 0}, {"extras", {{"shafts", {{"terrain", true}}}}}});
  if (s.clouds) {
    nodes.push_back({{"name", "cumulus"},
                     {"translation", vec({kCloudBoxMinX, kCloudBoxMinY, kCloudBoxMinZ})},
                     {"scale", vec({kCloudBoxSizeX, kCloudBoxSizeY, kCloudBoxSizeZ})},
                     {"extras",
                      {{"shafts",
                        {{"volume",
                          {{"uri", "cumulus.raw"},
                           {"dims", {kCloudDimX, kCloudDimY, kCloudDimZ}},
                           {"type", "uint8"},
                           {"density_scale", kCloudDensityScale}}}}}}}});
  }
  Json node_list = Json::array();
  for (size_t i = 0; i < nodes.size(); ++i) node_list.push_back(i);

  Json doc;
  doc["asset"] = {{"version", "2.0"},
                  {"generator", "shafts_scenegen --seed " + std::to_string(seed)}};
  doc["extensionsUsed"] = {"KHR_lights_punctual"};
  doc["extensions"] = {{"KHR_lights_punctual",
                        {{"lights", Json::array({{{"name", "sun"},
                                                  {"type", "directional"},
                                                  {"color", {1.0, 1.0, 1.0}},
                                                  {"intensity", 1.0}}})}}}};
  doc["scene"] = 0;
  Json scene = {{"name", s.name}, {"nodes", node_list}};
  if (!s.shafts_extras.is_null()) scene["extras"] = {{"shafts", s.shafts_extras}};
  doc["scenes"] = Json::array({scene});
  doc["nodes"] = nodes;
  doc["cameras"] =
      Json::array({{{"name", "camera"},
                    {"type", "perspective"},
                    {"perspective", {{"yfov", s.camera.yfov}, {"znear", s.camera.znear}}}}});
  if (s.terrain) {
    Json primitive = {
        {"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"indices", 2}, {"mode", 4}};
    Json mesh = {{"name", "terrain"}, {"primitives", Json::array({primitive})}};
    doc["meshes"] = Json::array({mesh});
    doc["accessors"] = s.terrain->accessors;
    doc["bufferViews"] = s.terrain->buffer_views;
    doc["buffers"] =
        Json::array({{{"uri", "terrain.bin"}, {"byteLength", s.terrain->bytes.size()}}});
  }
  return doc;
}

// A camera at `height` metres above the terrain looking along azimuth
// `heading` (0 = -Z) and `pitch` up.
Camera viewer(glm::dvec3 ground, double heading_deg, double pitch_deg, double yfov_deg) {
  glm::dvec3 dir = shafts::sun_direction(pitch_deg * kDegree, heading_deg * kDegree);
  Camera c = shafts::camera_looking_at(ground, ground + dir, yfov_deg * kDegree);
  c.znear = 1.0;
  return c;
}

int run(const std::filesystem::path& out_dir, uint64_t seed, uint32_t grid) {
  std::filesystem::create_directories(out_dir);
  // The camera and sun are placed on the shipped grid whatever `grid` is.
  const Heightmap terrain = make_terrain(seed);
  const Heightmap drawn = grid == kTerrainGridVertices ? terrain : make_terrain(seed, grid);
  const shafts::TriangleMesh mesh = shafts::grid_mesh(drawn);
  const TerrainBuffer packed = pack_terrain(mesh);
  write_file(out_dir / "terrain.bin", packed.bytes.data(), packed.bytes.size());
  const std::vector<uint8_t> cumulus = make_cumulus(seed);
  write_file(out_dir / "cumulus.raw", cumulus.data(), cumulus.size());

  // The viewer stands 300 m above the valley floor on the near side and looks
  // across it toward the mountains. The sun stands just behind the peak that
  // rises highest above the viewer's horizon, so at a low sun that peak's
  // shadow, and its neighbours', reach across the valley toward the viewer.
  const double view_x = 0.0, view_z = 11500.0;
  const double ground = *terrain.height_at(view_x, view_z);
  const glm::dvec3 eye(view_x, tidy(ground + 300.0, 0.001), view_z);
  double best_elevation = -1.0, peak_azimuth = 0.0;
  for (uint32_t iz = 0; iz < terrain.nz; ++iz) {
    for (uint32_t ix = 0; ix < terrain.nx; ++ix) {
      glm::dvec3 to_peak = terrain.vertex(ix, iz) - eye;
      double distance = std::sqrt(to_peak.x * to_peak.x + to_peak.z * to_peak.z);
      if (distance < 5000.0 || to_peak.z > 0.0) continue;
      if (to_peak.y / distance > best_elevation) {
        best_elevation = to_peak.y / distance;
        peak_azimuth = shafts::sun_angles(to_peak).azimuth / kDegree;
      }
    }
  }
  const double sun_azimuth = tidy(peak_azimuth + 3.0, 0.1);
  const double heading = sun_azimuth - 6.0;  // the sun a little right of centre

  // The cumulus sun stands behind the cloud that looks thickest from the
  // viewer, 15-35 degrees up, so light fans out through the gaps around it.
  const CloudSun cloud_sun = sun_behind_thickest_cloud(cumulus, eye);

  Json hazy = {{"mie_scattering", 1.2e-5}, {"mie_extinction", 1.33e-5}};
  auto render = [](int shaft_slices, int cloud_slices) {
    Json r = {{"width", 960}, {"height", 540}};
    if (shaft_slices) r["shaft_slices"] = shaft_slices;
    if (cloud_slices) r["cloud_slices"] = cloud_slices;
    return r;
  };

  const SceneSpec scenes[] = {
      {"valley",
       viewer(eye, heading, 3.0, 45.0),
       9.0,
       sun_azimuth,
       &packed,
       false,
       {{"atmosphere", hazy}, {"render", render(83, 0)}}},
      {"noon",
       viewer(eye, heading, 3.0, 45.0),
       80.0,
       sun_azimuth,
       &packed,
       false,
       {{"atmosphere", hazy}, {"render", render(83, 0)}}},
      {"cumulus",
       viewer(eye, cloud_sun.azimuth - 8.0, cloud_sun.altitude - 12.0, 50.0),
       cloud_sun.altitude,
       cloud_sun.azimuth,
       &packed,
       true,
       {{"atmosphere", hazy}, {"render", render(83, 83)}}},
      {"sky",
       viewer({0.0, 2.0, 0.0}, 0.0, 12.0, 60.0),
       15.0,
       20.0,
       nullptr,
       false,
       {{"render", render(0, 0)}}},
  };
  for (const SceneSpec& s : scenes) write_json(out_dir / (s.name + ".gltf"), scene_json(s, seed));

  float lo = 1e30f, hi = -1e30f;
  for (float h : drawn.heights) lo = std::min(lo, h), hi = std::max(hi, h);
  size_t cloudy = 0;
  for (uint8_t v : cumulus) cloudy += v > 0;
  const MeshError err = mesh_height_error(drawn, seed);
  std::printf(
      "seed %llu: terrain %ux%u vertices (%zu triangles), %.0f m square, heights %.0f..%.0f m; "
      "mesh height error against the height function: RMS %.2f m, max %.1f m\n",
      (unsigned long long)seed, drawn.nx, drawn.nz, mesh.indices.size() / 3, kTerrainSize, lo, hi,
      err.rms, err.max);
  std::printf(
      "viewer at (%.0f, %.1f, %.0f), ground %.1f m, heading %.1f deg; sun azimuth %.1f deg\n",
      eye.x, eye.y, eye.z, ground, heading, sun_azimuth);
  std::printf(
      "cumulus %ux%ux%u, %.1f%% of voxels cloudy; its sun at altitude %.1f, azimuth %.1f deg\n",
      kCloudDimX, kCloudDimY, kCloudDimZ, 100.0 * double(cloudy) / double(cumulus.size()),
      cloud_sun.altitude, cloud_sun.azimuth);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path out_dir;
  uint64_t seed = kDefaultSeed;
  uint32_t grid = kTerrainGridVertices;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--seed" && i + 1 < argc) {
      char* end = nullptr;
      seed = std::strtoull(argv[++i], &end, 10);
      if (!end || *end) {
        std::fprintf(stderr, "shafts_scenegen: --seed needs a whole number, not '%s'\n", argv[i]);
        return 2;
      }
    } else if (a == "--terrain-grid" && i + 1 < argc) {
      char* end = nullptr;
      unsigned long g = std::strtoul(argv[++i], &end, 10);
      if (!end || *end || g < 2 || g > 2048) {
        std::fprintf(stderr, "shafts_scenegen: --terrain-grid needs 2..2048, not '%s'\n", argv[i]);
        return 2;
      }
      grid = uint32_t(g);
    } else if (out_dir.empty() && !a.empty() && a[0] != '-') {
      out_dir = a;
    } else {
      std::fprintf(stderr, "usage: shafts_scenegen OUTDIR [--seed N] [--terrain-grid N]\n");
      return 2;
    }
  }
  if (out_dir.empty()) {
    std::fprintf(stderr, "usage: shafts_scenegen OUTDIR [--seed N] [--terrain-grid N]\n");
    return 2;
  }
  try {
    return run(out_dir, seed, grid);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shafts_scenegen: %s\n", e.what());
    return 1;
  }
}
