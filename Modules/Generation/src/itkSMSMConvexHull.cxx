/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMConvexHull.h"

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
  // Hull vertices numbered in the order the hull's triangles meet them (a hash map: a tree map of handles was
  // a tenth of the region marking at 256^3).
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
  // triangles are reoriented to match (counter-clockwise seen from outside).
  std::vector<std::array<double, 4>> planes;
  planes.reserve(hull.triangles.size());
  for (auto & t : hull.triangles)
  {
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
    planes.push_back({ n[0], n[1], n[2], offset });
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
  for (const auto & p : planes)
  {
    if (!hull.planes.empty())
    {
      auto & q = hull.planes.back();
      if (std::abs(p[0] - q[0]) < normalTolerance && std::abs(p[1] - q[1]) < normalTolerance &&
          std::abs(p[2] - q[2]) < normalTolerance && std::abs(p[3] - q[3]) < offsetTolerance)
      {
        q[3] = std::max(q[3], p[3]);
        continue;
      }
    }
    hull.planes.push_back(p);
  }
  return hull;
}

namespace
{
__extension__ typedef __int128 Wide; // n.q - c of grid points in [0, 2^20) needs about 65 bits

using GridPoint = std::array<std::int64_t, 3>;

GridPoint
Difference(const GridPoint & a, const GridPoint & b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}

GridPoint
Cross(const GridPoint & u, const GridPoint & w)
{
  // Components below 2^41 for coordinates in [0, 2^20).
  return { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0] };
}

Wide
Dot(const GridPoint & n, const GridPoint & q)
{
  return static_cast<Wide>(n[0]) * q[0] + static_cast<Wide>(n[1]) * q[1] + static_cast<Wide>(n[2]) * q[2];
}

constexpr std::uint32_t noPoint = std::numeric_limits<std::uint32_t>::max();

/** A triangle of the hull under construction: vertices counter-clockwise seen from outside, the neighbour
 * across each edge v[e] -> v[e + 1], the outward normal n and offset c (n.x <= c inside), and the first of the
 * points it alone is responsible for (each outside point belongs to one triangle that it sees; a list linked
 * through the points). */
struct Face
{
  std::array<std::uint32_t, 3> v;
  std::array<std::uint32_t, 3> neighbour;
  GridPoint                    n;
  Wide                         c;
  std::uint32_t                outside{ noPoint };
  std::uint32_t                visited{ 0 };
  bool                         alive{ true };
};

Wide
Height(const Face & f, const GridPoint & q)
{
  return Dot(f.n, q) - f.c;
}
} // namespace

SMSMGridConvexHull3D
SMSMComputeGridConvexHull3D(const std::vector<GridPoint> & points)
{
  SMSMGridConvexHull3D   hull;
  constexpr std::int64_t limit = std::int64_t{ 1 } << 20;
  for (const GridPoint & p : points)
  {
    for (const std::int64_t x : p)
    {
      if (x < 0 || x >= limit)
      {
        itkGenericExceptionMacro("SMSMComputeGridConvexHull3D: the coordinate " << x
                                                                                << " is outside [0, 2^20); shift or "
                                                                                   "use SMSMComputeConvexHull3D.");
      }
    }
  }
  if (points.empty())
  {
    return hull;
  }
  const auto count = static_cast<std::uint32_t>(points.size());

  // The first simplex, from extreme points: the lexicographically smallest and largest points, the point
  // farthest from their line, the point farthest from the plane of the three.
  std::uint32_t a = 0;
  std::uint32_t b = 0;
  for (std::uint32_t i = 1; i < count; ++i)
  {
    a = points[i] < points[a] ? i : a;
    b = points[b] < points[i] ? i : b;
  }
  if (points[a] == points[b])
  {
    hull.dimension = 0;
    return hull;
  }
  const GridPoint ab = Difference(points[b], points[a]);
  std::uint32_t   c = a;
  Wide            best = 0;
  for (std::uint32_t i = 0; i < count; ++i)
  {
    const GridPoint n = Cross(ab, Difference(points[i], points[a]));
    const Wide      size = Dot(n, n); // below 2^84
    if (size > best)
    {
      best = size;
      c = i;
    }
  }
  if (best == 0)
  {
    hull.dimension = 1;
    return hull;
  }
  const GridPoint normal = Cross(ab, Difference(points[c], points[a]));
  std::uint32_t   d = a;
  best = 0;
  for (std::uint32_t i = 0; i < count; ++i)
  {
    const Wide h = Dot(normal, Difference(points[i], points[a]));
    const Wide size = h < 0 ? -h : h;
    if (size > best)
    {
      best = size;
      d = i;
    }
  }
  if (best == 0)
  {
    hull.dimension = 2;
    return hull;
  }
  hull.dimension = 3;

  std::vector<Face> faces;
  faces.reserve(8 * static_cast<std::size_t>(count) + 16);
  // The next point of each point's outside list.
  std::vector<std::uint32_t> nextOutside(count, noPoint);
  const auto                 addOutside = [&](std::uint32_t f, std::uint32_t i) {
    nextOutside[i] = faces[f].outside;
    faces[f].outside = i;
  };
  const auto makeFace = [&](std::uint32_t p, std::uint32_t q, std::uint32_t r) {
    Face f;
    f.v = { p, q, r };
    f.neighbour = { 0, 0, 0 };
    f.n = Cross(Difference(points[q], points[p]), Difference(points[r], points[p]));
    f.c = Dot(f.n, points[p]);
    faces.push_back(f);
    return static_cast<std::uint32_t>(faces.size() - 1);
  };
  // The simplex's four triangles, each oriented away from the vertex it does not hold.
  const std::array<std::uint32_t, 4> simplex{ { a, b, c, d } };
  for (unsigned int omit = 0; omit < 4; ++omit)
  {
    std::array<std::uint32_t, 3> t{};
    unsigned int                 k = 0;
    for (unsigned int i = 0; i < 4; ++i)
    {
      if (i != omit)
      {
        t[k++] = simplex[i];
      }
    }
    const std::uint32_t f = makeFace(t[0], t[1], t[2]);
    if (Height(faces[f], points[simplex[omit]]) > 0)
    {
      faces.pop_back();
      makeFace(t[0], t[2], t[1]);
    }
  }
  // Neighbours of the simplex's triangles: the triangle holding the reversed edge.
  for (std::uint32_t f = 0; f < 4; ++f)
  {
    for (unsigned int e = 0; e < 3; ++e)
    {
      const std::uint32_t from = faces[f].v[e];
      const std::uint32_t to = faces[f].v[(e + 1) % 3];
      for (std::uint32_t g = 0; g < 4; ++g)
      {
        for (unsigned int k = 0; g != f && k < 3; ++k)
        {
          if (faces[g].v[k] == to && faces[g].v[(k + 1) % 3] == from)
          {
            faces[f].neighbour[e] = g;
          }
        }
      }
    }
  }
  // Every other point to the first triangle it sees; points that see none are inside.
  for (std::uint32_t i = 0; i < count; ++i)
  {
    if (i == a || i == b || i == c || i == d)
    {
      continue;
    }
    for (std::uint32_t f = 0; f < 4; ++f)
    {
      if (Height(faces[f], points[i]) > 0)
      {
        addOutside(f, i);
        break;
      }
    }
  }

  // Quickhull: the farthest outside point of a triangle joins the hull; the triangles it sees go, and new ones
  // join it to the horizon (the edges between triangles it sees and triangles it does not see: it sees a
  // triangle when it is strictly outside its plane, so that a point in the plane of a flat side extends that
  // side). The outside points of the triangles that went move to a new triangle they see, or are inside.
  // (A point outside the new hull that saw a removed triangle sees one of the new triangles.)
  std::vector<std::uint32_t> pending{ 0, 1, 2, 3 };
  std::vector<std::uint32_t> visible;
  std::vector<std::uint32_t> stack;
  struct HorizonEdge
  {
    std::uint32_t from, to, beyond;
  };
  std::vector<HorizonEdge>   horizon;
  std::vector<std::uint32_t> created;
  std::vector<std::uint32_t> startsAt(count, 0); // the new triangle whose horizon edge starts at a vertex
  std::vector<std::uint32_t> endsAt(count, 0);   // ... and ends at it
  std::uint32_t              visit = 0;
  while (!pending.empty())
  {
    const std::uint32_t start = pending.back();
    pending.pop_back();
    if (!faces[start].alive || faces[start].outside == noPoint)
    {
      continue;
    }
    std::uint32_t apex = faces[start].outside;
    Wide          farthest = Height(faces[start], points[apex]);
    for (std::uint32_t i = faces[start].outside; i != noPoint; i = nextOutside[i])
    {
      const Wide h = Height(faces[start], points[i]);
      if (h > farthest)
      {
        farthest = h;
        apex = i;
      }
    }
    const GridPoint & q = points[apex];
    // The triangles the apex sees: a connected patch around `start`.
    ++visit;
    visible.clear();
    horizon.clear();
    stack.assign(1, start);
    faces[start].visited = visit;
    while (!stack.empty())
    {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      visible.push_back(f);
      for (unsigned int e = 0; e < 3; ++e)
      {
        const std::uint32_t g = faces[f].neighbour[e];
        if (faces[g].visited == visit)
        {
          continue;
        }
        if (Height(faces[g], q) > 0)
        {
          faces[g].visited = visit;
          stack.push_back(g);
        }
      }
    }
    for (const std::uint32_t f : visible)
    {
      for (unsigned int e = 0; e < 3; ++e)
      {
        const std::uint32_t g = faces[f].neighbour[e];
        if (faces[g].visited != visit)
        {
          horizon.push_back({ faces[f].v[e], faces[f].v[(e + 1) % 3], g });
        }
      }
    }
    // The new triangles, linked to the triangles beyond the horizon and to each other.
    created.clear();
    for (const HorizonEdge & h : horizon)
    {
      const std::uint32_t f = makeFace(h.from, h.to, apex);
      faces[f].neighbour[0] = h.beyond;
      Face & beyond = faces[h.beyond];
      for (unsigned int k = 0; k < 3; ++k)
      {
        if (beyond.v[k] == h.to && beyond.v[(k + 1) % 3] == h.from)
        {
          beyond.neighbour[k] = f;
        }
      }
      startsAt[h.from] = f;
      endsAt[h.to] = f;
      created.push_back(f);
    }
    for (const std::uint32_t f : created)
    {
      faces[f].neighbour[1] = startsAt[faces[f].v[1]]; // edge to -> apex
      faces[f].neighbour[2] = endsAt[faces[f].v[0]];   // edge apex -> from
    }
    for (const std::uint32_t f : visible)
    {
      faces[f].alive = false;
      std::uint32_t next = noPoint;
      for (std::uint32_t i = faces[f].outside; i != noPoint; i = next)
      {
        next = nextOutside[i];
        if (i == apex)
        {
          continue;
        }
        for (const std::uint32_t g : created)
        {
          if (Height(faces[g], points[i]) > 0)
          {
            addOutside(g, i);
            break;
          }
        }
      }
      faces[f].outside = noPoint;
    }
    for (const std::uint32_t f : created)
    {
      if (faces[f].outside != noPoint)
      {
        pending.push_back(f);
      }
    }
  }

  // The triangles left, their vertices numbered as they are met, and their planes reduced and merged.
  std::vector<std::uint32_t> number(count, std::numeric_limits<std::uint32_t>::max());
  for (const Face & f : faces)
  {
    if (!f.alive)
    {
      continue;
    }
    std::array<std::size_t, 3> t{};
    for (unsigned int k = 0; k < 3; ++k)
    {
      if (number[f.v[k]] == std::numeric_limits<std::uint32_t>::max())
      {
        number[f.v[k]] = static_cast<std::uint32_t>(hull.vertices.size());
        hull.vertices.push_back(points[f.v[k]]);
      }
      t[k] = number[f.v[k]];
    }
    hull.triangles.push_back(t);
    const std::int64_t divisor =
      std::gcd(std::gcd(std::abs(f.n[0]), std::abs(f.n[1])), std::abs(f.n[2])); // > 0: no triangle is flat
    // |c| <= |n| . x < 2^63 for coordinates in [0, 2^20).
    hull.planes.push_back(
      { f.n[0] / divisor, f.n[1] / divisor, f.n[2] / divisor, static_cast<std::int64_t>(f.c / divisor) });
  }
  std::vector<std::array<std::int64_t, 4>> trianglePlanes = hull.planes;
  std::sort(hull.planes.begin(), hull.planes.end());
  hull.planes.erase(std::unique(hull.planes.begin(), hull.planes.end()), hull.planes.end());
  hull.trianglePlanes.reserve(trianglePlanes.size());
  for (const auto & plane : trianglePlanes)
  {
    hull.trianglePlanes.push_back(
      static_cast<std::size_t>(std::lower_bound(hull.planes.begin(), hull.planes.end(), plane) - hull.planes.begin()));
  }
  return hull;
}

namespace
{
/** floor(numerator / denominator) for denominator > 0, exact. */
inline std::int64_t
FloorDivide(std::int64_t numerator, std::int64_t denominator)
{
  constexpr std::int64_t exactDouble = std::int64_t{ 1 } << 53;
  if (numerator > -exactDouble && numerator < exactDouble && denominator < exactDouble)
  {
    // Both exact in double; the rounded quotient's floor is off by at most one, which the remainder corrects.
    auto quotient =
      static_cast<std::int64_t>(std::floor(static_cast<double>(numerator) / static_cast<double>(denominator)));
    const std::int64_t remainder = numerator - quotient * denominator;
    if (remainder < 0)
    {
      --quotient;
    }
    else if (remainder >= denominator)
    {
      ++quotient;
    }
    return quotient;
  }
  std::int64_t quotient = numerator / denominator;
  if (numerator % denominator != 0 && numerator < 0)
  {
    --quotient;
  }
  return quotient;
}

unsigned int
BitLength(Wide value)
{
  unsigned int bits = 0;
  for (value = value < 0 ? -value : value; value != 0; value >>= 1)
  {
    ++bits;
  }
  return bits;
}

/** The bound (e - b j) / a of one facet on the lines j of a slice (a > 0). */
struct SliceBound
{
  std::int64_t e, b, a;
  std::int64_t
  At(std::int64_t j) const
  {
    return FloorDivide(e - b * j, a);
  }
};

/** Replaces the bounds by their lower envelope in j, in order of increasing j (exact when the bits of the bounds'
 * break points fit, see SMSMGridHullLineIntervals()). */
void
LowerEnvelope(std::vector<SliceBound> & bounds, std::vector<SliceBound> & scratch)
{
  // By decreasing slope -b / a; of parallel ones the lowest (smallest e / a) first.
  std::sort(bounds.begin(), bounds.end(), [](const SliceBound & x, const SliceBound & y) {
    const Wide left = static_cast<Wide>(x.b) * y.a, right = static_cast<Wide>(y.b) * x.a;
    if (left != right)
    {
      return left < right;
    }
    return static_cast<Wide>(x.e) * y.a < static_cast<Wide>(y.e) * x.a;
  });
  // j of the meeting point of x and y (x before y) is N / D with D < 0.
  const auto meeting = [](const SliceBound & x, const SliceBound & y) {
    return std::array<Wide, 2>{ static_cast<Wide>(x.e) * y.a - static_cast<Wide>(y.e) * x.a,
                                static_cast<Wide>(x.b) * y.a - static_cast<Wide>(y.b) * x.a };
  };
  scratch.clear();
  for (const SliceBound & bound : bounds)
  {
    if (!scratch.empty() &&
        static_cast<Wide>(scratch.back().b) * bound.a == static_cast<Wide>(bound.b) * scratch.back().a)
    {
      continue; // parallel to the one before, and not lower
    }
    // The last one is not on the envelope when the new one meets the one before it no later than the last does.
    while (scratch.size() >= 2)
    {
      const auto m13 = meeting(scratch[scratch.size() - 2], bound);
      const auto m12 = meeting(scratch[scratch.size() - 2], scratch.back());
      if (m13[0] * m12[1] <= m12[0] * m13[1])
      {
        scratch.pop_back();
      }
      else
      {
        break;
      }
    }
    scratch.push_back(bound);
  }
  bounds.swap(scratch);
}
} // namespace

void
SMSMGridHullLineIntervals(const SMSMGridConvexHull3D &                hull,
                          const std::array<std::int64_t, 3> &         size,
                          std::vector<std::array<std::uint32_t, 2>> & intervals,
                          bool                                        useEnvelope)
{
  constexpr std::int64_t limit = std::int64_t{ 1 } << 20;
  for (const std::int64_t s : size)
  {
    if (s < 1 || s >= limit)
    {
      itkGenericExceptionMacro("SMSMGridHullLineIntervals: the grid size " << s << " is outside [1, 2^20).");
    }
  }
  if (hull.dimension < 3 || hull.planes.empty() || hull.trianglePlanes.size() != hull.triangles.size())
  {
    itkGenericExceptionMacro("SMSMGridHullLineIntervals needs a solid hull (dimension 3) with its triangles' planes.");
  }
  const std::int64_t s0 = size[0], s1 = size[1], s2 = size[2];
  intervals.assign(static_cast<std::size_t>(s1 * s2), { { 1, 0 } });

  // Each plane's slices: those its triangles span.
  const std::size_t         numberOfPlanes = hull.planes.size();
  std::vector<std::int64_t> planeFirst(numberOfPlanes, std::numeric_limits<std::int64_t>::max());
  std::vector<std::int64_t> planeLast(numberOfPlanes, std::numeric_limits<std::int64_t>::min());
  std::int64_t              hullFirst = std::numeric_limits<std::int64_t>::max();
  std::int64_t              hullLast = std::numeric_limits<std::int64_t>::min();
  for (std::size_t t = 0; t < hull.triangles.size(); ++t)
  {
    const std::size_t p = hull.trianglePlanes[t];
    for (const std::size_t v : hull.triangles[t])
    {
      const std::int64_t k = hull.vertices[v][2];
      planeFirst[p] = std::min(planeFirst[p], k);
      planeLast[p] = std::max(planeLast[p], k);
      hullFirst = std::min(hullFirst, k);
      hullLast = std::max(hullLast, k);
    }
  }
  // The envelope's comparisons multiply a break point's numerator (about e * a) by another's denominator (about
  // a * a): they are exact in 128 bits when bits(e) + 3 bits(a) + 2 <= 126.
  Wide largestCoefficient = 0, largestOffset = 0;
  for (const auto & q : hull.planes)
  {
    largestCoefficient =
      std::max<Wide>({ largestCoefficient, q[0] < 0 ? -q[0] : q[0], q[1] < 0 ? -q[1] : q[1], q[2] < 0 ? -q[2] : q[2] });
    largestOffset = std::max<Wide>(largestOffset, q[3] < 0 ? -q[3] : q[3]);
  }
  const Wide largestBound = largestOffset + largestCoefficient * (s1 + s2);
  const bool envelope = useEnvelope && BitLength(largestBound) + 3 * BitLength(largestCoefficient) + 2 <= 126;
  std::vector<std::size_t> order(numberOfPlanes);
  std::iota(order.begin(), order.end(), std::size_t{ 0 });
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return planeFirst[x] < planeFirst[y] || (planeFirst[x] == planeFirst[y] && x < y);
  });

  std::size_t              next = 0;
  std::vector<std::size_t> active;
  std::vector<SliceBound>  upper, lower, scratch; // i <= upper, -i <= lower (both with a > 0)
  for (std::int64_t k = std::max<std::int64_t>(0, hullFirst); k <= std::min(s2 - 1, hullLast); ++k)
  {
    while (next < numberOfPlanes && planeFirst[order[next]] <= k)
    {
      active.push_back(order[next++]);
    }
    active.erase(std::remove_if(active.begin(), active.end(), [&](std::size_t p) { return planeLast[p] < k; }),
                 active.end());
    // The slice's bounds: n_x i + n_y j <= c - n_z k = e.
    upper.clear();
    lower.clear();
    std::int64_t jFirst = 0, jLast = s1 - 1;
    for (const std::size_t p : active)
    {
      const auto &       q = hull.planes[p];
      const std::int64_t e = q[3] - q[2] * k;
      if (q[0] > 0)
      {
        upper.push_back({ e, q[1], q[0] });
      }
      else if (q[0] < 0)
      {
        lower.push_back({ e, q[1], -q[0] }); // -|n_x| i <= e - n_y j: -i <= (e - n_y j) / |n_x|
      }
      else if (q[1] > 0)
      {
        jLast = std::min(jLast, FloorDivide(e, q[1]));
      }
      else if (q[1] < 0)
      {
        jFirst = std::max(jFirst, -FloorDivide(e, -q[1]));
      }
      else if (e < 0)
      {
        jLast = -1; // n_z k <= c fails: the slice is outside the hull
      }
    }
    if (upper.empty() || lower.empty())
    {
      continue; // (a section is bounded on both sides; kept for safety)
    }
    std::array<std::uint32_t, 2> * row = intervals.data() + s1 * k;
    if (envelope)
    {
      LowerEnvelope(upper, scratch);
      LowerEnvelope(lower, scratch);
      std::size_t u = 0, l = 0;
      // Along increasing j the envelope moves on to the next bound once that one is no higher.
      const auto advance = [](const std::vector<SliceBound> & bounds, std::size_t & at, std::int64_t j) {
        while (at + 1 < bounds.size() && static_cast<Wide>(bounds[at + 1].e - bounds[at + 1].b * j) * bounds[at].a <=
                                           static_cast<Wide>(bounds[at].e - bounds[at].b * j) * bounds[at + 1].a)
        {
          ++at;
        }
      };
      for (std::int64_t j = jFirst; j <= jLast; ++j)
      {
        advance(upper, u, j);
        advance(lower, l, j);
        const std::int64_t first = std::max<std::int64_t>(0, -lower[l].At(j));
        const std::int64_t last = std::min(s0 - 1, upper[u].At(j));
        if (first <= last)
        {
          row[j] = { static_cast<std::uint32_t>(first), static_cast<std::uint32_t>(last) };
        }
      }
    }
    else
    {
      for (std::int64_t j = jFirst; j <= jLast; ++j)
      {
        std::int64_t first = 0, last = s0 - 1;
        for (const SliceBound & bound : upper)
        {
          last = std::min(last, bound.At(j));
        }
        for (const SliceBound & bound : lower)
        {
          first = std::max(first, -bound.At(j));
        }
        if (first <= last)
        {
          row[j] = { static_cast<std::uint32_t>(first), static_cast<std::uint32_t>(last) };
        }
      }
    }
  }
}

} // end namespace itk
