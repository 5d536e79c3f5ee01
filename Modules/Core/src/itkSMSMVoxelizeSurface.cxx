/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMVoxelizeSurface.h"

#include "itkMacro.h"

#include <algorithm>
#include <cmath>

namespace itk
{

namespace
{
// Ray offsets in index units: small, irrational, different on the two axes.
constexpr double RayOffsetY = 1.4142135623730951e-5 * 0.7071;
constexpr double RayOffsetZ = 1.7320508075688772e-5 * 0.5773;

struct Crossing
{
  std::size_t row;
  double      x;
  bool
  operator<(const Crossing & other) const
  {
    return row < other.row || (row == other.row && x < other.x);
  }
};

/** Edge function of the directed edge a->b at p in the (y, z) plane, computed in a canonical order of
 * the two vertex indices so that both triangles sharing an edge see exactly opposite values. */
double
EdgeFunction(const SMSMVector3 & a, std::uint32_t ia, const SMSMVector3 & b, std::uint32_t ib, double py, double pz)
{
  if (ia > ib)
  {
    return -EdgeFunction(b, ib, a, ia, py, pz);
  }
  return (b[1] - a[1]) * (pz - a[2]) - (b[2] - a[2]) * (py - a[1]);
}
} // namespace

void
SMSMVoxelizeSurface(const std::vector<SMSMVector3> &                  vertices,
                    const std::vector<std::array<std::uint32_t, 3>> & triangles,
                    const SMSMVoxelGrid &                             grid,
                    std::vector<unsigned char> &                      mask)
{
  const std::size_t nx = grid.size[0];
  const std::size_t ny = grid.size[1];
  const std::size_t nz = grid.size[2];
  mask.assign(nx * ny * nz, 0);
  if (mask.empty() || triangles.empty())
  {
    return;
  }
  std::vector<SMSMVector3> q(vertices.size());
  const SMSMMatrix3 &      M = grid.physicalToIndex;
  for (std::size_t i = 0; i < vertices.size(); ++i)
  {
    const double d[3] = { vertices[i][0] - grid.origin[0],
                          vertices[i][1] - grid.origin[1],
                          vertices[i][2] - grid.origin[2] };
    for (unsigned int a = 0; a < 3; ++a)
    {
      q[i][a] = M[3 * a] * d[0] + M[3 * a + 1] * d[1] + M[3 * a + 2] * d[2];
    }
    if (!std::isfinite(q[i][0]) || !std::isfinite(q[i][1]) || !std::isfinite(q[i][2]))
    {
      itkGenericExceptionMacro("Cannot voxelise the surface: vertex " << i << " has a non-finite position.");
    }
  }
  std::vector<Crossing> crossings;
  for (const auto & t : triangles)
  {
    if (t[0] >= q.size() || t[1] >= q.size() || t[2] >= q.size())
    {
      itkGenericExceptionMacro("Cannot voxelise the surface: a triangle references vertex "
                               << std::max({ t[0], t[1], t[2] }) << " but there are " << q.size() << " vertices.");
    }
    const SMSMVector3 & a = q[t[0]];
    const SMSMVector3 & b = q[t[1]];
    const SMSMVector3 & c = q[t[2]];
    const double        ymin = std::min({ a[1], b[1], c[1] }) - RayOffsetY;
    const double        ymax = std::max({ a[1], b[1], c[1] }) - RayOffsetY;
    const double        zmin = std::min({ a[2], b[2], c[2] }) - RayOffsetZ;
    const double        zmax = std::max({ a[2], b[2], c[2] }) - RayOffsetZ;
    const long          j0 = std::max(0L, static_cast<long>(std::ceil(ymin)));
    const long          j1 = std::min(static_cast<long>(ny) - 1, static_cast<long>(std::floor(ymax)));
    const long          k0 = std::max(0L, static_cast<long>(std::ceil(zmin)));
    const long          k1 = std::min(static_cast<long>(nz) - 1, static_cast<long>(std::floor(zmax)));
    for (long k = k0; k <= k1; ++k)
    {
      const double pz = k + RayOffsetZ;
      for (long j = j0; j <= j1; ++j)
      {
        const double py = j + RayOffsetY;
        const double ea = EdgeFunction(b, t[1], c, t[2], py, pz);
        const double eb = EdgeFunction(c, t[2], a, t[0], py, pz);
        const double ec = EdgeFunction(a, t[0], b, t[1], py, pz);
        const bool   inside = (ea > 0.0 && eb > 0.0 && ec > 0.0) || (ea < 0.0 && eb < 0.0 && ec < 0.0);
        if (!inside)
        {
          continue;
        }
        const double sum = ea + eb + ec;
        const double x = (ea * a[0] + eb * b[0] + ec * c[0]) / sum;
        crossings.push_back(Crossing{ static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(k), x });
      }
    }
  }
  std::sort(crossings.begin(), crossings.end());
  std::size_t i = 0;
  while (i < crossings.size())
  {
    std::size_t end = i;
    while (end < crossings.size() && crossings[end].row == crossings[i].row)
    {
      ++end;
    }
    unsigned char * row = mask.data() + crossings[i].row * nx;
    for (std::size_t p = i; p + 1 < end; p += 2)
    {
      const double x0 = crossings[p].x;
      const double x1 = crossings[p + 1].x;
      const long   first = std::max(0L, static_cast<long>(std::ceil(x0)));
      const long   last = std::min(static_cast<long>(nx) - 1, static_cast<long>(std::floor(x1)));
      for (long x = first; x <= last; ++x)
      {
        row[x] = 1;
      }
    }
    i = end;
  }
}

void
SMSMRefineSurface(std::vector<SMSMVector3> &                  vertices,
                  std::vector<std::array<std::uint32_t, 3>> & triangles,
                  unsigned int                                levels)
{
  if (levels == 0 || triangles.empty())
  {
    return;
  }
  for (const auto & t : triangles)
  {
    if (std::max({ t[0], t[1], t[2] }) >= vertices.size())
    {
      itkGenericExceptionMacro("Cannot refine the surface: a triangle references vertex "
                               << std::max({ t[0], t[1], t[2] }) << " but there are " << vertices.size()
                               << " vertices.");
    }
  }
  auto sub = [](const SMSMVector3 & a, const SMSMVector3 & b) -> SMSMVector3 {
    return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
  };
  auto dot = [](const SMSMVector3 & a, const SMSMVector3 & b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  auto unit = [&dot](SMSMVector3 v) -> SMSMVector3 {
    const double n = std::sqrt(dot(v, v));
    return n > 0.0 ? SMSMVector3{ v[0] / n, v[1] / n, v[2] / n } : SMSMVector3{ 0, 0, 0 };
  };
  // Area-weighted vertex normals of the input triangles.
  std::vector<SMSMVector3> normals(vertices.size(), SMSMVector3{ 0, 0, 0 });
  for (const auto & t : triangles)
  {
    const SMSMVector3 u = sub(vertices[t[1]], vertices[t[0]]);
    const SMSMVector3 v = sub(vertices[t[2]], vertices[t[0]]);
    const SMSMVector3 c{ u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0] };
    for (const std::uint32_t k : t)
    {
      for (unsigned int a = 0; a < 3; ++a)
      {
        normals[k][a] += c[a];
      }
    }
  }
  for (SMSMVector3 & n : normals)
  {
    n = unit(n);
  }
  for (unsigned int level = 0; level < levels; ++level)
  {
    // Edges in a canonical (sorted) order so that the new vertices are numbered deterministically.
    std::vector<std::array<std::uint32_t, 3>> edges; // (low, high, triangle * 3 + side)
    edges.reserve(3 * triangles.size());
    for (std::size_t f = 0; f < triangles.size(); ++f)
    {
      for (unsigned int side = 0; side < 3; ++side)
      {
        const std::uint32_t a = triangles[f][side];
        const std::uint32_t b = triangles[f][(side + 1) % 3];
        edges.push_back({ std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(3 * f + side) });
      }
    }
    std::sort(edges.begin(), edges.end());
    std::vector<std::uint32_t> midpoint(3 * triangles.size(), 0);
    for (std::size_t e = 0; e < edges.size();)
    {
      const std::uint32_t a = edges[e][0];
      const std::uint32_t b = edges[e][1];
      const SMSMVector3 & pa = vertices[a];
      const SMSMVector3 & pb = vertices[b];
      const SMSMVector3 & na = normals[a];
      const SMSMVector3 & nb = normals[b];
      const SMSMVector3   d = sub(pb, pa);
      const double        da = dot(d, na);
      const double        db = dot(d, nb);
      SMSMVector3         offset{ (db * nb[0] - da * na[0]) / 8.0,
                          (db * nb[1] - da * na[1]) / 8.0,
                          (db * nb[2] - da * na[2]) / 8.0 };
      const double        length = std::sqrt(dot(offset, offset));
      const double        cap = 0.25 * std::sqrt(dot(d, d));
      if (length > cap)
      {
        for (double & o : offset)
        {
          o *= cap / length;
        }
      }
      const auto index = static_cast<std::uint32_t>(vertices.size());
      vertices.push_back(
        { 0.5 * (pa[0] + pb[0]) + offset[0], 0.5 * (pa[1] + pb[1]) + offset[1], 0.5 * (pa[2] + pb[2]) + offset[2] });
      normals.push_back(unit({ na[0] + nb[0], na[1] + nb[1], na[2] + nb[2] }));
      for (; e < edges.size() && edges[e][0] == a && edges[e][1] == b; ++e)
      {
        midpoint[edges[e][2]] = index;
      }
    }
    std::vector<std::array<std::uint32_t, 3>> refined;
    refined.reserve(4 * triangles.size());
    for (std::size_t f = 0; f < triangles.size(); ++f)
    {
      const auto &        t = triangles[f];
      const std::uint32_t m01 = midpoint[3 * f];
      const std::uint32_t m12 = midpoint[3 * f + 1];
      const std::uint32_t m20 = midpoint[3 * f + 2];
      refined.push_back({ t[0], m01, m20 });
      refined.push_back({ m01, t[1], m12 });
      refined.push_back({ m20, m12, t[2] });
      refined.push_back({ m01, m12, m20 });
    }
    triangles.swap(refined);
  }
}

void
SMSMVoxelizeModel(const StableMassSpringModel & model,
                  const SMSMVoxelGrid &         grid,
                  std::vector<unsigned char> &  mask,
                  unsigned int                  refinementLevels)
{
  if (model.GetNumberOfFaces() == 0)
  {
    itkGenericExceptionMacro("Cannot make a segmentation: the model has no faces. A segmentation is the volume "
                             "inside the model's surface, so the model needs a surface sensor group with faces.");
  }
  std::vector<SMSMVector3> vertices(model.GetNumberOfMasses());
  for (std::size_t i = 0; i < vertices.size(); ++i)
  {
    const auto & p = model.GetMasses()[i].position;
    vertices[i] = { p[0], p[1], p[2] };
  }
  std::vector<std::array<std::uint32_t, 3>> triangles;
  triangles.reserve(model.GetNumberOfFaces());
  for (const auto & f : model.GetFaces())
  {
    triangles.push_back({ f.a, f.b, f.c });
  }
  SMSMRefineSurface(vertices, triangles, refinementLevels);
  SMSMVoxelizeSurface(vertices, triangles, grid, mask);
}

} // end namespace itk
