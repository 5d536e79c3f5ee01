/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMConvexHull_h
#define itkSMSMConvexHull_h

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace itk
{

/** \brief The 3D convex hull of a point set, as triangles and as the planes of its facets.
 *
 * Computed by SMSMComputeConvexHull3D() from a CGAL 3D triangulation of the points (exact predicates; its
 * facets on the infinite vertex are the hull's triangles). CGAL stays in the compiled source, so this header is
 * cheap to include. For integer grid positions SMSMComputeGridConvexHull3D() is exact and several times
 * faster (RegionMarkingFilter uses it).
 *
 * \ingroup StableMassSpringModels
 */
struct SMSMConvexHull3D
{
  /** Affine dimension of the points: 0 (one point), 1 (collinear), 2 (coplanar) or 3 (a solid hull). Only a
   * solid hull has triangles and planes; for lower dimensions they are empty (the hull has no volume). -1 for
   * no points. */
  int dimension{ -1 };
  /** Input points on the hull's boundary (extreme points and points on its facets and edges). */
  std::vector<std::array<double, 3>> vertices;
  /** Hull triangles, indices into vertices, counter-clockwise seen from outside. */
  std::vector<std::array<std::size_t, 3>> triangles;
  /** Distinct facet planes {nx, ny, nz, c}: unit outward normal n and offset c; the hull is the intersection of
   * the half-spaces n.x <= c. Coplanar triangles share one plane. */
  std::vector<std::array<double, 4>> planes;
};

/** Convex hull of points (physical coordinates). Deterministic (the same points in the same order give the
 * same hull); about O(n log n) for n points. */
SMSMConvexHull3D
SMSMComputeConvexHull3D(const std::vector<std::array<double, 3>> & points);

/** \brief The 3D convex hull of integer grid points, computed exactly: as triangles and as the integer planes of
 * its facets.
 *
 * \ingroup StableMassSpringModels
 */
struct SMSMGridConvexHull3D
{
  /** Affine dimension of the points, as in SMSMConvexHull3D (-1: no points; below 3 no triangles, no planes). */
  int dimension{ -1 };
  /** The hull's vertices (input points), numbered in the order the triangles meet them. */
  std::vector<std::array<std::int64_t, 3>> vertices;
  /** Hull triangles, indices into vertices, counter-clockwise seen from outside. Coplanar neighbours are not
   * merged, so a flat side may be several triangles. */
  std::vector<std::array<std::size_t, 3>> triangles;
  /** Distinct facet planes {nx, ny, nz, c}, sorted: the hull is the intersection of the half-spaces
   * n.x <= c. n is the outward normal with coprime integer components; coplanar triangles share one plane. */
  std::vector<std::array<std::int64_t, 4>> planes;
};

/** Convex hull of points with integer coordinates in [0, 2^20), in exact integer arithmetic (voxel objects'
 * flat sides and other coplanar or collinear points need no tolerance): quickhull with strict visibility.
 * Deterministic (the same points in the same order give the same hull); about O(n log n) for n points.
 * Throws an itk::ExceptionObject for a coordinate out of range. */
SMSMGridConvexHull3D
SMSMComputeGridConvexHull3D(const std::vector<std::array<std::int64_t, 3>> & points);

} // end namespace itk

#endif
