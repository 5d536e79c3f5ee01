/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMQuadricSimplification.h"
#include "detail/itkSMSMSurfaceMesh.h"

#include "itkMacro.h"

#include "gtest/gtest.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <stdexcept>

namespace
{
using Vec3 = std::array<double, 3>;
using Tri = std::array<std::uint32_t, 3>;
using Mesh = itk::SMSMTriangleMesh;

constexpr double pi = 3.14159265358979323846;

Vec3
Sub(const Vec3 & a, const Vec3 & b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}

Vec3
Cross(const Vec3 & a, const Vec3 & b)
{
  return { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
}

double
Dot(const Vec3 & a, const Vec3 & b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double
Norm(const Vec3 & a)
{
  return std::sqrt(Dot(a, a));
}

Vec3
Normal(const Mesh & m, const Tri & t)
{
  return Cross(Sub(m.points[t[1]], m.points[t[0]]), Sub(m.points[t[2]], m.points[t[0]]));
}

Vec3
Centroid(const Mesh & m, const Tri & t)
{
  Vec3 c{ { 0.0, 0.0, 0.0 } };
  for (std::uint32_t v : t)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      c[d] += m.points[v][d] / 3.0;
    }
  }
  return c;
}

/** Icosahedron subdivided `levels` times, projected on the sphere of radius r around c (outward). */
Mesh
IcoSphere(unsigned int levels, double r, const Vec3 & c)
{
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  Mesh         m;
  m.points = { { -1, t, 0 },  { 1, t, 0 },  { -1, -t, 0 }, { 1, -t, 0 }, { 0, -1, t },  { 0, 1, t },
               { 0, -1, -t }, { 0, 1, -t }, { t, 0, -1 },  { t, 0, 1 },  { -t, 0, -1 }, { -t, 0, 1 } };
  m.triangles = { { 0, 11, 5 },  { 0, 5, 1 },  { 0, 1, 7 },  { 0, 7, 10 }, { 0, 10, 11 }, { 1, 5, 9 }, { 5, 11, 4 },
                  { 11, 10, 2 }, { 10, 7, 6 }, { 7, 1, 8 },  { 3, 9, 4 },  { 3, 4, 2 },   { 3, 2, 6 }, { 3, 6, 8 },
                  { 3, 8, 9 },   { 4, 9, 5 },  { 2, 4, 11 }, { 6, 2, 10 }, { 8, 6, 7 },   { 9, 8, 1 } };
  for (unsigned int level = 0; level < levels; ++level)
  {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
    auto mid = [&m, &midpoints](std::uint32_t a, std::uint32_t b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      const auto it = midpoints.find(key);
      if (it != midpoints.end())
      {
        return it->second;
      }
      const Vec3 & p = m.points[a];
      const Vec3 & q = m.points[b];
      m.points.push_back({ 0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2]) });
      const auto index = static_cast<std::uint32_t>(m.points.size() - 1);
      midpoints[key] = index;
      return index;
    };
    std::vector<Tri> finer;
    for (const Tri & tri : m.triangles)
    {
      const std::uint32_t ab = mid(tri[0], tri[1]);
      const std::uint32_t bc = mid(tri[1], tri[2]);
      const std::uint32_t ca = mid(tri[2], tri[0]);
      finer.push_back({ tri[0], ab, ca });
      finer.push_back({ tri[1], bc, ab });
      finer.push_back({ tri[2], ca, bc });
      finer.push_back({ ab, bc, ca });
    }
    m.triangles = finer;
  }
  for (Vec3 & p : m.points)
  {
    const double n = Norm(p);
    p = { c[0] + r * p[0] / n, c[1] + r * p[1] / n, c[2] + r * p[2] / n };
  }
  return m;
}

/** Torus around the z axis through c: nu x nv quads, each split into two triangles (outward). */
Mesh
Torus(unsigned int nu, unsigned int nv, double R, double r, const Vec3 & c)
{
  Mesh m;
  for (unsigned int i = 0; i < nu; ++i)
  {
    const double u = 2.0 * pi * i / nu;
    for (unsigned int j = 0; j < nv; ++j)
    {
      const double v = 2.0 * pi * j / nv;
      m.points.push_back({ c[0] + (R + r * std::cos(v)) * std::cos(u),
                           c[1] + (R + r * std::cos(v)) * std::sin(u),
                           c[2] + r * std::sin(v) });
    }
  }
  auto id = [nu, nv](unsigned int i, unsigned int j) { return static_cast<std::uint32_t>((i % nu) * nv + j % nv); };
  for (unsigned int i = 0; i < nu; ++i)
  {
    for (unsigned int j = 0; j < nv; ++j)
    {
      m.triangles.push_back({ id(i, j), id(i + 1, j), id(i + 1, j + 1) });
      m.triangles.push_back({ id(i, j), id(i + 1, j + 1), id(i, j + 1) });
    }
  }
  return m;
}

/** The surface of the cube [-h, h]^3, every face an n x n grid of squares split into two triangles (outward);
 * optionally without the face z = +h (an open box). */
Mesh
Cube(unsigned int n, double h, bool open = false)
{
  Mesh                                         m;
  std::map<std::array<long, 3>, std::uint32_t> index;
  auto                                         point = [&](const std::array<long, 3> & g) {
    const auto it = index.find(g);
    if (it != index.end())
    {
      return it->second;
    }
    m.points.push_back({ h * (2.0 * g[0] / n - 1.0), h * (2.0 * g[1] / n - 1.0), h * (2.0 * g[2] / n - 1.0) });
    const auto i = static_cast<std::uint32_t>(m.points.size() - 1);
    index[g] = i;
    return i;
  };
  for (unsigned int axis = 0; axis < 3; ++axis)
  {
    for (int side = 0; side < 2; ++side)
    {
      if (open && axis == 2 && side == 1)
      {
        continue;
      }
      const unsigned int a1 = (axis + 1) % 3;
      const unsigned int a2 = (axis + 2) % 3;
      for (unsigned int i = 0; i < n; ++i)
      {
        for (unsigned int j = 0; j < n; ++j)
        {
          std::array<std::array<long, 3>, 4> q;
          const long                         corners[4][2] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };
          for (unsigned int k = 0; k < 4; ++k)
          {
            q[k][axis] = side * static_cast<long>(n);
            q[k][a1] = i + corners[k][0];
            q[k][a2] = j + corners[k][1];
          }
          // (a1, a2, axis) is right-handed: counter-clockwise in (a1, a2) faces +axis.
          std::array<std::uint32_t, 4> v{ point(q[0]), point(q[1]), point(q[2]), point(q[3]) };
          if (side == 1)
          {
            m.triangles.push_back({ v[0], v[1], v[2] });
            m.triangles.push_back({ v[0], v[2], v[3] });
          }
          else
          {
            m.triangles.push_back({ v[0], v[2], v[1] });
            m.triangles.push_back({ v[0], v[3], v[2] });
          }
        }
      }
    }
  }
  return m;
}

bool
Identical(const Mesh & a, const Mesh & b)
{
  return a.points.size() == b.points.size() && a.triangles == b.triangles &&
         (a.points.empty() || std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(Vec3)) == 0);
}

/** Closed, manifold, oriented, no degenerate triangle, no self-intersection, expected Euler characteristics. */
void
ExpectValidClosed(const Mesh & m, const std::vector<long> & euler)
{
  const itk::SMSMTriangleMeshCheck check = itk::SMSMCheckTriangleMesh(m, true);
  EXPECT_TRUE(check.closed);
  EXPECT_TRUE(check.manifold);
  EXPECT_TRUE(check.consistentlyOriented);
  EXPECT_EQ(check.degenerateTriangles, 0U);
  EXPECT_TRUE(check.selfIntersectionTested);
  EXPECT_FALSE(check.selfIntersecting);
  EXPECT_EQ(check.isolatedPoints, 0U);
  EXPECT_EQ(check.componentEulerCharacteristics, euler);
  EXPECT_GT(check.volume, 0.0);
}

} // namespace

TEST(SMSMQuadricSimplification, SphereReachesTargetAndStaysOnTheSphere)
{
  const Vec3   c{ { 1.0, -2.0, 3.0 } };
  const double R = 10.0;
  const Mesh   dense = IcoSphere(5, R, c); // 20480 triangles
  const Mesh   input = dense;
  for (std::size_t target : { std::size_t{ 2000 }, std::size_t{ 500 }, std::size_t{ 100 } })
  {
    itk::SMSMQuadricSimplificationReport report;
    const Mesh                           m = itk::SMSMSimplifyQuadric(dense, target, {}, &report);
    EXPECT_EQ(m.triangles.size(), target);
    EXPECT_TRUE(report.targetReached);
    EXPECT_EQ(report.collapses, (dense.triangles.size() - target) / 2);
    EXPECT_EQ(report.outputFaces, target);
    EXPECT_EQ(report.lockedVertices, 0U);
    EXPECT_EQ(m.points.size(), target / 2 + 2); // closed genus 0: V = F / 2 + 2
    ExpectValidClosed(m, { 2 });
    double maxRadialError = 0.0;
    double minOutward = 1.0;
    for (const Vec3 & p : m.points)
    {
      maxRadialError = std::max(maxRadialError, std::abs(Norm(Sub(p, c)) - R));
    }
    for (const Tri & t : m.triangles)
    {
      const Vec3 n = Normal(m, t);
      const Vec3 radial = Sub(Centroid(m, t), c);
      minOutward = std::min(minOutward, Dot(n, radial) / (Norm(n) * Norm(radial)));
    }
    const double edge = std::sqrt(4.0 * pi * R * R / (std::sqrt(3.0) / 4.0 * static_cast<double>(target)));
    std::cout << "sphere R " << R << " -> " << target << " faces (mean edge about " << edge << "): max |r - R| "
              << maxRadialError << " (" << maxRadialError / edge << " edge lengths), min cos("
              << "normal, radial) " << minOutward << ", collapses " << report.collapses << ", refused "
              << report.rejectedCollapses << ", fallback placements " << report.fallbackPlacements << std::endl;
    // Vertices stay within a small fraction of an edge length of the sphere (the optimal placements lie slightly
    // outside it, where the tangent planes meet); measured 0.011 to 0.05 edge lengths.
    EXPECT_LT(maxRadialError, 0.1 * edge);
    EXPECT_GT(minOutward, 0.5);
  }
  EXPECT_TRUE(Identical(dense, input)); // the input is not modified
}

TEST(SMSMQuadricSimplification, EllipsoidNormalsPointOutward)
{
  Mesh       m = IcoSphere(4, 1.0, { { 0.0, 0.0, 0.0 } });
  const Vec3 axes{ { 12.0, 7.0, 4.0 } };
  for (Vec3 & p : m.points)
  {
    p = { axes[0] * p[0], axes[1] * p[1], axes[2] * p[2] };
  }
  const Mesh s = itk::SMSMSimplifyQuadric(m, 300);
  EXPECT_EQ(s.triangles.size(), 300U);
  ExpectValidClosed(s, { 2 });
  double minOutward = 1.0;
  double maxLevel = 0.0;
  for (const Tri & t : s.triangles)
  {
    const Vec3 n = Normal(s, t);
    const Vec3 q = Centroid(s, t);
    // Gradient of the implicit function x^2/a^2 + y^2/b^2 + z^2/c^2.
    const Vec3 gradient{ { q[0] / (axes[0] * axes[0]), q[1] / (axes[1] * axes[1]), q[2] / (axes[2] * axes[2]) } };
    minOutward = std::min(minOutward, Dot(n, gradient) / (Norm(n) * Norm(gradient)));
  }
  for (const Vec3 & p : s.points)
  {
    const double level = std::sqrt(p[0] * p[0] / (axes[0] * axes[0]) + p[1] * p[1] / (axes[1] * axes[1]) +
                                   p[2] * p[2] / (axes[2] * axes[2]));
    maxLevel = std::max(maxLevel, std::abs(level - 1.0));
  }
  std::cout << "ellipsoid 12 x 7 x 4 -> 300 faces: min cos(normal, gradient) " << minOutward << ", max |level - 1| "
            << maxLevel << std::endl;
  EXPECT_GT(minOutward, 0.3);
  EXPECT_LT(maxLevel, 0.05);
}

TEST(SMSMQuadricSimplification, TorusKeepsGenusOne)
{
  const Vec3   c{ { -5.0, 4.0, 2.0 } };
  const double R = 10.0;
  const double r = 3.0;
  const Mesh   dense = Torus(160, 60, R, r, c); // 19200 triangles
  for (std::size_t target : { std::size_t{ 1200 }, std::size_t{ 400 } })
  {
    itk::SMSMQuadricSimplificationReport report;
    const Mesh                           m = itk::SMSMSimplifyQuadric(dense, target, {}, &report);
    EXPECT_EQ(m.triangles.size(), target);
    EXPECT_EQ(m.points.size(), target / 2); // genus 1: V = F / 2
    ExpectValidClosed(m, { 0 });
    double maxError = 0.0;
    double minOutward = 1.0;
    auto   tube = [&](const Vec3 & p) {
      const Vec3   q = Sub(p, c);
      const double rho = std::sqrt(q[0] * q[0] + q[1] * q[1]);
      // Direction from the nearest point of the core circle.
      return Vec3{ { q[0] - R * q[0] / rho, q[1] - R * q[1] / rho, q[2] } };
    };
    for (const Vec3 & p : m.points)
    {
      maxError = std::max(maxError, std::abs(Norm(tube(p)) - r));
    }
    std::size_t slivers = 0;
    for (const Tri & t : m.triangles)
    {
      const Vec3   n = Normal(m, t);
      const Vec3   out = tube(Centroid(m, t));
      const double cosine = Dot(n, out) / (Norm(n) * Norm(out));
      // Slivers along the flat top and bottom circles have no reliable normal direction: quality below 0.1.
      const double sumOfSquares = Dot(Sub(m.points[t[1]], m.points[t[0]]), Sub(m.points[t[1]], m.points[t[0]])) +
                                  Dot(Sub(m.points[t[2]], m.points[t[0]]), Sub(m.points[t[2]], m.points[t[0]])) +
                                  Dot(Sub(m.points[t[2]], m.points[t[1]]), Sub(m.points[t[2]], m.points[t[1]]));
      if (2.0 * std::sqrt(3.0) * Norm(n) / sumOfSquares < 0.1)
      {
        ++slivers;
        continue;
      }
      minOutward = std::min(minOutward, cosine);
    }
    std::cout << "torus R " << R << " r " << r << " -> " << target << " faces: max |distance to the tube - r| "
              << maxError << ", min cos(normal, tube normal) " << minOutward << " (without " << slivers
              << " slivers), refused " << report.rejectedCollapses << std::endl;
    EXPECT_LT(maxError, 0.1 * r);
    EXPECT_GT(minOutward, 0.3);
    EXPECT_LT(slivers, target / 50);
  }
}

namespace
{
// A sphere of radius 6 with pseudo-random radial noise of the given relative amplitude (no cost ties).
Mesh
NoisySphere(std::uint32_t state, double amplitude)
{
  Mesh dense = IcoSphere(4, 6.0, { { 0.0, 0.0, 0.0 } });
  for (Vec3 & p : dense.points)
  {
    state = state * 1664525U + 1013904223U;
    const double f = 1.0 + amplitude * (static_cast<double>(state >> 8) / 16777216.0 - 0.5);
    p = { f * p[0], f * p[1], f * p[2] };
  }
  return dense;
}
} // namespace

TEST(SMSMQuadricSimplification, Deterministic)
{
  // A sphere with pseudo-random radial noise (no cost ties): three runs, with and without a tick and a report.
  const Mesh                           dense = NoisySphere(12345, 0.01);
  const Mesh                           a = itk::SMSMSimplifyQuadric(dense, 600);
  const Mesh                           b = itk::SMSMSimplifyQuadric(dense, 600);
  itk::SMSMQuadricSimplificationReport report;
  std::size_t                          ticks = 0;
  const Mesh                           c = itk::SMSMSimplifyQuadric(
    dense, 600, [&ticks]() { ++ticks; }, &report);
  EXPECT_EQ(a.triangles.size(), 600U);
  EXPECT_TRUE(Identical(a, b));
  EXPECT_TRUE(Identical(a, c));
  EXPECT_EQ(ticks, report.collapses / 1024);
  ExpectValidClosed(a, { 2 });
}

// One run to several targets gives each target's mesh of a separate run, with plain and with bounded collapses.
TEST(SMSMQuadricSimplification, SeveralTargetsInOneRunAreTheSeparateRuns)
{
  const Mesh dense = NoisySphere(777, 0.02);
  for (const double bound : { 0.0, 0.05 })
  {
    itk::SMSMQuadricSimplificationParameters parameters;
    parameters.maximumError = bound;
    const std::vector<std::size_t> targets{ 4000, 2400, 1200, 600, 100 };
    const std::vector<Mesh>        meshes = itk::SMSMSimplifyQuadricToTargets(dense, parameters, targets);
    ASSERT_EQ(meshes.size(), targets.size());
    for (std::size_t k = 0; k < targets.size(); ++k)
    {
      parameters.targetFaces = targets[k];
      const Mesh separate = itk::SMSMSimplifyQuadric(dense, parameters);
      EXPECT_TRUE(Identical(meshes[k], separate)) << "target " << targets[k] << ", bound " << bound;
      EXPECT_LE(meshes[k].triangles.size(), std::max<std::size_t>(targets[k], meshes.back().triangles.size()));
      if (k > 0)
      {
        EXPECT_LE(meshes[k].triangles.size(), meshes[k - 1].triangles.size());
      }
    }
    if (bound > 0.0)
    {
      EXPECT_GT(meshes.back().triangles.size(), 100U) << "the bound stops the collapses before the last target";
    }
  }
  itk::SMSMQuadricSimplificationParameters parameters;
  EXPECT_THROW(itk::SMSMSimplifyQuadricToTargets(dense, parameters, { 600, 1200 }), itk::ExceptionObject);
}

TEST(SMSMQuadricSimplification, FlatFacesStayPlanar)
{
  const double                         h = 5.0;
  const Mesh                           dense = Cube(16, h); // 3072 triangles
  itk::SMSMQuadricSimplificationReport report;
  const Mesh                           m = itk::SMSMSimplifyQuadric(dense, 12, {}, &report);
  std::cout << "cube 16 x 16 per face: " << dense.triangles.size() << " -> " << m.triangles.size() << " faces, "
            << m.points.size() << " points, refused " << report.rejectedCollapses << std::endl;
  ExpectValidClosed(m, { 2 });
  EXPECT_LE(m.triangles.size(), 12U * 4U);
  // Every vertex on the cube's surface, every triangle in one face's plane (the quadrics are exact).
  double maxOff = 0.0;
  for (const Vec3 & p : m.points)
  {
    const double largest = std::max({ std::abs(p[0]), std::abs(p[1]), std::abs(p[2]) });
    maxOff = std::max(maxOff, std::abs(largest - h));
  }
  EXPECT_LT(maxOff, 1e-9);
  std::size_t nonPlanar = 0;
  for (const Tri & t : m.triangles)
  {
    bool inOnePlane = false;
    for (unsigned int axis = 0; axis < 3; ++axis)
    {
      for (double side : { -h, h })
      {
        bool all = true;
        for (std::uint32_t v : t)
        {
          all = all && std::abs(m.points[v][axis] - side) < 1e-9;
        }
        inOnePlane = inOnePlane || all;
      }
    }
    nonPlanar += inOnePlane ? 0 : 1;
  }
  EXPECT_EQ(nonPlanar, 0U);
  // The 8 corners are kept exactly.
  std::size_t corners = 0;
  for (const Vec3 & p : m.points)
  {
    corners += (std::abs(std::abs(p[0]) - h) < 1e-9 && std::abs(std::abs(p[1]) - h) < 1e-9 &&
                std::abs(std::abs(p[2]) - h) < 1e-9)
                 ? 1
                 : 0;
  }
  EXPECT_EQ(corners, 8U);
}

TEST(SMSMQuadricSimplification, OpenMeshKeepsItsBoundary)
{
  const double h = 2.0;
  const Mesh   dense = Cube(8, h, true); // a box without its top: 640 triangles, boundary at z = h
  itk::SMSMQuadricSimplificationReport report;
  const Mesh                           m = itk::SMSMSimplifyQuadric(dense, 40, {}, &report);
  const itk::SMSMTriangleMeshCheck     check = itk::SMSMCheckTriangleMesh(m, true);
  std::cout << "open box: " << dense.triangles.size() << " -> " << m.triangles.size() << " faces, locked vertices "
            << report.lockedVertices << std::endl;
  EXPECT_EQ(report.lockedVertices, 32U); // the boundary square, 8 edges per side
  EXPECT_EQ(check.boundaryEdges, 32U);
  EXPECT_TRUE(check.manifold);
  EXPECT_TRUE(check.consistentlyOriented);
  EXPECT_FALSE(check.selfIntersecting);
  EXPECT_EQ(check.degenerateTriangles, 0U);
  ASSERT_EQ(check.componentEulerCharacteristics.size(), 1U);
  EXPECT_EQ(check.componentEulerCharacteristics[0], 1);
  std::size_t onRim = 0;
  for (const Vec3 & p : m.points)
  {
    onRim += std::abs(p[2] - h) < 1e-12 ? 1 : 0;
  }
  EXPECT_EQ(onRim, 32U);
  EXPECT_LT(m.triangles.size(), dense.triangles.size() / 4);
}

TEST(SMSMQuadricSimplification, ClosedComponentsKeepFourVertices)
{
  // An octahedron and a sphere far apart: simplified to nothing, every component stops at a tetrahedron.
  Mesh m = IcoSphere(0, 1.0, { { 0.0, 0.0, 0.0 } });
  Mesh octahedron;
  octahedron.points = { { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 }, { 0, -1, 0 }, { 0, 0, 1 }, { 0, 0, -1 } };
  octahedron.triangles = { { 0, 2, 4 }, { 2, 1, 4 }, { 1, 3, 4 }, { 3, 0, 4 },
                           { 2, 0, 5 }, { 1, 2, 5 }, { 3, 1, 5 }, { 0, 3, 5 } };
  const auto offset = static_cast<std::uint32_t>(m.points.size());
  for (const Vec3 & p : octahedron.points)
  {
    m.points.push_back({ p[0] + 10.0, p[1], p[2] });
  }
  for (const Tri & t : octahedron.triangles)
  {
    m.triangles.push_back({ t[0] + offset, t[1] + offset, t[2] + offset });
  }
  itk::SMSMQuadricSimplificationReport report;
  const Mesh                           s = itk::SMSMSimplifyQuadric(m, 0, {}, &report);
  std::cout << "icosahedron + octahedron -> " << s.triangles.size() << " faces, " << s.points.size() << " points"
            << std::endl;
  EXPECT_FALSE(report.targetReached);
  EXPECT_EQ(s.triangles.size(), 8U);
  EXPECT_EQ(s.points.size(), 8U);
  ExpectValidClosed(s, { 2, 2 });
}

TEST(SMSMQuadricSimplification, AbortLeavesTheInputIntact)
{
  const Mesh  dense = IcoSphere(5, 4.0, { { 0.0, 0.0, 0.0 } });
  const Mesh  copy = dense;
  std::size_t calls = 0;
  auto        tick = [&calls]() {
    if (++calls == 3)
    {
      throw std::runtime_error("abort");
    }
  };
  EXPECT_THROW(itk::SMSMSimplifyQuadric(dense, 100, tick), std::runtime_error);
  EXPECT_EQ(calls, 3U); // ticks every 1024 collapses
  EXPECT_TRUE(Identical(dense, copy));
  calls = 0;
  const Mesh s = itk::SMSMSimplifyQuadric(dense, 100, [&calls]() { ++calls; });
  EXPECT_EQ(s.triangles.size(), 100U);
  EXPECT_EQ(calls, (dense.triangles.size() - 100) / 2 / 1024);
  // A target at or above the face count keeps the mesh.
  const Mesh same = itk::SMSMSimplifyQuadric(dense, dense.triangles.size());
  EXPECT_TRUE(Identical(same, dense));
}

TEST(SMSMQuadricSimplification, BadInputThrows)
{
  Mesh m = IcoSphere(1, 1.0, { { 0.0, 0.0, 0.0 } });
  Mesh outOfRange = m;
  outOfRange.triangles[3][1] = static_cast<std::uint32_t>(m.points.size());
  EXPECT_THROW(itk::SMSMSimplifyQuadric(outOfRange, 10), itk::ExceptionObject);
  Mesh repeated = m;
  repeated.triangles[3][1] = repeated.triangles[3][0];
  EXPECT_THROW(itk::SMSMSimplifyQuadric(repeated, 10), itk::ExceptionObject);
  Mesh notFinite = m;
  notFinite.points[2][0] = std::nan("");
  EXPECT_THROW(itk::SMSMSimplifyQuadric(notFinite, 10), itk::ExceptionObject);
  itk::SMSMQuadricSimplificationParameters parameters;
  parameters.targetFaces = 10;
  parameters.maximumNormalChange = 180.0;
  EXPECT_THROW(itk::SMSMSimplifyQuadric(m, parameters), itk::ExceptionObject);
  // An empty mesh stays empty.
  const Mesh empty = itk::SMSMSimplifyQuadric(Mesh(), 0);
  EXPECT_TRUE(empty.points.empty());
  EXPECT_TRUE(empty.triangles.empty());
}

TEST(SMSMQuadricSimplification, SmallerNormalChangeAndAreaWeights)
{
  const Mesh                               dense = Torus(120, 40, 10.0, 3.0, { { 0.0, 0.0, 0.0 } });
  itk::SMSMQuadricSimplificationParameters parameters;
  parameters.targetFaces = 300;
  parameters.maximumNormalChange = 30.0;
  const Mesh strict = itk::SMSMSimplifyQuadric(dense, parameters);
  ExpectValidClosed(strict, { 0 });
  parameters.maximumNormalChange = 90.0;
  parameters.areaWeightedQuadrics = true;
  const Mesh weighted = itk::SMSMSimplifyQuadric(dense, parameters);
  EXPECT_EQ(weighted.triangles.size(), 300U);
  ExpectValidClosed(weighted, { 0 });
  std::cout << "torus -> 300 faces with a 30 degree normal bound: " << strict.triangles.size() << " faces" << std::endl;
  EXPECT_GE(strict.triangles.size(), 300U);
  EXPECT_LT(strict.triangles.size(), dense.triangles.size() / 4);
}

TEST(SMSMQuadricSimplification, MinimumTriangleQuality)
{
  const Vec3                               c{ { 0.0, 0.0, 0.0 } };
  const double                             R = 10.0;
  const double                             r = 3.0;
  const Mesh                               dense = Torus(160, 60, R, r, c);
  itk::SMSMQuadricSimplificationParameters parameters;
  parameters.targetFaces = 600;
  parameters.minimumTriangleQuality = 0.2;
  const Mesh m = itk::SMSMSimplifyQuadric(dense, parameters);
  EXPECT_EQ(m.triangles.size(), 600U);
  ExpectValidClosed(m, { 0 });
  double worst = 1.0;
  double minOutward = 1.0;
  for (const Tri & t : m.triangles)
  {
    const Vec3 n = Normal(m, t);
    const Vec3 e1 = Sub(m.points[t[1]], m.points[t[0]]);
    const Vec3 e2 = Sub(m.points[t[2]], m.points[t[0]]);
    const Vec3 e3 = Sub(e2, e1);
    worst = std::min(worst, 2.0 * std::sqrt(3.0) * Norm(n) / (Dot(e1, e1) + Dot(e2, e2) + Dot(e3, e3)));
    const Vec3   q = Centroid(m, t);
    const double rho = std::sqrt(q[0] * q[0] + q[1] * q[1]);
    const Vec3   out{ { q[0] - R * q[0] / rho, q[1] - R * q[1] / rho, q[2] } };
    minOutward = std::min(minOutward, Dot(n, out) / (Norm(n) * Norm(out)));
  }
  std::cout << "torus -> 600 faces with quality >= 0.2: worst quality " << worst << ", min cos(normal, tube normal) "
            << minOutward << std::endl;
  EXPECT_GE(worst, 0.2);
  EXPECT_GT(minOutward, 0.3);
}

TEST(SMSMQuadricSimplification, NoisyInputKeepsItsTopology)
{
  // Heavy pseudo-random noise (20 % of the radius): the link condition alone guarantees the topology; every
  // collapse keeps the normals and refuses degenerate triangles.
  for (int shape = 0; shape < 2; ++shape)
  {
    Mesh dense = shape == 0 ? IcoSphere(4, 5.0, { { 0.0, 0.0, 0.0 } }) : Torus(80, 30, 8.0, 3.0, { { 0, 0, 0 } });
    std::uint32_t state = 777;
    for (Vec3 & p : dense.points)
    {
      state = state * 1664525U + 1013904223U;
      const double f = 1.0 + 0.2 * (static_cast<double>(state >> 8) / 16777216.0 - 0.5);
      p = { f * p[0], f * p[1], f * p[2] };
    }
    itk::SMSMQuadricSimplificationReport report;
    const Mesh                           m = itk::SMSMSimplifyQuadric(dense, 200, {}, &report);
    const itk::SMSMTriangleMeshCheck     check = itk::SMSMCheckTriangleMesh(m, false);
    std::cout << (shape == 0 ? "noisy sphere" : "noisy torus") << ": " << dense.triangles.size() << " -> "
              << m.triangles.size() << " faces, refused " << report.rejectedCollapses << std::endl;
    EXPECT_TRUE(check.closed);
    EXPECT_TRUE(check.manifold);
    EXPECT_TRUE(check.consistentlyOriented);
    EXPECT_EQ(check.degenerateTriangles, 0U);
    EXPECT_EQ(check.componentEulerCharacteristics, std::vector<long>{ shape == 0 ? 2L : 0L });
    EXPECT_LE(m.triangles.size(), dense.triangles.size() / 4);
  }
}

TEST(SMSMQuadricSimplification, NonManifoldAndMisorientedInputIsLockedThere)
{
  // Two spheres touching at one shared point (a non-manifold vertex), and one triangle of the first flipped.
  Mesh       m = IcoSphere(3, 2.0, { { 0.0, 0.0, 0.0 } });
  const Mesh second = IcoSphere(3, 2.0, { { 0.0, 0.0, 0.0 } });
  // The first icosahedron vertex (-1, t, 0) direction; mirror the second sphere so that it touches there.
  const Vec3 touch = m.points[0];
  const auto offset = static_cast<std::uint32_t>(m.points.size());
  for (const Vec3 & p : second.points)
  {
    m.points.push_back({ p[0] + 2.0 * touch[0], p[1] + 2.0 * touch[1], p[2] + 2.0 * touch[2] });
  }
  for (const Tri & t : second.triangles)
  {
    // Point 0 of the second sphere lands on 2 touch + touch; its antipode (point 3 of the icosahedron) on touch.
    Tri u{ { t[0] + offset, t[1] + offset, t[2] + offset } };
    for (std::uint32_t & v : u)
    {
      if (v == offset + 3)
      {
        v = 0; // the shared point
      }
    }
    m.triangles.push_back(u);
  }
  ASSERT_LT(Norm(Sub(m.points[offset + 3], touch)), 1e-12);
  std::swap(m.triangles[100][1], m.triangles[100][2]);
  const Tri                            flipped = m.triangles[100];
  itk::SMSMQuadricSimplificationReport report;
  const Mesh                           s = itk::SMSMSimplifyQuadric(m, 300, {}, &report);
  std::cout << "two touching spheres with a flipped triangle: " << m.triangles.size() << " -> " << s.triangles.size()
            << " faces, locked vertices " << report.lockedVertices << std::endl;
  EXPECT_EQ(report.lockedVertices, 4U); // the shared point and the flipped triangle's corners
  EXPECT_EQ(s.triangles.size(), 300U);
  // The locked points are kept exactly.
  for (std::uint32_t v : { flipped[0], flipped[1], flipped[2], std::uint32_t{ 0 } })
  {
    bool found = false;
    for (const Vec3 & p : s.points)
    {
      found = found || p == m.points[v];
    }
    EXPECT_TRUE(found);
  }
}

TEST(SMSMQuadricSimplification, ErrorBoundStopsWhereTheSurfaceWouldMove)
{
  const Vec3   c{ { 0.5, 1.0, -1.5 } };
  const double R = 10.0;
  const Mesh   sphere = IcoSphere(5, R, c); // 20480 triangles
  const Mesh   plain = itk::SMSMSimplifyQuadric(sphere, 100);
  std::size_t  previousFaces = sphere.triangles.size() + 1;
  for (double bound : { 0.002, 0.01, 0.05 })
  {
    itk::SMSMQuadricSimplificationParameters parameters;
    parameters.targetFaces = 100;
    parameters.maximumError = bound;
    itk::SMSMQuadricSimplificationReport report;
    const Mesh                           m = itk::SMSMSimplifyQuadric(sphere, parameters, {}, &report);
    double                               maxRadialError = 0.0;
    for (const Vec3 & p : m.points)
    {
      maxRadialError = std::max(maxRadialError, std::abs(Norm(Sub(p, c)) - R));
    }
    std::cout << "sphere, error bound " << bound << " mm: " << m.triangles.size() << " faces, max |r - R| "
              << maxRadialError << std::endl;
    EXPECT_FALSE(report.targetReached);
    EXPECT_GT(m.triangles.size(), 100U);
    EXPECT_LT(m.triangles.size(), previousFaces); // a looser bound simplifies further
    EXPECT_LE(maxRadialError, 2.0 * bound);
    ExpectValidClosed(m, { 2 });
    previousFaces = m.triangles.size();
  }
  // A bound that no collapse reaches changes nothing.
  itk::SMSMQuadricSimplificationParameters loose;
  loose.targetFaces = 100;
  loose.maximumError = 1e9;
  EXPECT_TRUE(Identical(itk::SMSMSimplifyQuadric(sphere, loose), plain));
  // Flat faces simplify at no error, so a tight bound still simplifies the faces of a cube.
  const Mesh                               cube = Cube(12, 1.0);
  itk::SMSMQuadricSimplificationParameters tight;
  tight.targetFaces = 12;
  tight.maximumError = 1e-6;
  const Mesh simplifiedCube = itk::SMSMSimplifyQuadric(cube, tight);
  EXPECT_LT(simplifiedCube.triangles.size(), cube.triangles.size() / 4);
  ExpectValidClosed(simplifiedCube, { 2 });
}

TEST(SMSMQuadricSimplification, KeptVerticesStayWhereTheyAre)
{
  const Vec3                c{ { 0.0, 0.0, 0.0 } };
  const double              R = 10.0;
  const Mesh                sphere = IcoSphere(4, R, c); // 5120 triangles
  std::vector<std::uint8_t> kept(sphere.points.size(), 0);
  std::size_t               keptCount = 0;
  for (std::size_t v = 0; v < sphere.points.size(); ++v)
  {
    if (sphere.points[v][2] > 0.6 * R)
    {
      kept[v] = 1;
      ++keptCount;
    }
  }
  ASSERT_GT(keptCount, 50U);
  itk::SMSMQuadricSimplificationParameters parameters;
  parameters.targetFaces = 200;
  parameters.keptVertices = kept;
  itk::SMSMQuadricSimplificationReport report;
  const Mesh                           m = itk::SMSMSimplifyQuadric(sphere, parameters, {}, &report);
  EXPECT_EQ(report.lockedVertices, keptCount);
  ExpectValidClosed(m, { 2 });
  // Every kept vertex is in the output, bit for bit.
  std::size_t found = 0;
  for (std::size_t v = 0; v < sphere.points.size(); ++v)
  {
    if (kept[v] && std::any_of(m.points.begin(), m.points.end(), [&](const Vec3 & p) {
          return std::memcmp(p.data(), sphere.points[v].data(), sizeof(Vec3)) == 0;
        }))
    {
      ++found;
    }
  }
  EXPECT_EQ(found, keptCount);
  // The free part is simplified to the target as far as the kept cap allows; no kept vertex: the plain result.
  EXPECT_LT(m.triangles.size(), sphere.triangles.size() / 2);
  parameters.keptVertices.assign(sphere.points.size(), 0);
  EXPECT_TRUE(Identical(itk::SMSMSimplifyQuadric(sphere, parameters), itk::SMSMSimplifyQuadric(sphere, 200)));
}
