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
#include <functional>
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

/** Simplifies with a face budget and no other option. */
Mesh
Simplify(const Mesh & m, std::size_t targetFaces, const std::function<void()> & tick = std::function<void()>())
{
  itk::SMSMQuadricSimplificationParameters parameters;
  parameters.targetFaces = targetFaces;
  return itk::SMSMSimplifyQuadric(m, parameters, tick);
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
    const Mesh m = Simplify(dense, target);
    // A collapse removes two triangles of a closed mesh: the budget is met exactly for an even target.
    EXPECT_EQ(m.triangles.size(), target);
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
              << maxRadialError << " (" << maxRadialError / edge << " edge lengths), min cos(normal, radial) "
              << minOutward << std::endl;
    // The optimal placements lie slightly outside the sphere, where the tangent planes meet.
    EXPECT_LT(maxRadialError, 0.1 * edge);
    EXPECT_GT(minOutward, 0.5);
  }
  EXPECT_TRUE(Identical(dense, input)); // the input is not modified
}

TEST(SMSMQuadricSimplification, TorusKeepsGenusOne)
{
  const Vec3   c{ { -5.0, 4.0, 2.0 } };
  const double R = 10.0;
  const double r = 3.0;
  const Mesh   dense = Torus(160, 60, R, r, c); // 19200 triangles
  for (std::size_t target : { std::size_t{ 1200 }, std::size_t{ 400 } })
  {
    const Mesh m = Simplify(dense, target);
    EXPECT_EQ(m.triangles.size(), target);
    EXPECT_EQ(m.points.size(), target / 2); // genus 1: V = F / 2
    ExpectValidClosed(m, { 0 });
    double maxError = 0.0;
    for (const Vec3 & p : m.points)
    {
      const Vec3   q = Sub(p, c);
      const double rho = std::sqrt(q[0] * q[0] + q[1] * q[1]);
      maxError = std::max(maxError, std::abs(std::hypot(rho - R, q[2]) - r));
    }
    std::cout << "torus R " << R << " r " << r << " -> " << target << " faces: max |distance to the core - r| "
              << maxError << std::endl;
    EXPECT_LT(maxError, 0.1 * r);
  }
}

TEST(SMSMQuadricSimplification, NoisyInputKeepsItsTopology)
{
  // Pseudo-random radial noise of 20 % of the radius: the link condition keeps the topology.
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
    const Mesh                       m = Simplify(dense, 200);
    const itk::SMSMTriangleMeshCheck check = itk::SMSMCheckTriangleMesh(m, false);
    EXPECT_TRUE(check.closed);
    EXPECT_TRUE(check.manifold);
    EXPECT_TRUE(check.consistentlyOriented);
    EXPECT_EQ(check.componentEulerCharacteristics, std::vector<long>{ shape == 0 ? 2L : 0L });
    EXPECT_LE(m.triangles.size(), dense.triangles.size() / 4);
  }
}

TEST(SMSMQuadricSimplification, Deterministic)
{
  // A sphere with pseudo-random radial noise (no cost ties): three runs, with and without a tick.
  Mesh          dense = IcoSphere(4, 6.0, { { 0.0, 0.0, 0.0 } });
  std::uint32_t state = 12345;
  for (Vec3 & p : dense.points)
  {
    state = state * 1664525U + 1013904223U;
    const double f = 1.0 + 0.01 * (static_cast<double>(state >> 8) / 16777216.0 - 0.5);
    p = { f * p[0], f * p[1], f * p[2] };
  }
  const Mesh  a = Simplify(dense, 600);
  const Mesh  b = Simplify(dense, 600);
  std::size_t ticks = 0;
  const Mesh  c = Simplify(dense, 600, [&ticks]() { ++ticks; });
  EXPECT_EQ(a.triangles.size(), 600U);
  EXPECT_TRUE(Identical(a, b));
  EXPECT_TRUE(Identical(a, c));
  EXPECT_EQ(ticks, (dense.triangles.size() - 600) / 2 / 1024); // one tick every 1024 collapses
  ExpectValidClosed(a, { 2 });
}

TEST(SMSMQuadricSimplification, FlatFacesStayPlanar)
{
  const double h = 5.0;
  const Mesh   dense = Cube(16, h); // 3072 triangles
  const Mesh   m = Simplify(dense, 12);
  std::cout << "cube 16 x 16 per face: " << dense.triangles.size() << " -> " << m.triangles.size() << " faces"
            << std::endl;
  ExpectValidClosed(m, { 2 });
  EXPECT_LE(m.triangles.size(), 12U * 4U);
  // Every vertex on the cube's surface (the quadrics of flat faces are exact), the 8 corners kept.
  double      maxOff = 0.0;
  std::size_t corners = 0;
  for (const Vec3 & p : m.points)
  {
    const double largest = std::max({ std::abs(p[0]), std::abs(p[1]), std::abs(p[2]) });
    maxOff = std::max(maxOff, std::abs(largest - h));
    corners += (std::abs(std::abs(p[0]) - h) < 1e-9 && std::abs(std::abs(p[1]) - h) < 1e-9 &&
                std::abs(std::abs(p[2]) - h) < 1e-9)
                 ? 1
                 : 0;
  }
  EXPECT_LT(maxOff, 1e-9);
  EXPECT_EQ(corners, 8U);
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
  EXPECT_THROW(Simplify(dense, 100, tick), std::runtime_error);
  EXPECT_EQ(calls, 3U);
  EXPECT_TRUE(Identical(dense, copy));
  // A target at or above the face count keeps the mesh.
  EXPECT_TRUE(Identical(Simplify(dense, dense.triangles.size()), dense));
}

TEST(SMSMQuadricSimplification, BadInputThrows)
{
  const Mesh m = IcoSphere(1, 1.0, { { 0.0, 0.0, 0.0 } });
  Mesh       outOfRange = m;
  outOfRange.triangles[3][1] = static_cast<std::uint32_t>(m.points.size());
  EXPECT_THROW(Simplify(outOfRange, 10), itk::ExceptionObject);
  Mesh repeated = m;
  repeated.triangles[3][1] = repeated.triangles[3][0];
  EXPECT_THROW(Simplify(repeated, 10), itk::ExceptionObject);
  Mesh notFinite = m;
  notFinite.points[2][0] = std::nan("");
  EXPECT_THROW(Simplify(notFinite, 10), itk::ExceptionObject);
  Mesh misoriented = m;
  std::swap(misoriented.triangles[5][1], misoriented.triangles[5][2]);
  EXPECT_THROW(Simplify(misoriented, 10), itk::ExceptionObject);
  // An empty mesh stays empty.
  const Mesh empty = Simplify(Mesh(), 0);
  EXPECT_TRUE(empty.points.empty());
  EXPECT_TRUE(empty.triangles.empty());
}

TEST(SMSMQuadricSimplification, ErrorBoundStopsWhereTheSurfaceWouldMove)
{
  const Vec3   c{ { 0.5, 1.0, -1.5 } };
  const double R = 10.0;
  const Mesh   sphere = IcoSphere(5, R, c); // 20480 triangles
  const Mesh   plain = Simplify(sphere, 100);
  std::size_t  previousFaces = sphere.triangles.size() + 1;
  for (double bound : { 0.002, 0.01, 0.05 })
  {
    itk::SMSMQuadricSimplificationParameters parameters;
    parameters.targetFaces = 100;
    parameters.maximumError = bound;
    const Mesh m = itk::SMSMSimplifyQuadric(sphere, parameters);
    double     maxRadialError = 0.0;
    for (const Vec3 & p : m.points)
    {
      maxRadialError = std::max(maxRadialError, std::abs(Norm(Sub(p, c)) - R));
    }
    std::cout << "sphere, error bound " << bound << " mm: " << m.triangles.size() << " faces, max |r - R| "
              << maxRadialError << std::endl;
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
  const double              R = 10.0;
  const Mesh                sphere = IcoSphere(4, R, { { 0.0, 0.0, 0.0 } }); // 5120 triangles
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
  const Mesh m = itk::SMSMSimplifyQuadric(sphere, parameters);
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
  // The free part is simplified as far as the kept cap allows; no kept vertex: the plain result.
  EXPECT_LT(m.triangles.size(), sphere.triangles.size() / 2);
  parameters.keptVertices.assign(sphere.points.size(), 0);
  EXPECT_TRUE(Identical(itk::SMSMSimplifyQuadric(sphere, parameters), Simplify(sphere, 200)));
}
