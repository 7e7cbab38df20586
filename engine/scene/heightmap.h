// Terrain as a regular grid of heights, and the exact CPU queries the GPU
// terrain and shadow-map passes are tested against.
//
// The surface is the triangle mesh itself: every grid cell is split into two
// triangles along one diagonal, and every query (height, normal, ray hit)
// interpolates linearly on those triangles, so the CPU answer is the surface
// the rasteriser draws, not a smoother bilinear patch.
//
// Cell (ix, iz) has corners a = (ix, iz), b = (ix+1, iz), c = (ix, iz+1),
// d = (ix+1, iz+1); with the main diagonal a-d its triangles are (a, c, d)
// and (a, d, b), with the anti diagonal b-c they are (a, c, b) and (b, c, d);
// all four face +Y (counter-clockwise seen from above).
#pragma once
#include <cstdint>
#include <glm/glm.hpp>
#include <limits>
#include <optional>
#include <vector>

namespace shafts {

enum class GridDiagonal : uint8_t {
  kMain,  // (ix, iz) to (ix+1, iz+1)
  kAnti,  // (ix+1, iz) to (ix, iz+1)
};

struct Ray {
  glm::dvec3 origin{0.0};
  glm::dvec3 direction{0.0, 0.0, -1.0};  // need not be unit; t is in its lengths
};

struct Heightmap {
  uint32_t nx = 0, nz = 0;     // vertices along x and z (at least 2 each)
  glm::dvec2 origin{0.0};      // world (x, z) of vertex (0, 0)
  glm::dvec2 spacing{1.0};     // metres between neighbouring vertices along x and z
  std::vector<float> heights;  // world y of vertex (ix, iz) at [iz * nx + ix]
  GridDiagonal diagonal = GridDiagonal::kMain;

  float height(uint32_t ix, uint32_t iz) const { return heights[size_t(iz) * nx + ix]; }
  glm::dvec3 vertex(uint32_t ix, uint32_t iz) const;
  glm::dvec2 extent_min() const { return origin; }
  glm::dvec2 extent_max() const;
  bool contains(double x, double z) const;

  // Height of the mesh surface at (x, z); nothing outside the grid.
  std::optional<double> height_at(double x, double z) const;
  // Unit face normal of the triangle under (x, z); nothing outside the grid.
  std::optional<glm::dvec3> normal_at(double x, double z) const;
  // The smallest t in [0, t_max] where origin + t * direction meets the
  // mesh surface, coming from above or from below (as a ray meets the
  // triangles, with no walls at the grid's edges); nothing when it never does
  // over the grid. A ray that starts exactly on the surface does not meet it
  // there, so shadow rays may start on the terrain. For shadow tests: a point
  // is in the terrain's shadow when its ray toward the sun meets the surface.
  // Exact up to rounding: the ray is followed cell by cell and split at each
  // diagonal, where the height difference along it is linear.
  std::optional<double> intersect(const Ray& ray,
                                  double t_max = std::numeric_limits<double>::infinity()) const;
};

// An axis-aligned box (world, m); lo > hi when it holds nothing.
struct Box3 {
  glm::dvec3 lo{std::numeric_limits<double>::infinity()};
  glm::dvec3 hi{-std::numeric_limits<double>::infinity()};
};

// The box of a set of points.
Box3 bounds_of(const std::vector<glm::vec3>& positions);

struct TriangleMesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // unit, one per position
  std::vector<uint32_t> indices;   // triangle list, counter-clockwise front faces
  // bounds_of(positions), computed once when the mesh is made (the loader,
  // grid_mesh), so that no frame walks the vertices (the shadow-map fit, the
  // shafts' bound); whoever moves vertices afterwards sets it again.
  Box3 bounds;
};

// The mesh of a heightmap: vertex (ix, iz) at index iz * nx + ix, two
// triangles per cell in row order, normals from vertex_normals, its bounds.
TriangleMesh grid_mesh(const Heightmap& heightmap);

// Area-weighted vertex normals of a triangle list; +Y where no triangle
// gives a direction. Indices must be in range.
std::vector<glm::vec3> vertex_normals(const std::vector<glm::vec3>& positions,
                                      const std::vector<uint32_t>& indices);

// The heightmap a mesh was made from, when its vertices are exactly the
// points of an axis-aligned regular grid (any vertex order) and its triangles
// are exactly two per cell along one diagonal for the whole grid (either
// winding). Anything else has no heightmap.
std::optional<Heightmap> recover_heightmap(const std::vector<glm::vec3>& positions,
                                           const std::vector<uint32_t>& indices);

}  // namespace shafts
