/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "detail/itkSMSMConvexHull.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_3.h>
#include <CGAL/hilbert_sort.h>

#include "itkMacro.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>

namespace itk
{

namespace
{
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CGALPoint = Kernel::Point_3;
using Triangulation = CGAL::Triangulation_3<Kernel>;
} // namespace

// The hull comes from a 3D triangulation of the points: its facets incident to the infinite vertex are the
// hull's triangles. (CGAL 5.5's quickhull, convex_hull_3, fails on the many coplanar points of rotated voxel
// grids: the assertion "it != border.end()" in ch_quickhull_3_scan, a crash without assertions. The
// triangulation handles these degeneracies exactly.)
SMSMConvexHull3D
SMSMComputeConvexHull3D(const std::vector<std::array<double, 3>> & points)
{
  SMSMConvexHull3D hull;
  if (points.empty())
  {
    return hull;
  }
  std::vector<CGALPoint> input;
  input.reserve(points.size());
  for (const auto & p : points)
  {
    input.emplace_back(p[0], p[1], p[2]);
  }
  // A deterministic insertion order (Hilbert sort with the median policy uses no randomness); each point is
  // located from the previous one.
  CGAL::hilbert_sort(input.begin(), input.end());
  Triangulation                triangulation;
  Triangulation::Vertex_handle hint;
  for (const CGALPoint & p : input)
  {
    hint = (hint == Triangulation::Vertex_handle()) ? triangulation.insert(p) : triangulation.insert(p, hint);
  }
  hull.dimension = triangulation.dimension();
  if (hull.dimension < 3)
  {
    return hull;
  }

  const Triangulation::Vertex_handle      infinite = triangulation.infinite_vertex();
  std::vector<Triangulation::Cell_handle> cells;
  triangulation.incident_cells(infinite, std::back_inserter(cells));
  // Hull vertices numbered in the order the hull's triangles meet them.
  std::unordered_map<const void *, std::size_t> index;
  index.reserve(2 * cells.size());
  hull.triangles.reserve(cells.size());
  for (const Triangulation::Cell_handle & c : cells)
  {
    const int                  i = c->index(infinite);
    std::array<std::size_t, 3> t{};
    for (int k = 0; k < 3; ++k)
    {
      const Triangulation::Vertex_handle v = c->vertex((i + 1 + k) & 3);
      const auto                         found = index.emplace(static_cast<const void *>(&*v), hull.vertices.size());
      if (found.second)
      {
        hull.vertices.push_back({ v->point().x(), v->point().y(), v->point().z() });
      }
      t[k] = found.first->second;
    }
    hull.triangles.push_back(t);
  }

  std::array<double, 3> centroid{ 0.0, 0.0, 0.0 };
  for (const auto & v : hull.vertices)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      centroid[d] += v[d];
    }
  }
  for (double & c : centroid)
  {
    c /= static_cast<double>(hull.vertices.size());
  }

  // Facet planes, oriented so that the centroid (strictly inside a solid hull) is on the inner side; the
  // triangles are reoriented to match (counter-clockwise seen from outside). Each plane keeps its triangle.
  std::vector<std::pair<std::array<double, 4>, std::size_t>> planes;
  planes.reserve(hull.triangles.size());
  for (std::size_t triangle = 0; triangle < hull.triangles.size(); ++triangle)
  {
    auto &       t = hull.triangles[triangle];
    const auto & a = hull.vertices[t[0]];
    const auto & b = hull.vertices[t[1]];
    const auto & c = hull.vertices[t[2]];
    const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
    const double w[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
    double       n[3] = { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0] };
    const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(length > 0.0))
    {
      continue; // Numerically degenerate triangle; its neighbours bound the hull.
    }
    for (double & x : n)
    {
      x /= length;
    }
    double offset = n[0] * a[0] + n[1] * a[1] + n[2] * a[2];
    if (n[0] * centroid[0] + n[1] * centroid[1] + n[2] * centroid[2] > offset)
    {
      for (double & x : n)
      {
        x = -x;
      }
      offset = -offset;
      std::swap(t[1], t[2]);
    }
    planes.push_back({ { n[0], n[1], n[2], offset }, triangle });
  }

  // Merge the planes of coplanar triangles (flat sides of voxel objects have many), keeping the largest offset.
  std::sort(planes.begin(), planes.end());
  constexpr double normalTolerance = 1e-9;
  double           scale = 1.0;
  for (const auto & v : hull.vertices)
  {
    scale = std::max({ scale, std::abs(v[0]), std::abs(v[1]), std::abs(v[2]) });
  }
  const double offsetTolerance = 1e-9 * scale;
  hull.trianglePlanes.assign(hull.triangles.size(), SMSMConvexHull3D::NoPlane);
  for (const auto & [p, triangle] : planes)
  {
    bool merged = false;
    if (!hull.planes.empty())
    {
      auto & q = hull.planes.back();
      if (std::abs(p[0] - q[0]) < normalTolerance && std::abs(p[1] - q[1]) < normalTolerance &&
          std::abs(p[2] - q[2]) < normalTolerance && std::abs(p[3] - q[3]) < offsetTolerance)
      {
        q[3] = std::max(q[3], p[3]);
        merged = true;
      }
    }
    if (!merged)
    {
      hull.planes.push_back(p);
    }
    hull.trianglePlanes[triangle] = hull.planes.size() - 1;
  }
  return hull;
}

} // end namespace itk
