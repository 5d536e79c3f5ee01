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
SMSMVoxelizeModel(const StableMassSpringModel & model, const SMSMVoxelGrid & grid, std::vector<unsigned char> & mask)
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
  SMSMVoxelizeSurface(vertices, triangles, grid, mask);
}

} // end namespace itk
