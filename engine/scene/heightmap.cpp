#include "engine/scene/heightmap.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace shafts {

namespace {

// The plane of one triangle of a cell in the cell's own coordinates
// (u, v in [0, 1] along x and z): h = h0 + du * u + dv * v.
struct CellPlane {
  double h0, du, dv;
  double at(double u, double v) const { return h0 + du * u + dv * v; }
};

CellPlane cell_plane(const Heightmap& m, uint32_t ix, uint32_t iz, double u, double v) {
  double ha = m.height(ix, iz), hb = m.height(ix + 1, iz);
  double hc = m.height(ix, iz + 1), hd = m.height(ix + 1, iz + 1);
  if (m.diagonal == GridDiagonal::kMain) {
    if (v >= u) return {ha, hd - hc, hc - ha};  // (a, c, d)
    return {ha, hb - ha, hd - hb};              // (a, d, b)
  }
  if (u + v <= 1.0) return {ha, hb - ha, hc - ha};  // (a, c, b)
  return {hb + hc - hd, hd - hc, hd - hb};          // (b, c, d)
}

// Grid coordinates: vertex (ix, iz) sits at (ix, iz).
glm::dvec2 to_grid(const Heightmap& m, double x, double z) {
  return {(x - m.origin.x) / m.spacing.x, (z - m.origin.y) / m.spacing.y};
}

struct CellPoint {
  uint32_t ix, iz;
  double u, v;
};

// The cell holding a grid point known to lie on the grid; points on the far
// edges belong to the last cell.
CellPoint locate(const Heightmap& m, glm::dvec2 g) {
  auto cell = [](double c, uint32_t n) {
    return uint32_t(std::clamp(std::floor(c), 0.0, double(n - 2)));
  };
  CellPoint p{cell(g.x, m.nx), cell(g.y, m.nz), 0.0, 0.0};
  p.u = std::clamp(g.x - p.ix, 0.0, 1.0);
  p.v = std::clamp(g.y - p.iz, 0.0, 1.0);
  return p;
}

}  // namespace

glm::dvec3 Heightmap::vertex(uint32_t ix, uint32_t iz) const {
  return {origin.x + ix * spacing.x, double(height(ix, iz)), origin.y + iz * spacing.y};
}

glm::dvec2 Heightmap::extent_max() const { return origin + glm::dvec2(nx - 1, nz - 1) * spacing; }

bool Heightmap::contains(double x, double z) const {
  if (nx < 2 || nz < 2) return false;
  glm::dvec2 g = to_grid(*this, x, z);
  return g.x >= 0.0 && g.x <= nx - 1.0 && g.y >= 0.0 && g.y <= nz - 1.0;
}

std::optional<double> Heightmap::height_at(double x, double z) const {
  if (!contains(x, z)) return std::nullopt;
  CellPoint p = locate(*this, to_grid(*this, x, z));
  return cell_plane(*this, p.ix, p.iz, p.u, p.v).at(p.u, p.v);
}

std::optional<glm::dvec3> Heightmap::normal_at(double x, double z) const {
  if (!contains(x, z)) return std::nullopt;
  CellPoint p = locate(*this, to_grid(*this, x, z));
  CellPlane plane = cell_plane(*this, p.ix, p.iz, p.u, p.v);
  return glm::normalize(glm::dvec3(-plane.du / spacing.x, 1.0, -plane.dv / spacing.y));
}

std::optional<double> Heightmap::intersect(const Ray& ray, double t_max) const {
  if (nx < 2 || nz < 2) return std::nullopt;
  const glm::dvec2 g0 = to_grid(*this, ray.origin.x, ray.origin.z);
  const glm::dvec2 gd{ray.direction.x / spacing.x, ray.direction.z / spacing.y};
  const glm::dvec2 last{nx - 1.0, nz - 1.0};

  // Clip the ray to the grid's rectangle.
  double lo = 0.0, hi = t_max;
  for (int a = 0; a < 2; ++a) {
    if (gd[a] == 0.0) {
      if (!(g0[a] >= 0.0 && g0[a] <= last[a])) return std::nullopt;
      continue;
    }
    double t0 = -g0[a] / gd[a], t1 = (last[a] - g0[a]) / gd[a];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  if (!(lo <= hi)) return std::nullopt;  // also refuses NaN

  auto height_difference = [&](double t, const CellPoint& cell, const CellPlane& plane) {
    glm::dvec2 g = g0 + t * gd;
    double u = std::clamp(g.x - cell.ix, 0.0, 1.0), v = std::clamp(g.y - cell.iz, 0.0, 1.0);
    return ray.origin.y + t * ray.direction.y - plane.at(u, v);
  };

  CellPoint cell = locate(*this, g0 + lo * gd);
  double t = lo;
  double f = height_difference(t, cell, cell_plane(*this, cell.ix, cell.iz, cell.u, cell.v));

  if (gd.x == 0.0 && gd.y == 0.0) {  // vertical: one point of the grid, f linear in t
    if (f == 0.0 || ray.direction.y == 0.0 || (f > 0.0) == (ray.direction.y > 0.0))
      return std::nullopt;
    double hit = t + f / -ray.direction.y;
    return hit <= t_max ? std::optional<double>(hit) : std::nullopt;
  }

  const double inf = std::numeric_limits<double>::infinity();
  for (uint64_t steps = 0; steps <= uint64_t(nx) + nz; ++steps) {
    auto boundary = [&](int a, uint32_t i) {
      if (gd[a] > 0.0) return (i + 1.0 - g0[a]) / gd[a];
      if (gd[a] < 0.0) return (i - g0[a]) / gd[a];
      return inf;
    };
    double tx = boundary(0, cell.ix), tz = boundary(1, cell.iz);
    double t_exit = std::max(t, std::min({tx, tz, hi}));

    // The height difference is linear within one triangle; split the cell's
    // stretch where the ray crosses the diagonal.
    std::array<double, 3> ends{t, t_exit, t_exit};
    size_t n_ends = 2;
    {
      // Diagonal as g(t) = ga + t * gb = 0: u - v (main) or u + v - 1 (anti).
      double ga, gb;
      if (diagonal == GridDiagonal::kMain) {
        ga = (g0.x - cell.ix) - (g0.y - cell.iz);
        gb = gd.x - gd.y;
      } else {
        ga = (g0.x - cell.ix) + (g0.y - cell.iz) - 1.0;
        gb = gd.x + gd.y;
      }
      if (gb != 0.0) {
        double td = -ga / gb;
        if (td > t && td < t_exit) {
          ends = {t, td, t_exit};
          n_ends = 3;
        }
      }
    }
    for (size_t k = 1; k < n_ends; ++k) {
      double ta = ends[k - 1], tb = ends[k];
      glm::dvec2 mid = g0 + 0.5 * (ta + tb) * gd;
      CellPlane plane = cell_plane(*this, cell.ix, cell.iz, std::clamp(mid.x - cell.ix, 0.0, 1.0),
                                   std::clamp(mid.y - cell.iz, 0.0, 1.0));
      double fb = height_difference(tb, cell, plane);
      // A crossing from either side; a start exactly on the surface is none.
      if ((f > 0.0 && fb <= 0.0) || (f < 0.0 && fb >= 0.0)) return ta + (tb - ta) * f / (f - fb);
      f = fb;
    }
    t = t_exit;
    if (t >= hi) return std::nullopt;
    // Step into the next cell; through a corner, step both ways.
    if (tx <= tz) {
      if (gd.x > 0.0 ? cell.ix + 2 >= nx : cell.ix == 0) return std::nullopt;
      cell.ix = gd.x > 0.0 ? cell.ix + 1 : cell.ix - 1;
    }
    if (tz <= tx) {
      if (gd.y > 0.0 ? cell.iz + 2 >= nz : cell.iz == 0) return std::nullopt;
      cell.iz = gd.y > 0.0 ? cell.iz + 1 : cell.iz - 1;
    }
  }
  return std::nullopt;
}

TriangleMesh grid_mesh(const Heightmap& m) {
  TriangleMesh mesh;
  mesh.positions.reserve(size_t(m.nx) * m.nz);
  for (uint32_t iz = 0; iz < m.nz; ++iz)
    for (uint32_t ix = 0; ix < m.nx; ++ix)
      mesh.positions.push_back(glm::vec3(glm::dvec3(m.origin.x + ix * m.spacing.x, m.height(ix, iz),
                                                    m.origin.y + iz * m.spacing.y)));
  mesh.indices.reserve(size_t(m.nx - 1) * (m.nz - 1) * 6);
  for (uint32_t iz = 0; iz + 1 < m.nz; ++iz) {
    for (uint32_t ix = 0; ix + 1 < m.nx; ++ix) {
      uint32_t a = iz * m.nx + ix, b = a + 1, c = a + m.nx, d = c + 1;
      if (m.diagonal == GridDiagonal::kMain)
        mesh.indices.insert(mesh.indices.end(), {a, c, d, a, d, b});
      else
        mesh.indices.insert(mesh.indices.end(), {a, c, b, b, c, d});
    }
  }
  mesh.normals = vertex_normals(mesh.positions, mesh.indices);
  mesh.bounds = bounds_of(mesh.positions);
  return mesh;
}

Box3 bounds_of(const std::vector<glm::vec3>& positions) {
  Box3 b;
  for (const glm::vec3& p : positions) {
    b.lo = glm::min(b.lo, glm::dvec3(p));
    b.hi = glm::max(b.hi, glm::dvec3(p));
  }
  return b;
}

std::vector<glm::vec3> vertex_normals(const std::vector<glm::vec3>& positions,
                                      const std::vector<uint32_t>& indices) {
  std::vector<glm::dvec3> sum(positions.size(), glm::dvec3(0.0));
  for (size_t i = 0; i + 2 < indices.size(); i += 3) {
    glm::dvec3 p0 = positions[indices[i]], p1 = positions[indices[i + 1]],
               p2 = positions[indices[i + 2]];
    glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);  // length = twice the area
    for (size_t k = 0; k < 3; ++k) sum[indices[i + k]] += n;
  }
  std::vector<glm::vec3> normals(positions.size());
  for (size_t i = 0; i < sum.size(); ++i) {
    double len = glm::length(sum[i]);
    normals[i] = len > 0.0 && std::isfinite(len) ? glm::vec3(sum[i] / len) : glm::vec3(0, 1, 0);
  }
  return normals;
}

std::optional<Heightmap> recover_heightmap(const std::vector<glm::vec3>& positions,
                                           const std::vector<uint32_t>& indices) {
  for (const glm::vec3& p : positions)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return std::nullopt;

  // The distinct x and z values are the grid lines: every vertex of a grid
  // column was made by the same arithmetic, so they agree exactly.
  auto distinct = [&](int axis) {
    std::vector<float> v;
    v.reserve(positions.size());
    for (const glm::vec3& p : positions) v.push_back(p[axis]);
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    return v;
  };
  std::vector<float> xs = distinct(0), zs = distinct(2);
  const size_t nx = xs.size(), nz = zs.size();
  if (nx < 2 || nz < 2 || nx * nz != positions.size()) return std::nullopt;

  Heightmap m;
  m.nx = uint32_t(nx);
  m.nz = uint32_t(nz);
  m.origin = {xs.front(), zs.front()};
  m.spacing = {(double(xs.back()) - xs.front()) / double(nx - 1),
               (double(zs.back()) - zs.front()) / double(nz - 1)};
  // Evenly spaced, allowing for the rounding of float coordinates.
  auto even = [](const std::vector<float>& lines, double first, double step) {
    for (size_t i = 0; i < lines.size(); ++i)
      if (std::abs(lines[i] - (first + double(i) * step)) > 1e-3 * step) return false;
    return true;
  };
  if (!even(xs, m.origin.x, m.spacing.x) || !even(zs, m.origin.y, m.spacing.y)) return std::nullopt;

  // Where each vertex sits on the grid; every grid point exactly once.
  std::vector<glm::uvec2> grid_of(positions.size());
  std::vector<uint8_t> filled(positions.size(), 0);
  m.heights.assign(positions.size(), 0.0f);
  for (size_t i = 0; i < positions.size(); ++i) {
    uint32_t ix = uint32_t(std::lower_bound(xs.begin(), xs.end(), positions[i].x) - xs.begin());
    uint32_t iz = uint32_t(std::lower_bound(zs.begin(), zs.end(), positions[i].z) - zs.begin());
    size_t slot = size_t(iz) * nx + ix;
    if (filled[slot]) return std::nullopt;
    filled[slot] = 1;
    m.heights[slot] = positions[i].y;
    grid_of[i] = {ix, iz};
  }

  // Exactly two triangles per cell, split along the same diagonal everywhere.
  const size_t cells = (nx - 1) * (nz - 1);
  if (indices.size() != cells * 6) return std::nullopt;
  std::vector<uint8_t> halves(cells, 0);
  std::optional<GridDiagonal> diagonal;
  for (size_t t = 0; t < indices.size(); t += 3) {
    glm::uvec2 g[3];
    for (int k = 0; k < 3; ++k) {
      if (indices[t + k] >= positions.size()) return std::nullopt;
      g[k] = grid_of[indices[t + k]];
    }
    glm::uvec2 lo = glm::min(g[0], glm::min(g[1], g[2]));
    unsigned corners = 0;  // bit 0 a, 1 b, 2 c, 3 d
    for (const glm::uvec2& p : g) {
      glm::uvec2 o = p - lo;
      if (o.x > 1 || o.y > 1) return std::nullopt;
      corners |= 1u << (o.x + 2 * o.y);
    }
    if (lo.x + 1 >= nx || lo.y + 1 >= nz) return std::nullopt;
    GridDiagonal d;
    uint8_t half;
    switch (corners) {
      case 0b1101:
        d = GridDiagonal::kMain, half = 1;
        break;  // a, c, d
      case 0b1011:
        d = GridDiagonal::kMain, half = 2;
        break;  // a, b, d
      case 0b0111:
        d = GridDiagonal::kAnti, half = 1;
        break;  // a, b, c
      case 0b1110:
        d = GridDiagonal::kAnti, half = 2;
        break;  // b, c, d
      default:
        return std::nullopt;  // degenerate
    }
    if (diagonal && *diagonal != d) return std::nullopt;
    diagonal = d;
    uint8_t& cell = halves[size_t(lo.y) * (nx - 1) + lo.x];
    if (cell & half) return std::nullopt;
    cell |= half;
  }
  m.diagonal = *diagonal;
  return m;
}

}  // namespace shafts
