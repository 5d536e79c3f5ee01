/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/

// Surface meshing of a binary mask: dense marching-cubes surface (VTK), windowed-sinc smoothing (VTK),
// quadric-error-metric edge collapse (SMSMSimplifyQuadric, Garland-Heckbert plane quadrics), longest-edge
// bisection, and the checks of the result (CGAL self-intersection test).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/Euler_operations.h>

#include <vtkCellArray.h>
#include <vtkCellArrayIterator.h>
#include <vtkDiscreteFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowedSincPolyDataFilter.h>

#include "itkConnectedComponentImageFilter.h"
#include "itkPointsLocator.h"
#include "detail/itkSMSMUnionFind.h"
#include "itkSMSMQuadricSimplification.h"
#include "detail/itkSMSMSurfaceMesh.h"
#include "detail/itkSMSMVectorMath.h"

#include "itkMacro.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>
#include <queue>
#include <sstream>
#include <utility>

namespace itk
{

namespace
{
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = Kernel::Point_3;
using CgalMesh = CGAL::Surface_mesh<CgalPoint>;
using namespace SMSMVectorMath;
using Tri = std::array<std::uint32_t, 3>;
using DenseLocator = PointsLocator<VectorContainer<IdentifierType, Point<double, 3>>>;

/** Faces of a target edge length L: kFaceFactor * area / (sqrt(3)/4 L^2). Simplified (non-equilateral)
 * triangles are smaller than equilateral ones of the same mean edge length; 1.3 gives a mean edge length close
 * to (about 0.9 times) L on smooth shapes (measured on spheres and tori in the tests). */
constexpr double kFaceFactor = 1.15;
// Rounds of keeping the dense surface around the bounded simplification's self-intersections before it counts as
// failed.
constexpr unsigned int kSelfIntersectionRepairRounds = 3;
// The error bound of the simplification tried when the plain ones intersect themselves, in meshed voxels (the cube
// root of the meshed voxel's volume).
constexpr double kErrorBoundInVoxels = 0.25;
/** The mask is downsampled by floor(L / (kVoxelsPerTargetEdge * spacing)) per axis: the dense surface keeps at
 * least 2.5 (coarse) voxels per target edge, enough for the quadric simplification to place vertices well, while a
 * coarse target on a large volume does not pay for a full-resolution surface. */
constexpr double kVoxelsPerTargetEdge = 2.5;
/** Marching-cubes staircase surfaces overestimate the area by about 1.5 (mean of |nx|+|ny|+|nz|). */
constexpr double kStaircaseAreaFactor = 1.5;


/** A grid to mesh: 0/1 voxels with a zero border, and the affine map from its index to physical space. */
struct MeshGrid
{
  std::vector<std::uint8_t>   voxels;
  std::array<std::size_t, 3>  size{ { 0, 0, 0 } };
  std::array<double, 9>       matrix{};
  std::array<double, 3>       offset{};
  std::array<unsigned int, 3> factors{ { 1, 1, 1 } };
};

/** Crops and downsamples (block fraction >= 0.5) a mask; the result has a one-voxel zero border. */
MeshGrid
MakeGrid(const std::vector<std::uint8_t> &   crop,
         const std::array<std::size_t, 3> &  cropSize,
         const std::array<std::size_t, 3> &  cropStart,
         const std::array<unsigned int, 3> & factors,
         const std::array<double, 9> &       matrix,
         const std::array<double, 3> &       origin)
{
  MeshGrid grid;
  grid.factors = factors;
  std::array<std::size_t, 3> coarse{};
  for (unsigned int d = 0; d < 3; ++d)
  {
    coarse[d] = (cropSize[d] + factors[d] - 1) / factors[d];
    grid.size[d] = coarse[d] + 2;
  }
  const std::size_t gx = grid.size[0];
  const std::size_t gxy = grid.size[0] * grid.size[1];
  grid.voxels.assign(gxy * grid.size[2], 0);
  const std::size_t cx = cropSize[0];
  const std::size_t cxy = cropSize[0] * cropSize[1];
  if (factors[0] == 1 && factors[1] == 1 && factors[2] == 1)
  {
    for (std::size_t z = 0; z < cropSize[2]; ++z)
    {
      for (std::size_t y = 0; y < cropSize[1]; ++y)
      {
        std::copy_n(&crop[z * cxy + y * cx], cx, &grid.voxels[(z + 1) * gxy + (y + 1) * gx + 1]);
      }
    }
  }
  else
  {
    // Count foreground voxels per block, then threshold at half the block volume.
    std::vector<std::uint32_t> counts(coarse[0] * coarse[1] * coarse[2], 0);
    for (std::size_t z = 0; z < cropSize[2]; ++z)
    {
      const std::size_t bz = z / factors[2];
      for (std::size_t y = 0; y < cropSize[1]; ++y)
      {
        const std::size_t    by = y / factors[1];
        const std::uint8_t * row = &crop[z * cxy + y * cx];
        std::uint32_t *      countRow = &counts[(bz * coarse[1] + by) * coarse[0]];
        for (std::size_t bx = 0, x = 0; bx < coarse[0]; ++bx)
        {
          const std::size_t xEnd = std::min(cx, x + factors[0]);
          std::uint32_t     c = 0;
          for (; x < xEnd; ++x)
          {
            c += row[x];
          }
          countRow[bx] += c;
        }
      }
    }
    const std::uint32_t blockVolume = factors[0] * factors[1] * factors[2];
    for (std::size_t bz = 0; bz < coarse[2]; ++bz)
    {
      for (std::size_t by = 0; by < coarse[1]; ++by)
      {
        for (std::size_t bx = 0; bx < coarse[0]; ++bx)
        {
          const std::uint32_t c = counts[(bz * coarse[1] + by) * coarse[0] + bx];
          grid.voxels[(bz + 1) * gxy + (by + 1) * gx + bx + 1] = (2 * c >= blockVolume) ? 1 : 0;
        }
      }
    }
  }
  // Grid index q maps to mask index cropStart + f (q - 1) + (f - 1) / 2 (the block centre).
  for (unsigned int r = 0; r < 3; ++r)
  {
    grid.offset[r] = origin[r];
    for (unsigned int c = 0; c < 3; ++c)
    {
      const double f = factors[c];
      grid.matrix[3 * r + c] = matrix[3 * r + c] * f;
      grid.offset[r] += matrix[3 * r + c] * (static_cast<double>(cropStart[c]) + 0.5 * (f - 1.0) - f);
    }
  }
  return grid;
}

double
Determinant(const std::array<double, 9> & m)
{
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
}

/** Marching cubes (discrete flying edges) in index space, optional smoothing, then the map to physical space.
 * The triangles are oriented so that the total signed volume is positive (outward normals). */
SMSMTriangleMesh
ComputeDenseSurface(const MeshGrid & grid, unsigned int smoothingIterations, double passBand)
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(static_cast<int>(grid.size[0]), static_cast<int>(grid.size[1]), static_cast<int>(grid.size[2]));
  image->SetSpacing(1.0, 1.0, 1.0);
  image->SetOrigin(0.0, 0.0, 0.0);
  vtkNew<vtkUnsignedCharArray> scalars;
  scalars->SetName("mask");
  // VTK only reads the array; save = 1: VTK does not free it.
  scalars->SetArray(const_cast<std::uint8_t *>(grid.voxels.data()), static_cast<vtkIdType>(grid.voxels.size()), 1);
  image->GetPointData()->SetScalars(scalars);

  vtkNew<vtkDiscreteFlyingEdges3D> contour;
  contour->SetInputData(image);
  contour->SetNumberOfContours(1);
  contour->SetValue(0, 1.0);
  contour->ComputeNormalsOff();
  contour->ComputeGradientsOff();
  contour->ComputeScalarsOff();
  contour->Update();
  vtkPolyData * poly = contour->GetOutput();

  vtkNew<vtkWindowedSincPolyDataFilter> smoother;
  if (smoothingIterations > 0 && poly->GetNumberOfPolys() > 0)
  {
    smoother->SetInputData(poly);
    smoother->SetNumberOfIterations(static_cast<int>(smoothingIterations));
    smoother->SetPassBand(passBand);
    smoother->NormalizeCoordinatesOn();
    smoother->BoundarySmoothingOff();
    smoother->FeatureEdgeSmoothingOff();
    smoother->NonManifoldSmoothingOff();
    smoother->Update();
    poly = smoother->GetOutput();
  }

  SMSMTriangleMesh mesh;
  const vtkIdType  numberOfPoints = poly->GetNumberOfPoints();
  if (numberOfPoints >= static_cast<vtkIdType>(std::numeric_limits<std::uint32_t>::max()))
  {
    itkGenericExceptionMacro("The dense surface has " << numberOfPoints
                                                      << " points, too many to simplify; use a coarser mask.");
  }
  mesh.points.resize(static_cast<std::size_t>(numberOfPoints));
  for (vtkIdType i = 0; i < numberOfPoints; ++i)
  {
    double p[3];
    poly->GetPoint(i, p);
    mesh.points[static_cast<std::size_t>(i)] = { p[0], p[1], p[2] };
  }
  vtkCellArray * polys = poly->GetPolys();
  mesh.triangles.reserve(static_cast<std::size_t>(polys->GetNumberOfCells()));
  auto iterator = vtk::TakeSmartPointer(polys->NewIterator());
  for (iterator->GoToFirstCell(); !iterator->IsDoneWithTraversal(); iterator->GoToNextCell())
  {
    vtkIdType         n = 0;
    const vtkIdType * ids = nullptr;
    iterator->GetCurrentCell(n, ids);
    for (vtkIdType k = 1; k + 1 < n; ++k)
    {
      mesh.triangles.push_back({ static_cast<std::uint32_t>(ids[0]),
                                 static_cast<std::uint32_t>(ids[k]),
                                 static_cast<std::uint32_t>(ids[k + 1]) });
    }
  }
  // Orientation in index space: outward when the enclosed volume is positive.
  double volume = 0.0;
  for (const Tri & t : mesh.triangles)
  {
    volume += Dot(mesh.points[t[0]], Cross(mesh.points[t[1]], mesh.points[t[2]]));
  }
  const bool flip = (volume < 0.0) != (Determinant(grid.matrix) < 0.0);
  if (flip)
  {
    for (Tri & t : mesh.triangles)
    {
      std::swap(t[1], t[2]);
    }
  }
  for (Vec3 & p : mesh.points)
  {
    const Vec3 q = p;
    for (unsigned int r = 0; r < 3; ++r)
    {
      p[r] = grid.offset[r] + grid.matrix[3 * r] * q[0] + grid.matrix[3 * r + 1] * q[1] + grid.matrix[3 * r + 2] * q[2];
    }
  }
  return mesh;
}

bool
ToCgal(const SMSMTriangleMesh & in, CgalMesh & out)
{
  out.clear();
  out.reserve(static_cast<CgalMesh::size_type>(in.points.size()),
              static_cast<CgalMesh::size_type>(3 * in.triangles.size() / 2),
              static_cast<CgalMesh::size_type>(in.triangles.size()));
  std::vector<CgalMesh::Vertex_index> vertices;
  vertices.reserve(in.points.size());
  for (const Vec3 & p : in.points)
  {
    vertices.push_back(out.add_vertex(CgalPoint(p[0], p[1], p[2])));
  }
  for (const Tri & t : in.triangles)
  {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
    {
      return false;
    }
    if (out.add_face(vertices[t[0]], vertices[t[1]], vertices[t[2]]) == CgalMesh::null_face())
    {
      return false;
    }
  }
  return true;
}

SMSMTriangleMesh
FromCgal(CgalMesh & mesh)
{
  mesh.collect_garbage();
  SMSMTriangleMesh out;
  out.points.reserve(mesh.number_of_vertices());
  for (CgalMesh::Vertex_index v : mesh.vertices())
  {
    const CgalPoint & p = mesh.point(v);
    out.points.push_back({ p.x(), p.y(), p.z() });
  }
  out.triangles.reserve(mesh.number_of_faces());
  for (CgalMesh::Face_index f : mesh.faces())
  {
    Tri                      t{};
    unsigned int             k = 0;
    CgalMesh::Halfedge_index h = mesh.halfedge(f);
    do
    {
      if (k < 3)
      {
        t[k] = static_cast<std::uint32_t>(mesh.target(h).idx());
      }
      ++k;
      h = mesh.next(h);
    } while (h != mesh.halfedge(f));
    if (k == 3)
    {
      out.triangles.push_back(t);
    }
  }
  return out;
}

/** Marks the vertices of the dense surface that lie within `radius` of a triangle that takes part in a
 * self-intersection of the simplified surface (within radius of the triangle's circumscribing ball about its
 * centroid). The next simplification keeps them, so the two sides of a thin wall stay as far apart as the dense
 * surface has them there, while the rest of the surface is simplified as before. Returns how many vertices were
 * newly marked. */
std::size_t
KeepAroundSelfIntersections(const SMSMTriangleMesh &    simplified,
                            const DenseLocator &        denseLocator,
                            double                      radius,
                            std::vector<std::uint8_t> & kept)
{
  CgalMesh mesh;
  if (!ToCgal(simplified, mesh))
  {
    return 0;
  }
  std::vector<std::pair<CgalMesh::Face_index, CgalMesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(mesh, std::back_inserter(pairs));
  std::vector<std::uint32_t> faces;
  faces.reserve(2 * pairs.size());
  for (const auto & pair : pairs)
  {
    faces.push_back(static_cast<std::uint32_t>(pair.first.idx()));
    faces.push_back(static_cast<std::uint32_t>(pair.second.idx()));
  }
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  std::size_t                           marked = 0;
  DenseLocator::NeighborsIdentifierType neighbours;
  for (std::uint32_t f : faces)
  {
    const Tri & t = simplified.triangles[f];
    Vec3        centre{ { 0.0, 0.0, 0.0 } };
    for (std::uint32_t v : t)
    {
      for (unsigned int a = 0; a < 3; ++a)
      {
        centre[a] += simplified.points[v][a] / 3.0;
      }
    }
    double extent = 0.0;
    for (std::uint32_t v : t)
    {
      extent = std::max(extent, Norm(Sub(simplified.points[v], centre)));
    }
    DenseLocator::PointType query;
    for (unsigned int a = 0; a < 3; ++a)
    {
      query[a] = centre[a];
    }
    neighbours.clear();
    denseLocator.FindPointsWithinRadius(query, extent + radius, neighbours);
    for (const auto id : neighbours)
    {
      if (!kept[id])
      {
        kept[id] = 1;
        ++marked;
      }
    }
  }
  return marked;
}

/** Conforming longest-edge bisection: the globally longest edge is split at its midpoint and both incident
 * triangles are bisected, until no edge is longer than maxLength. The split edge is the longest edge of both
 * of its triangles, so triangle shapes do not degrade; the geometry of the surface is unchanged. */
std::size_t
SplitLongEdges(CgalMesh & mesh, double maxLength)
{
  struct Entry
  {
    double        squaredLength;
    std::uint32_t edge;
    bool
    operator<(const Entry & other) const
    {
      // Longest first; ties by the smaller edge index (deterministic).
      return squaredLength < other.squaredLength || (squaredLength == other.squaredLength && edge > other.edge);
    }
  };
  const double squaredMax = maxLength * maxLength;
  auto         squaredLength = [&mesh](CgalMesh::Halfedge_index h) {
    return CGAL::to_double(CGAL::squared_distance(mesh.point(mesh.source(h)), mesh.point(mesh.target(h))));
  };
  std::priority_queue<Entry> queue;
  for (CgalMesh::Edge_index e : mesh.edges())
  {
    const double s = squaredLength(mesh.halfedge(e));
    if (s > squaredMax)
    {
      queue.push({ s, static_cast<std::uint32_t>(e.idx()) });
    }
  }
  std::size_t splits = 0;
  while (!queue.empty())
  {
    const Entry top = queue.top();
    queue.pop();
    const CgalMesh::Halfedge_index h = mesh.halfedge(CgalMesh::Edge_index(top.edge));
    const double                   s = squaredLength(h);
    if (s != top.squaredLength || !(s > squaredMax))
    {
      continue; // stale entry: the edge was split since
    }
    const CgalPoint                mid = CGAL::midpoint(mesh.point(mesh.source(h)), mesh.point(mesh.target(h)));
    const CgalMesh::Halfedge_index hnew = CGAL::Euler::split_edge(h, mesh);
    const CgalMesh::Vertex_index   vnew = mesh.target(hnew);
    mesh.point(vnew) = mid;
    if (!mesh.is_border(hnew))
    {
      CGAL::Euler::split_face(hnew, mesh.next(mesh.next(hnew)), mesh);
    }
    const CgalMesh::Halfedge_index hopp = mesh.opposite(hnew);
    if (!mesh.is_border(hopp))
    {
      CGAL::Euler::split_face(mesh.prev(hopp), mesh.next(hopp), mesh);
    }
    ++splits;
    for (CgalMesh::Halfedge_index around : CGAL::halfedges_around_target(vnew, mesh))
    {
      const double sa = squaredLength(around);
      if (sa > squaredMax)
      {
        queue.push({ sa, static_cast<std::uint32_t>(mesh.edge(around).idx()) });
      }
    }
  }
  return splits;
}

/** Topology signature of a surface: per component (Euler characteristic, sign of the volume), sorted. */
std::vector<std::pair<long, int>>
Signature(const SMSMTriangleMeshCheck & check)
{
  std::vector<std::pair<long, int>> result;
  for (std::size_t c = 0; c < check.components; ++c)
  {
    result.emplace_back(check.componentEulerCharacteristics[c], check.componentVolumes[c] > 0.0 ? 1 : -1);
  }
  std::sort(result.begin(), result.end());
  return result;
}

std::string
Describe(const SMSMTriangleMeshCheck & check)
{
  std::ostringstream os;
  os << (check.closed ? "closed" : "open") << ", " << (check.manifold ? "manifold" : "non-manifold") << ", "
     << (check.consistentlyOriented ? "oriented" : "not oriented") << ", " << check.degenerateTriangles
     << " degenerate triangles, " << (check.selfIntersecting ? "self-intersecting" : "no self-intersections") << ", "
     << check.components << " components, Euler characteristics";
  for (long e : check.componentEulerCharacteristics)
  {
    os << ' ' << e;
  }
  return os.str();
}

/** Refuses a mask, geometry or parameters that cannot be meshed. */
void
CheckSurfaceMeshInput(const std::uint8_t *               mask,
                      const std::array<std::size_t, 3> & size,
                      const std::array<double, 9> &      indexToPhysical,
                      const std::array<double, 3> &      origin,
                      const SMSMSurfaceMeshParameters &  parameters)
{
  if (mask == nullptr || size[0] == 0 || size[1] == 0 || size[2] == 0)
  {
    itkGenericExceptionMacro("Surface meshing: the mask is empty (size " << size[0] << " x " << size[1] << " x "
                                                                         << size[2] << ").");
  }
  for (double v : indexToPhysical)
  {
    if (!std::isfinite(v))
    {
      itkGenericExceptionMacro("Surface meshing: the index-to-physical matrix is not finite.");
    }
  }
  if (!(std::abs(Determinant(indexToPhysical)) > 0.0) || !std::isfinite(origin[0]) || !std::isfinite(origin[1]) ||
      !std::isfinite(origin[2]))
  {
    itkGenericExceptionMacro("Surface meshing: the image geometry is degenerate (singular direction/spacing matrix or "
                             "non-finite origin).");
  }
  if (parameters.targetNumberOfFaces == 0 &&
      (!(parameters.targetEdgeLength > 0.0) || !std::isfinite(parameters.targetEdgeLength)))
  {
    itkGenericExceptionMacro("Surface meshing: the target edge length is "
                             << parameters.targetEdgeLength
                             << " mm; it must be positive and finite (or set a target number of faces).");
  }
  if (!(parameters.maximumEdgeLength >= 0.0) || !std::isfinite(parameters.maximumEdgeLength))
  {
    itkGenericExceptionMacro("Surface meshing: the maximum edge length is "
                             << parameters.maximumEdgeLength
                             << " mm; it must be finite and not negative (0 chooses it automatically).");
  }
  if (!(parameters.smoothingPassBand > 0.0) || !(parameters.smoothingPassBand <= 2.0))
  {
    itkGenericExceptionMacro("Surface meshing: the smoothing pass band is " << parameters.smoothingPassBand
                                                                            << "; it must be in (0, 2].");
  }
}

/** The bounding box of the mask's foreground, as 0/1 voxels. */
struct CroppedMask
{
  std::vector<std::uint8_t>  voxels;
  std::array<std::size_t, 3> start; // on the grid of indexToPhysical and origin
  std::array<std::size_t, 3> size;
};

/** Crops the mask to its foreground's bounding box; throws when it has no foreground voxel. */
CroppedMask
CropToForeground(const std::uint8_t *               mask,
                 const std::array<std::size_t, 3> & size,
                 const std::array<std::size_t, 3> & maskStart)
{
  const std::size_t          nx = size[0];
  const std::size_t          nxy = size[0] * size[1];
  std::array<std::size_t, 3> lo{ { size[0], size[1], size[2] } };
  std::array<std::size_t, 3> hi{ { 0, 0, 0 } };
  std::size_t                foreground = 0;
  auto                       nonzero = [](std::uint8_t v) { return v != 0; };
  for (std::size_t z = 0; z < size[2]; ++z)
  {
    for (std::size_t y = 0; y < size[1]; ++y)
    {
      const std::uint8_t * row = mask + z * nxy + y * nx;
      const std::uint8_t * firstSet = std::find_if(row, row + nx, nonzero);
      if (firstSet == row + nx)
      {
        continue;
      }
      const std::size_t last =
        nx - 1 -
        static_cast<std::size_t>(
          std::find_if(std::make_reverse_iterator(row + nx), std::make_reverse_iterator(row), nonzero) -
          std::make_reverse_iterator(row + nx));
      ++foreground;
      lo = { std::min(lo[0], static_cast<std::size_t>(firstSet - row)), std::min(lo[1], y), std::min(lo[2], z) };
      hi = { std::max(hi[0], last), std::max(hi[1], y), std::max(hi[2], z) };
    }
  }
  if (foreground == 0)
  {
    itkGenericExceptionMacro("Surface meshing: the mask has no foreground voxel; there is no surface to mesh.");
  }
  const std::array<std::size_t, 3> cropSize{ { hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1 } };
  std::vector<std::uint8_t>        crop(cropSize[0] * cropSize[1] * cropSize[2]);
  for (std::size_t z = 0; z < cropSize[2]; ++z)
  {
    for (std::size_t y = 0; y < cropSize[1]; ++y)
    {
      const std::uint8_t * row = mask + (z + lo[2]) * nxy + (y + lo[1]) * nx + lo[0];
      std::uint8_t *       out = &crop[(z * cropSize[1] + y) * cropSize[0]];
      for (std::size_t x = 0; x < cropSize[0]; ++x)
      {
        out[x] = row[x] ? 1 : 0;
      }
    }
  }
  // The crop's position on the grid of indexToPhysical and origin.
  for (unsigned int d = 0; d < 3; ++d)
  {
    lo[d] += maskStart[d];
  }
  return { std::move(crop), lo, cropSize };
}

/** The surface area of the cropped mask estimated from its voxel faces (the staircase area over
 * kStaircaseAreaFactor); columns are the physical steps of the three index axes. */
double
EstimateSurfaceArea(const std::vector<std::uint8_t> &  crop,
                    const std::array<std::size_t, 3> & cropSize,
                    const std::array<Vec3, 3> &        columns)
{
  std::array<std::size_t, 3> faceCounts{ { 0, 0, 0 } };
  const std::size_t          cx = cropSize[0];
  const std::size_t          cxy = cropSize[0] * cropSize[1];
  for (std::size_t z = 0; z < cropSize[2]; ++z)
  {
    for (std::size_t y = 0; y < cropSize[1]; ++y)
    {
      for (std::size_t x = 0; x < cx; ++x)
      {
        const std::size_t i = z * cxy + y * cx + x;
        if (!crop[i])
        {
          continue;
        }
        faceCounts[0] += (x == 0 || !crop[i - 1]) + (x + 1 == cx || !crop[i + 1]);
        faceCounts[1] += (y == 0 || !crop[i - cx]) + (y + 1 == cropSize[1] || !crop[i + cx]);
        faceCounts[2] += (z == 0 || !crop[i - cxy]) + (z + 1 == cropSize[2] || !crop[i + cxy]);
      }
    }
  }
  return (faceCounts[0] * Norm(Cross(columns[1], columns[2])) + faceCounts[1] * Norm(Cross(columns[0], columns[2])) +
          faceCounts[2] * Norm(Cross(columns[0], columns[1]))) /
         kStaircaseAreaFactor;
}

/** Unit vertex normals: the sum of the (area-weighted) normals of the triangles at each vertex, normalised. */
std::vector<Vec3>
VertexNormals(const SMSMTriangleMesh & mesh)
{
  std::vector<Vec3> normals;
  normals.assign(mesh.points.size(), Vec3{ { 0.0, 0.0, 0.0 } });
  for (const Tri & t : mesh.triangles)
  {
    const Vec3 n = Cross(Sub(mesh.points[t[1]], mesh.points[t[0]]), Sub(mesh.points[t[2]], mesh.points[t[0]]));
    for (std::uint32_t v : t)
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        normals[v][d] += n[d];
      }
    }
  }
  for (Vec3 & n : normals)
  {
    const double length = Norm(n);
    if (length > 0.0)
    {
      n = { n[0] / length, n[1] / length, n[2] / length };
    }
  }
  return normals;
}

/** The target face count, the target edge and the maximum edge of the simplified surface, from the dense surface's
 * area and the parameters (a face count, or an edge length), into the result. */
void
SetSurfaceTargets(const SMSMSurfaceMeshParameters & parameters, double denseArea, SMSMSurfaceMeshResult & result)
{
  const double sqrt3over4 = std::sqrt(3.0) / 4.0;
  std::size_t  targetFaces = 0;
  if (parameters.targetNumberOfFaces > 0)
  {
    targetFaces = parameters.targetNumberOfFaces;
    result.targetEdgeLength = std::sqrt(kFaceFactor * denseArea / (sqrt3over4 * targetFaces));
  }
  else
  {
    result.targetEdgeLength = parameters.targetEdgeLength;
    const double faces =
      kFaceFactor * denseArea / (sqrt3over4 * parameters.targetEdgeLength * parameters.targetEdgeLength);
    targetFaces = static_cast<std::size_t>(std::min(std::round(faces), 1e15));
  }
  result.targetFaces = std::max<std::size_t>(targetFaces, 4);
  // Automatic maximum edge: 1.5 times the target edge; 2 times for a face-count target, so the splitting does
  // not add many faces to the count asked for.
  result.maximumEdgeLength = parameters.maximumEdgeLength > 0.0
                               ? parameters.maximumEdgeLength
                               : (parameters.targetNumberOfFaces > 0 ? 2.0 : 1.5) * result.targetEdgeLength;
}

/** One attempt of the mesher: the simplified, split and checked surface. */
struct Attempt
{
  SMSMTriangleMesh      mesh;
  SMSMTriangleMeshCheck check;
  std::size_t           decimatedFaces{ 0 };
  std::size_t           keptVertices{ 0 };
  double                errorBound{ 0.0 };
  bool                  valid{ false };
};

/** The plain simplifications of a dense surface to the multiples of a target face count that are below its face
 * count, made in one run the first time one is asked for (each is the mesh a separate run to its target gives). */
class PlainSimplifications
{
public:
  PlainSimplifications(const SMSMTriangleMesh & dense, const std::vector<double> & multipliers, std::size_t targetFaces)
      : m_Dense(dense)
  {
    for (const double m : multipliers)
    {
      const double target = m * static_cast<double>(targetFaces);
      if (m > 0.0 && target < static_cast<double>(dense.triangles.size()))
      {
        m_Targets.push_back(static_cast<std::size_t>(target));
      }
    }
  }

  /** The mesh simplified to `target` faces, or nullptr when it is not one of the targets; `made` runs after the
   * one simplification run. */
  const SMSMTriangleMesh *
  Get(std::size_t target, const std::function<void()> & tick, const std::function<void()> & made)
  {
    const auto found = std::find(m_Targets.begin(), m_Targets.end(), target);
    if (found == m_Targets.end())
    {
      return nullptr;
    }
    if (m_Meshes.empty())
    {
      m_Meshes = SMSMSimplifyQuadricToTargets(m_Dense, SMSMQuadricSimplificationParameters(), m_Targets, tick);
      made();
    }
    return &m_Meshes[static_cast<std::size_t>(found - m_Targets.begin())];
  }

private:
  const SMSMTriangleMesh &      m_Dense;
  std::vector<std::size_t>      m_Targets;
  std::vector<SMSMTriangleMesh> m_Meshes;
};

} // namespace

void
SMSMMaskTopology(const std::uint8_t *               mask,
                 const std::array<std::size_t, 3> & size,
                 std::size_t &                      components,
                 long &                             eulerCharacteristic)
{
  const std::size_t nx = size[0];
  const std::size_t ny = size[1];
  const std::size_t nz = size[2];
  // Voxels - face adjacencies + 2x2 squares - 2x2x2 cubes, each counted at its lowest voxel (voxels outside the
  // mask are background).
  const auto at = [&](std::size_t x, std::size_t y, std::size_t z) -> long {
    return x < nx && y < ny && z < nz && mask[x + nx * (y + ny * z)] != 0;
  };
  long v = 0;
  long e = 0;
  long f = 0;
  long c = 0;
  for (std::size_t z = 0; z < nz; ++z)
  {
    for (std::size_t y = 0; y < ny; ++y)
    {
      for (std::size_t x = 0; x < nx; ++x)
      {
        if (!at(x, y, z))
        {
          continue;
        }
        const long a1 = at(x + 1, y, z), b = at(x, y + 1, z), b1 = at(x + 1, y + 1, z);
        const long c0 = at(x, y, z + 1), c1 = at(x + 1, y, z + 1), d = at(x, y + 1, z + 1),
                   d1 = at(x + 1, y + 1, z + 1);
        v += 1;
        e += a1 + b + c0;
        f += (a1 & b & b1) + (a1 & c0 & c1) + (b & c0 & d);
        c += a1 & b & b1 & c0 & c1 & d & d1;
      }
    }
  }
  eulerCharacteristic = v - e + f - c;

  // Face-connected components.
  using MaskImageType = Image<std::uint8_t, 3>;
  auto image = MaskImageType::New();
  image->SetRegions(MaskImageType::SizeType{ { nx, ny, nz } });
  image->GetPixelContainer()->SetImportPointer(const_cast<std::uint8_t *>(mask), nx * ny * nz, false);
  auto labels = ConnectedComponentImageFilter<MaskImageType, Image<std::uint32_t, 3>>::New();
  labels->SetInput(image);
  labels->SetFullyConnected(false);
  labels->Update();
  components = labels->GetObjectCount();
}

SMSMTriangleMeshCheck
SMSMCheckTriangleMesh(const SMSMTriangleMesh & mesh, bool testSelfIntersections)
{
  SMSMTriangleMeshCheck check = SMSMCheckTriangleMeshTopology(mesh);
  if (testSelfIntersections)
  {
    CgalMesh cgalMesh;
    if (check.manifold && check.degenerateTriangles == 0 && ToCgal(mesh, cgalMesh))
    {
      check.selfIntersecting = CGAL::Polygon_mesh_processing::does_self_intersect(cgalMesh);
      check.selfIntersectionTested = true;
    }
  }
  return check;
}

SMSMSurfaceMeshResult
SMSMComputeSurfaceMesh(const std::uint8_t *                mask,
                       const std::array<std::size_t, 3> &  size,
                       const std::array<double, 9> &       indexToPhysical,
                       const std::array<double, 3> &       origin,
                       const SMSMSurfaceMeshParameters &   parameters,
                       const std::function<void(double)> & progress)
{
  return SMSMComputeSurfaceMesh(mask, size, { { 0, 0, 0 } }, indexToPhysical, origin, parameters, progress);
}

SMSMSurfaceMeshResult
SMSMComputeSurfaceMesh(const std::uint8_t *                mask,
                       const std::array<std::size_t, 3> &  size,
                       const std::array<std::size_t, 3> &  maskStart,
                       const std::array<double, 9> &       indexToPhysical,
                       const std::array<double, 3> &       origin,
                       const SMSMSurfaceMeshParameters &   parameters,
                       const std::function<void(double)> & progress)
{
  double     lastReported = 0.0;
  const auto report = [&progress, &lastReported](double value) {
    lastReported = value;
    if (progress)
    {
      progress(value);
    }
  };
  // Called inside long steps: repeats the last progress value, so an abort request is seen there too.
  const std::function<void()> tick = [&progress, &lastReported]() {
    if (progress)
    {
      progress(lastReported);
    }
  };
  CheckSurfaceMeshInput(mask, size, indexToPhysical, origin, parameters);

  SMSMSurfaceMeshResult result;
  std::ostringstream    notes;
  std::ostringstream    timings;
  auto                  lastTime = std::chrono::steady_clock::now();
  auto                  lap = [&timings, &lastTime](const char * step) {
    const auto now = std::chrono::steady_clock::now();
    timings << step << ' ' << std::chrono::duration<double>(now - lastTime).count() << " s, ";
    lastTime = now;
  };

  // 1. Bounding box of the foreground and the cropped mask.
  CroppedMask                        cropped = CropToForeground(mask, size, maskStart);
  const std::vector<std::uint8_t> &  crop = cropped.voxels;
  const std::array<std::size_t, 3> & cropSize = cropped.size;
  std::array<std::size_t, 3> &       lo = cropped.start;
  lap("crop");
  report(0.05);

  // 2. Resolution: estimate the surface area from the voxel faces to find the effective target edge length.
  std::array<Vec3, 3> columns;
  for (unsigned int c = 0; c < 3; ++c)
  {
    columns[c] = { indexToPhysical[c], indexToPhysical[3 + c], indexToPhysical[6 + c] };
  }
  const double estimatedArea = EstimateSurfaceArea(crop, cropSize, columns);
  const double sqrt3over4 = std::sqrt(3.0) / 4.0;
  const double estimatedEdge =
    parameters.targetNumberOfFaces > 0
      ? std::sqrt(kFaceFactor * estimatedArea / (sqrt3over4 * static_cast<double>(parameters.targetNumberOfFaces)))
      : parameters.targetEdgeLength;
  std::array<unsigned int, 3> factors{ { 1, 1, 1 } };
  if (parameters.allowDownsampling)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      const double voxels = estimatedEdge / Norm(columns[d]);
      const double f = std::floor(voxels / kVoxelsPerTargetEdge);
      // Keep at least a few voxels across the object along every axis.
      const double across = std::max(1.0, std::floor(static_cast<double>(cropSize[d]) / 4.0));
      factors[d] = static_cast<unsigned int>(std::max(1.0, std::min({ f, across, 64.0 })));
    }
  }

  // 3. Downsampled grid whose (6,26) topology equals the full-resolution mask's; else a finer one.
  bool maskTopologyKnown = false;
  if (factors[0] > 1 || factors[1] > 1 || factors[2] > 1)
  {
    SMSMMaskTopology(crop.data(), cropSize, result.maskComponents, result.maskEulerCharacteristic);
    maskTopologyKnown = true;
    lap("mask topology");
    report(0.1);
  }
  MeshGrid grid;
  while (true)
  {
    grid = MakeGrid(crop, cropSize, lo, factors, indexToPhysical, origin);
    if (factors[0] == 1 && factors[1] == 1 && factors[2] == 1)
    {
      break;
    }
    std::size_t components = 0;
    long        euler = 0;
    SMSMMaskTopology(grid.voxels.data(), grid.size, components, euler);
    if (components == result.maskComponents && euler == result.maskEulerCharacteristic)
    {
      break;
    }
    tick();
    notes << "downsampling by " << factors[0] << "x" << factors[1] << "x" << factors[2]
          << " changed the topology (components " << components << ", Euler " << euler << "); ";
    for (unsigned int & f : factors)
    {
      f = std::max(1U, f / 2);
    }
  }
  result.downsamplingFactors = grid.factors;
  const double meshedVoxel = std::cbrt(Norm(columns[0]) * grid.factors[0] * Norm(columns[1]) * grid.factors[1] *
                                       Norm(columns[2]) * grid.factors[2]);
  lap("downsampling");
  report(0.15);

  // 4. Dense surface, simplification, splitting, checks; fall back to less simplification, then no smoothing.
  std::vector<unsigned int> smoothings{ parameters.smoothingIterations };
  if (parameters.smoothingIterations > 0)
  {
    smoothings.push_back(0);
  }
  const double multipliers[] = { 1.0, 1.5, 2.0, 3.0, 4.0, 8.0, 0.0 };
  for (unsigned int smoothing : smoothings)
  {
    const SMSMTriangleMesh dense = ComputeDenseSurface(grid, smoothing, parameters.smoothingPassBand);
    lap("dense surface");
    const SMSMTriangleMeshCheck denseCheck = SMSMCheckTriangleMesh(dense, false);
    lap("dense check");
    report(0.35);
    if (!(denseCheck.closed && denseCheck.manifold && denseCheck.consistentlyOriented) || denseCheck.components == 0)
    {
      notes << "the dense surface (smoothing " << smoothing << ") is not a closed oriented manifold ("
            << Describe(denseCheck) << "); ";
      continue;
    }
    // The components of the dense surface are the 6-connected components of the meshed mask; its Euler
    // characteristic follows the marching-cubes case table, which resolves ambiguous configurations differently
    // from the (6,26) count, so only the components are compared here.
    if (maskTopologyKnown && denseCheck.components != result.maskComponents)
    {
      notes << "the dense surface has " << denseCheck.components << " components, the full-resolution mask "
            << result.maskComponents << "; ";
    }
    const auto denseSignature = Signature(denseCheck);
    result.denseFaces = dense.triangles.size();
    result.denseArea = denseCheck.area;
    result.smoothingIterations = smoothing;
    SetSurfaceTargets(parameters, denseCheck.area, result);
    const std::size_t targetFaces = result.targetFaces;

    // One attempt: simplify a copy of the dense surface to `target` faces (none when decimate is false), split
    // long edges, check. Returns whether the result passed every check.
    PlainSimplifications plain(
      dense, std::vector<double>(std::rbegin(multipliers), std::rend(multipliers)), targetFaces);
    DenseLocator::Pointer denseLocator;
    auto                  attempt = [&](std::size_t target, bool decimate, bool bounded) {
      Attempt a;
      ++result.attempts;
      // The simplification returns a new mesh (an abort thrown by tick leaves the dense surface intact). The
      // self-intersection test runs on the simplified surface: the splitting below bisects triangles at edge
      // midpoints into a conforming triangulation of the same point set, whose many coplanar neighbours would only
      // make the exact test slower. A bounded simplification (the two sides of a wall thinner than the edges, a
      // sharp rim: the plain ones intersected themselves) has an error bound of a quarter of the meshed voxel,
      // which keeps the detail where the surface bends or folds; where it still intersects itself, the dense
      // surface is kept around the intersections and the simplification run again.
      SMSMTriangleMesh         simplified;
      const SMSMTriangleMesh * source = &dense;
      SMSMTriangleMeshCheck    beforeSplitting;
      if (decimate)
      {
        SMSMQuadricSimplificationParameters simplification;
        simplification.targetFaces = target;
        if (bounded)
        {
          simplification.maximumError = kErrorBoundInVoxels * meshedVoxel;
          a.errorBound = simplification.maximumError;
        }
        for (unsigned int round = 0;; ++round)
        {
          const SMSMTriangleMesh * plainMesh =
            bounded ? nullptr : plain.Get(target, tick, [&] { lap("simplification"); });
          if (plainMesh != nullptr)
          {
            simplified = *plainMesh;
          }
          else
          {
            simplified = SMSMSimplifyQuadric(dense, simplification, tick);
            lap("simplification");
          }
          beforeSplitting = SMSMCheckTriangleMesh(simplified, true);
          lap("self-intersection test");
          if (!bounded || !beforeSplitting.selfIntersecting || round == kSelfIntersectionRepairRounds)
          {
            break;
          }
          tick();
          if (!denseLocator)
          {
            auto points = VectorContainer<IdentifierType, Point<double, 3>>::New();
            points->Reserve(dense.points.size());
            for (std::size_t v = 0; v < dense.points.size(); ++v)
            {
              points->SetElement(v, Point<double, 3>(dense.points[v].data()));
            }
            denseLocator = DenseLocator::New();
            denseLocator->SetPoints(points);
            denseLocator->Initialize();
          }
          simplification.keptVertices.resize(dense.points.size(), 0);
          const std::size_t marked = KeepAroundSelfIntersections(
            simplified, *denseLocator, 0.5 * result.targetEdgeLength, simplification.keptVertices);
          lap("self-intersection repair");
          if (marked == 0)
          {
            break;
          }
          a.keptVertices += marked;
        }
        if (a.errorBound > 0.0)
        {
          notes << "simplification to " << target << " faces with an error bound of " << a.errorBound << " mm, "
                << a.keptVertices << " dense vertices kept; ";
        }
        source = &simplified;
      }
      else
      {
        beforeSplitting = SMSMCheckTriangleMesh(dense, true);
        lap("self-intersection test");
      }
      a.decimatedFaces = source->triangles.size();
      CgalMesh mesh;
      if (!ToCgal(*source, mesh))
      {
        notes << "the simplified surface could not be converted to a halfedge mesh; ";
        return a;
      }
      lap("halfedge mesh");
      tick();
      SplitLongEdges(mesh, result.maximumEdgeLength);
      a.mesh = FromCgal(mesh);
      lap("splitting");
      a.check = SMSMCheckTriangleMesh(a.mesh, false);
      a.check.selfIntersectionTested = beforeSplitting.selfIntersectionTested;
      a.check.selfIntersecting = beforeSplitting.selfIntersecting;
      lap("checks");
      const bool topologyKept = a.check.components == denseCheck.components && Signature(a.check) == denseSignature;
      a.valid = a.check.IsValidClosedSurface() && topologyKept && a.check.volume > 0.0;
      if (!a.valid)
      {
        notes << "simplification to " << (decimate ? target : dense.triangles.size()) << " faces (smoothing "
              << smoothing << ") failed the checks (" << Describe(a.check) << (topologyKept ? "" : "; topology changed")
              << "); ";
      }
      return a;
    };

    bool undecimatedTried = false;
    for (double multiplier : multipliers)
    {
      const double target = multiplier * static_cast<double>(targetFaces);
      const bool   decimate = multiplier > 0.0 && target < static_cast<double>(dense.triangles.size());
      if (!decimate)
      {
        if (undecimatedTried)
        {
          continue;
        }
        undecimatedTried = true;
      }
      // Before the dense surface, a bounded simplification to the target.
      Attempt best;
      if (!decimate && targetFaces < dense.triangles.size())
      {
        best = attempt(targetFaces, true, true);
      }
      if (!best.valid)
      {
        best = attempt(static_cast<std::size_t>(target), decimate, false);
      }
      if (!best.valid)
      {
        continue;
      }
      report(0.9);
      // A face-count target counts the final faces: when the automatic splitting added more than 10%, simplify
      // further (at most twice, at most halving the target each time). An explicit maximum edge length wins.
      const double wanted =
        parameters.maximumEdgeLength > 0.0 ? 0.0 : static_cast<double>(parameters.targetNumberOfFaces);
      double decimationTarget = target;
      for (int correction = 0; correction < 2 && decimate && multiplier == 1.0 && wanted > 0.0 &&
                               static_cast<double>(best.mesh.triangles.size()) > 1.1 * wanted;
           ++correction)
      {
        decimationTarget *= std::max(0.5, wanted / static_cast<double>(best.mesh.triangles.size()));
        Attempt corrected = attempt(static_cast<std::size_t>(std::max(4.0, decimationTarget)), true, false);
        if (!corrected.valid)
        {
          break;
        }
        if (std::abs(static_cast<double>(corrected.mesh.triangles.size()) - wanted) <
            std::abs(static_cast<double>(best.mesh.triangles.size()) - wanted))
        {
          best = std::move(corrected);
        }
      }
      SMSMTriangleMesh & final = best.mesh;
      result.decimatedFaces = best.decimatedFaces;
      result.keptVertices = best.keptVertices;
      result.errorBound = best.errorBound;
      result.finalFaces = final.triangles.size();
      result.check = best.check;
      result.normals = VertexNormals(final);
      result.mesh = std::move(final);
      result.notes = notes.str();
      lap("normals");
      result.timings = timings.str();
      report(1.0);
      return result;
    }
  }
  itkGenericExceptionMacro("Surface meshing failed: no simplified surface passed the checks (closed, manifold, "
                           "outward, no self-intersections, topology of the region). Details: "
                           << notes.str());
}

} // end namespace itk
