/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMConvexHull.h"

#include "itkMacro.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>

namespace
{
using GridPoint = std::array<std::int64_t, 3>;
using Plane = std::array<std::int64_t, 4>;

GridPoint
Sub(const GridPoint & a, const GridPoint & b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}

GridPoint
CrossOf(const GridPoint & u, const GridPoint & w)
{
  return { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0] };
}

std::int64_t
DotOf(const GridPoint & a, const GridPoint & b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// The facet planes by brute force: every plane through three points with all points on one side, reduced.
std::set<Plane>
BruteForcePlanes(const std::vector<GridPoint> & points)
{
  std::set<Plane> planes;
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = i + 1; j < points.size(); ++j)
      for (std::size_t k = j + 1; k < points.size(); ++k)
      {
        GridPoint n = CrossOf(Sub(points[j], points[i]), Sub(points[k], points[i]));
        if (n == GridPoint{ 0, 0, 0 })
          continue;
        const std::int64_t c = DotOf(n, points[i]);
        bool               below = true, above = true;
        for (const GridPoint & q : points)
        {
          below = below && DotOf(n, q) <= c;
          above = above && DotOf(n, q) >= c;
        }
        for (const int sign : { 1, -1 })
        {
          if ((sign == 1 && below) || (sign == -1 && above))
          {
            const std::int64_t g = std::gcd(std::gcd(std::abs(n[0]), std::abs(n[1])), std::abs(n[2]));
            planes.insert({ sign * n[0] / g, sign * n[1] / g, sign * n[2] / g, sign * c / g });
          }
        }
      }
  return planes;
}

// Invariants of a solid hull: every point inside every plane, each plane on three non-collinear points, the
// triangles a closed oriented surface of genus 0 whose normals are those of the planes.
void
ExpectValidHull(const std::vector<GridPoint> & points, const itk::SMSMGridConvexHull3D & hull)
{
  ASSERT_EQ(hull.dimension, 3);
  for (const Plane & p : hull.planes)
  {
    std::vector<GridPoint> on;
    for (const GridPoint & q : points)
    {
      const std::int64_t h = p[0] * q[0] + p[1] * q[1] + p[2] * q[2] - p[3];
      ASSERT_LE(h, 0) << "a point is outside a hull plane";
      if (h == 0)
        on.push_back(q);
    }
    bool spans = false;
    for (std::size_t k = 2; k < on.size() && !spans; ++k)
      for (std::size_t j = 1; j < k && !spans; ++j)
        spans = CrossOf(Sub(on[j], on[0]), Sub(on[k], on[0])) != GridPoint{ 0, 0, 0 };
    EXPECT_TRUE(spans) << "a plane that is not a facet";
  }
  std::map<std::pair<std::size_t, std::size_t>, int> edges;
  const std::set<Plane>                              planeSet(hull.planes.begin(), hull.planes.end());
  for (const auto & t : hull.triangles)
  {
    for (unsigned int e = 0; e < 3; ++e)
      ++edges[{ t[e], t[(e + 1) % 3] }];
    const GridPoint n =
      CrossOf(Sub(hull.vertices[t[1]], hull.vertices[t[0]]), Sub(hull.vertices[t[2]], hull.vertices[t[0]]));
    const std::int64_t g = std::gcd(std::gcd(std::abs(n[0]), std::abs(n[1])), std::abs(n[2]));
    ASSERT_GT(g, 0) << "a flat triangle";
    const Plane p{ n[0] / g, n[1] / g, n[2] / g, DotOf(n, hull.vertices[t[0]]) / g };
    EXPECT_EQ(planeSet.count(p), 1u) << "a triangle not oriented outward or not on a hull plane";
  }
  for (const auto & e : edges)
  {
    EXPECT_EQ(e.second, 1) << "a directed edge twice";
    EXPECT_EQ(edges.count({ e.first.second, e.first.first }), 1u) << "an edge without its reverse";
  }
  const long v = static_cast<long>(hull.vertices.size());
  const long f = static_cast<long>(hull.triangles.size());
  const long e = static_cast<long>(edges.size()) / 2;
  EXPECT_EQ(v - e + f, 2) << "Euler characteristic of the hull surface";
}

std::vector<GridPoint>
RandomPoints(std::mt19937 & random, std::size_t n, std::int64_t extent)
{
  std::uniform_int_distribution<std::int64_t> coordinate(0, extent);
  std::vector<GridPoint>                      points(n);
  for (auto & p : points)
    p = { coordinate(random), coordinate(random), coordinate(random) };
  return points;
}
} // namespace

TEST(SMSMGridConvexHull, CubeWithPointsOnItsFacesHasSixPlanes)
{
  // The corners of a cube, points on its faces and edges, and inside: many coplanar and collinear points.
  std::vector<GridPoint> points;
  for (std::int64_t x = 0; x <= 4; ++x)
    for (std::int64_t y = 0; y <= 4; ++y)
      for (std::int64_t z = 0; z <= 4; ++z)
        points.push_back({ 10 + x, 20 + y, 30 + z });
  const itk::SMSMGridConvexHull3D hull = itk::SMSMComputeGridConvexHull3D(points);
  ExpectValidHull(points, hull);
  const std::vector<Plane> expected{ { -1, 0, 0, -10 }, { 0, -1, 0, -20 }, { 0, 0, -1, -30 },
                                     { 0, 0, 1, 34 },   { 0, 1, 0, 24 },   { 1, 0, 0, 14 } };
  EXPECT_EQ(hull.planes, expected);
  // The vertices are on the hull's boundary (corners, and possibly points on its edges and faces).
  EXPECT_GE(hull.vertices.size(), 8u);
}

TEST(SMSMGridConvexHull, LowerDimensionsAndBadInput)
{
  EXPECT_EQ(itk::SMSMComputeGridConvexHull3D({}).dimension, -1);
  EXPECT_EQ(itk::SMSMComputeGridConvexHull3D({ { 3, 3, 3 }, { 3, 3, 3 } }).dimension, 0);
  EXPECT_EQ(itk::SMSMComputeGridConvexHull3D({ { 0, 0, 0 }, { 2, 4, 6 }, { 1, 2, 3 } }).dimension, 1);
  const auto flat = itk::SMSMComputeGridConvexHull3D({ { 0, 0, 5 }, { 9, 0, 5 }, { 0, 7, 5 }, { 4, 4, 5 } });
  EXPECT_EQ(flat.dimension, 2);
  EXPECT_TRUE(flat.planes.empty());
  EXPECT_TRUE(flat.triangles.empty());
  EXPECT_THROW(itk::SMSMComputeGridConvexHull3D({ { 0, 0, -1 } }), itk::ExceptionObject);
  EXPECT_THROW(itk::SMSMComputeGridConvexHull3D({ { 0, std::int64_t{ 1 } << 20, 0 } }), itk::ExceptionObject);
  // The largest coordinates allowed: exact all the same.
  const std::int64_t     top = (std::int64_t{ 1 } << 20) - 1;
  std::vector<GridPoint> far{
    { 0, 0, 0 }, { top, 0, 0 }, { 0, top, 0 }, { 0, 0, top }, { top, top, top }, { 1, 2, 3 }
  };
  const auto hull = itk::SMSMComputeGridConvexHull3D(far);
  ExpectValidHull(far, hull);
  EXPECT_EQ(std::set<Plane>(hull.planes.begin(), hull.planes.end()), BruteForcePlanes(far));
}

TEST(SMSMGridConvexHull, PlanesAreThoseOfBruteForceOnSmallSets)
{
  std::mt19937 random(7);
  for (int trial = 0; trial < 200; ++trial)
  {
    // Small extents give many coplanar, collinear and repeated points.
    const std::int64_t     extent = trial % 3 == 0 ? 3 : (trial % 3 == 1 ? 8 : 1000);
    std::vector<GridPoint> points = RandomPoints(random, 8 + static_cast<std::size_t>(trial % 30), extent);
    const auto             hull = itk::SMSMComputeGridConvexHull3D(points);
    const std::set<Plane>  reference = BruteForcePlanes(points);
    if (reference.empty())
    {
      EXPECT_LT(hull.dimension, 3);
      continue;
    }
    ExpectValidHull(points, hull);
    EXPECT_EQ(std::set<Plane>(hull.planes.begin(), hull.planes.end()), reference) << "trial " << trial;
  }
}

TEST(SMSMGridConvexHull, VoxelBallsAndRotatedSlabsAgreeWithTheTriangulationHull)
{
  // Voxel surfaces (the use in RegionMarkingFilter): a digital ball's boundary voxels, and a slab of a rotated
  // lattice; the planes equal those of SMSMComputeConvexHull3D (CGAL triangulation) up to scale.
  std::vector<std::vector<GridPoint>> sets(2);
  for (std::int64_t x = 0; x <= 40; ++x)
    for (std::int64_t y = 0; y <= 40; ++y)
      for (std::int64_t z = 0; z <= 40; ++z)
      {
        const std::int64_t r2 = (x - 20) * (x - 20) + (y - 20) * (y - 20) + (z - 20) * (z - 20);
        if (r2 <= 400 && r2 > 361)
          sets[0].push_back({ x + 5, y + 5, z + 5 });
        // A slab 3 x + 2 y - z in [0, 40] within the box: planes with non-axis normals.
        const std::int64_t s = 3 * x + 2 * y - z;
        if (s >= 0 && s <= 40 && (x + y + z) % 2 == 0)
          sets[1].push_back({ x, y, z });
      }
  for (const auto & points : sets)
  {
    const auto hull = itk::SMSMComputeGridConvexHull3D(points);
    ExpectValidHull(points, hull);
    std::vector<std::array<double, 3>> physical;
    for (const GridPoint & p : points)
      physical.push_back({ static_cast<double>(p[0]), static_cast<double>(p[1]), static_cast<double>(p[2]) });
    const itk::SMSMConvexHull3D triangulation = itk::SMSMComputeConvexHull3D(physical);
    ASSERT_EQ(hull.planes.size(), triangulation.planes.size());
    std::vector<std::array<double, 4>> unit;
    for (const Plane & p : hull.planes)
    {
      const double length = std::sqrt(static_cast<double>(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]));
      unit.push_back({ p[0] / length, p[1] / length, p[2] / length, p[3] / length });
    }
    std::sort(unit.begin(), unit.end());
    for (std::size_t i = 0; i < unit.size(); ++i)
      for (unsigned int k = 0; k < 4; ++k)
        EXPECT_NEAR(unit[i][k], triangulation.planes[i][k], 1e-9 * (k == 3 ? 100.0 : 1.0));
  }
}

namespace
{
__extension__ typedef __int128 Wide;

Wide
FloorOf(Wide numerator, Wide denominator) // denominator > 0
{
  Wide quotient = numerator / denominator;
  if (numerator % denominator != 0 && numerator < 0)
    --quotient;
  return quotient;
}

// Per line, the range of i inside every plane of the hull, clipped to the grid: each plane evaluated directly (no
// slices, no envelope), in 128-bit integers.
std::vector<std::array<std::uint32_t, 2>>
ReferenceIntervals(const itk::SMSMGridConvexHull3D & hull, const std::array<std::int64_t, 3> & size)
{
  std::vector<std::array<std::uint32_t, 2>> intervals(static_cast<std::size_t>(size[1] * size[2]), { { 1, 0 } });
  for (std::int64_t k = 0; k < size[2]; ++k)
    for (std::int64_t j = 0; j < size[1]; ++j)
    {
      Wide first = 0, last = size[0] - 1;
      for (const Plane & q : hull.planes)
      {
        const Wide e = static_cast<Wide>(q[3]) - static_cast<Wide>(q[1]) * j - static_cast<Wide>(q[2]) * k;
        if (q[0] > 0)
          last = std::min(last, FloorOf(e, q[0]));
        else if (q[0] < 0)
          first = std::max(first, -FloorOf(e, -q[0]));
        else if (e < 0)
          last = -1;
      }
      if (first <= last)
        intervals[static_cast<std::size_t>(j + size[1] * k)] = { static_cast<std::uint32_t>(first),
                                                                 static_cast<std::uint32_t>(last) };
    }
  return intervals;
}

std::uint64_t
VoxelsOf(const std::vector<std::array<std::uint32_t, 2>> & intervals)
{
  std::uint64_t voxels = 0;
  for (const auto & interval : intervals)
    if (interval[0] <= interval[1])
      voxels += interval[1] - interval[0] + 1;
  return voxels;
}
} // namespace

TEST(SMSMGridConvexHull, LineIntervalsOfAnOctahedronCountItsLatticePoints)
{
  // |x - 30| + |y - 25| + |z - 20| <= r holds (2r + 1)(2r^2 + 2r + 3) / 3 lattice points; the hull of its six
  // corners has eight planes with normals (+-1, +-1, +-1).
  for (const std::int64_t r : { 1, 2, 7, 19 })
  {
    const std::vector<GridPoint> corners{ { 30 - r, 25, 20 }, { 30 + r, 25, 20 }, { 30, 25 - r, 20 },
                                          { 30, 25 + r, 20 }, { 30, 25, 20 - r }, { 30, 25, 20 + r } };
    const auto                   hull = itk::SMSMComputeGridConvexHull3D(corners);
    ASSERT_EQ(hull.planes.size(), 8u);
    std::vector<std::array<std::uint32_t, 2>> intervals;
    itk::SMSMGridHullLineIntervals(hull, { 64, 50, 41 }, intervals);
    EXPECT_EQ(VoxelsOf(intervals), static_cast<std::uint64_t>((2 * r + 1) * (2 * r * r + 2 * r + 3) / 3)) << r;
    // The central line holds 2r + 1 voxels; a line of the slice k = 20 at |y - 25| = r only its corner.
    EXPECT_EQ(
      intervals[25 + 50 * 20],
      (std::array<std::uint32_t, 2>{ { 30 - static_cast<std::uint32_t>(r), 30 + static_cast<std::uint32_t>(r) } }));
    EXPECT_EQ(intervals[25 + r + 50 * 20], (std::array<std::uint32_t, 2>{ { 30, 30 } }));
  }
}

TEST(SMSMGridConvexHull, LineIntervalsAreThoseOfEveryPlaneOnRandomHulls)
{
  std::mt19937 random(11);
  int          solid = 0;
  for (int trial = 0; trial < 300; ++trial)
  {
    const std::int64_t     extent = trial % 3 == 0 ? 4 : (trial % 3 == 1 ? 12 : 60);
    std::vector<GridPoint> points = RandomPoints(random, 5 + static_cast<std::size_t>(trial % 40), extent);
    const auto             hull = itk::SMSMComputeGridConvexHull3D(points);
    if (hull.dimension < 3)
      continue;
    ++solid;
    ASSERT_EQ(hull.trianglePlanes.size(), hull.triangles.size());
    // Grids larger than the points, and (every fourth trial) smaller: the hull is clipped.
    std::uniform_int_distribution<std::int64_t> margin(0, 5);
    std::array<std::int64_t, 3>                 size{};
    for (auto & s : size)
      s = trial % 4 == 3 ? std::max<std::int64_t>(1, extent / 2) : extent + 1 + margin(random);
    const auto reference = ReferenceIntervals(hull, size);
    for (const bool envelope : { true, false })
    {
      std::vector<std::array<std::uint32_t, 2>> intervals;
      itk::SMSMGridHullLineIntervals(hull, size, intervals, envelope);
      EXPECT_EQ(intervals, reference) << "trial " << trial << " envelope " << envelope;
    }
    // The reference itself, voxel by voxel on the small grids: inside every plane exactly within the interval.
    if (extent <= 12)
      for (std::int64_t k = 0; k < size[2]; ++k)
        for (std::int64_t j = 0; j < size[1]; ++j)
          for (std::int64_t i = 0; i < size[0]; ++i)
          {
            bool inside = true;
            for (const Plane & q : hull.planes)
              inside = inside && q[0] * i + q[1] * j + q[2] * k <= q[3];
            const auto & interval = reference[static_cast<std::size_t>(j + size[1] * k)];
            ASSERT_EQ(inside, interval[0] <= i && i <= interval[1]) << trial << ": " << i << " " << j << " " << k;
          }
  }
  EXPECT_GT(solid, 250);
}

TEST(SMSMGridConvexHull, LineIntervalsWithLargeCoefficients)
{
  // Points spread over 2^19 along the lines and 4096 across: plane coefficients above 2^28, too large for the
  // envelope's 128-bit comparisons (bits(offset) + 3 bits(coefficient) + 2 > 126), so every line evaluates its
  // slice's planes; still exact.
  std::mt19937                                random(5);
  std::uniform_int_distribution<std::int64_t> i(0, (std::int64_t{ 1 } << 19) - 1), j(0, 4095), k(0, 5);
  std::vector<GridPoint>                      points;
  for (int n = 0; n < 40; ++n)
    points.push_back({ i(random), j(random), k(random) });
  const auto hull = itk::SMSMComputeGridConvexHull3D(points);
  ASSERT_EQ(hull.dimension, 3);
  std::int64_t largest = 0;
  for (const Plane & q : hull.planes)
    largest = std::max({ largest, std::abs(q[0]), std::abs(q[1]), std::abs(q[2]) });
  EXPECT_GT(largest, std::int64_t{ 1 } << 28);
  const std::array<std::int64_t, 3>         size{ std::int64_t{ 1 } << 19, 4096, 6 };
  const auto                                reference = ReferenceIntervals(hull, size);
  std::vector<std::array<std::uint32_t, 2>> intervals;
  itk::SMSMGridHullLineIntervals(hull, size, intervals);
  EXPECT_EQ(intervals, reference);
  EXPECT_GT(VoxelsOf(reference), 1000000u);
  // Every point is inside its line's interval.
  for (const GridPoint & p : points)
  {
    const auto & interval = intervals[static_cast<std::size_t>(p[1] + 4096 * p[2])];
    EXPECT_LE(interval[0], p[0]);
    EXPECT_GE(interval[1], p[0]);
  }
}

TEST(SMSMGridConvexHull, LineIntervalsRefuseFlatHullsAndBadSizes)
{
  std::vector<std::array<std::uint32_t, 2>> intervals;
  const auto flat = itk::SMSMComputeGridConvexHull3D({ { 0, 0, 5 }, { 9, 0, 5 }, { 0, 7, 5 }, { 4, 4, 5 } });
  EXPECT_THROW(itk::SMSMGridHullLineIntervals(flat, { 10, 10, 10 }, intervals), itk::ExceptionObject);
  const auto solid = itk::SMSMComputeGridConvexHull3D({ { 0, 0, 0 }, { 4, 0, 0 }, { 0, 4, 0 }, { 0, 0, 4 } });
  EXPECT_THROW(itk::SMSMGridHullLineIntervals(solid, { 10, 0, 10 }, intervals), itk::ExceptionObject);
  EXPECT_THROW(itk::SMSMGridHullLineIntervals(solid, { 10, 10, std::int64_t{ 1 } << 20 }, intervals),
               itk::ExceptionObject);
  // The tetrahedron x + y + z <= 4 in the first octant: 35 lattice points.
  itk::SMSMGridHullLineIntervals(solid, { 10, 10, 10 }, intervals);
  EXPECT_EQ(VoxelsOf(intervals), 35u);
}
