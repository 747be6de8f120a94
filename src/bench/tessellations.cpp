#include "bench/tessellations.h"

#include <cmath>
#include <map>

namespace facet {
Tessellation uvSphere(double r, int rings, int segments) {
  Tessellation t;
  t.name = "UV sphere " + std::to_string(rings) + " x " + std::to_string(segments);
  t.points.push_back({0, 0, r});
  for (int i = 1; i < rings; ++i) {
    const double th = kPi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * kPi * j / segments;
      t.points.push_back(
          r * Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  }
  t.points.push_back({0, 0, -r});
  const int south = static_cast<int>(t.points.size()) - 1;
  auto at = [&](int ring, int j) { return 1 + (ring - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) {
    t.triangles.push_back({0, at(1, j), at(1, j + 1)});
    for (int i = 1; i + 1 < rings; ++i) {
      t.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      t.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
    t.triangles.push_back({at(rings - 1, j), south, at(rings - 1, j + 1)});
  }
  t.corners = static_cast<int>(t.points.size());
  return t;
}

Tessellation icosphere(double r, int levels) {
  Tessellation t;
  t.name = "icosphere, " + std::to_string(levels) + " subdivisions";
  const double phi = (1 + std::sqrt(5.0)) / 2;
  t.points = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
              {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
              {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
  t.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (Vec3& p : t.points) p = r * p.normalized();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      t.points.push_back(r * (t.points[a] + t.points[b]).normalized());
      return mid[key] = static_cast<int>(t.points.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& f : t.triangles) {
      const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    t.triangles = std::move(next);
  }
  t.corners = static_cast<int>(t.points.size());
  return t;
}

Tessellation cylinder(double r, double h, int segments) {
  Tessellation t;
  t.name = "cylinder, " + std::to_string(segments) + " segments";
  for (int j = 0; j < segments; ++j) {
    const double ph = 2 * kPi * j / segments;
    t.points.push_back({r * std::cos(ph), r * std::sin(ph), -h / 2});
    t.points.push_back({r * std::cos(ph), r * std::sin(ph), h / 2});
  }
  const int bottom = static_cast<int>(t.points.size());
  t.points.push_back({0, 0, -h / 2});
  t.points.push_back({0, 0, h / 2});
  for (int j = 0; j < segments; ++j) {
    const int a = 2 * j, b = 2 * ((j + 1) % segments);
    t.triangles.push_back({a, b, b + 1});
    t.triangles.push_back({a, b + 1, a + 1});
    t.triangles.push_back({bottom, b, a});
    t.triangles.push_back({bottom + 1, a + 1, b + 1});
  }
  t.corners = 2 * segments;
  return t;
}

Tessellation gridCube(double a, int k) {
  Tessellation t;
  t.name = "cube, " + std::to_string(k) + " x " + std::to_string(k) + " grid a face";
  std::map<std::array<int, 3>, int> index;  // integer grid coordinates -> point
  auto point = [&](std::array<int, 3> g) {
    auto it = index.find(g);
    if (it != index.end()) return it->second;
    t.points.push_back(a * (Vec3(g[0], g[1], g[2]) / k - Vec3::Constant(0.5)));
    return index[g] = static_cast<int>(t.points.size()) - 1;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
          auto g = [&](int di, int dj) {
            std::array<int, 3> c{};
            c[axis] = side * k;
            c[u] = i + di;
            c[v] = j + dj;
            return point(c);
          };
          // u x v = +axis: counter-clockwise from outside on the + side.
          if (side == 1) {
            t.triangles.push_back({g(0, 0), g(1, 0), g(1, 1)});
            t.triangles.push_back({g(0, 0), g(1, 1), g(0, 1)});
          } else {
            t.triangles.push_back({g(0, 0), g(1, 1), g(1, 0)});
            t.triangles.push_back({g(0, 0), g(0, 1), g(1, 1)});
          }
        }
    }
  t.corners = 8;
  return t;
}

Moments tessellationMoments(const Tessellation& t) {
  Moments m;
  for (const auto& f : t.triangles) {
    const Vec3 &a = t.points[f[0]], &b = t.points[f[1]], &c = t.points[f[2]];
    const double det = a.dot(b.cross(c));
    const Vec3 s = a + b + c;
    m.volume += det / 6;
    m.first += det / 24 * s;
    // Covariance of the tetrahedron (0, a, b, c): det/120 (a a^T + b b^T + c c^T + s s^T).
    m.second +=
        det / 120 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  return m;
}

}  // namespace facet
