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
  /** The plane of each triangle: an index into planes. */
  std::vector<std::size_t> trianglePlanes;
};

/** Convex hull of points with integer coordinates in [0, 2^20), in exact integer arithmetic (voxel objects'
 * flat sides and other coplanar or collinear points need no tolerance): quickhull with strict visibility.
 * Deterministic (the same points in the same order give the same hull); about O(n log n) for n points.
 * Throws an itk::ExceptionObject for a coordinate out of range. */
SMSMGridConvexHull3D
SMSMComputeGridConvexHull3D(const std::vector<std::array<std::int64_t, 3>> & points);

/** The grid lines along the first axis that meet a solid grid hull (dimension 3), with the part inside it: for
 * every line (j, k) of [0, size[1]) x [0, size[2]), intervals[j + size[1] * k] = {first, last}, the smallest and
 * largest i in [0, size[0]) with (i, j, k) in the closed hull, or {1, 0} when there is none. Exact (integer
 * arithmetic, no tolerance).
 *
 * Slice by slice: the section of the hull by the plane k = const is bounded by the facets that meet that plane
 * alone (any point of the plane outside the hull is outside a facet through the point where a segment from the
 * section to it leaves the hull). On the line j of the slice, the facet with n_x > 0 gives i <= (c - n_z k -
 * n_y j) / n_x and one with n_x < 0 a lower bound. When the hull's coefficients are small enough for exact
 * 128-bit comparisons of the break points (crops of up to about 2^12 voxels per axis), each side's bound is the
 * lower envelope of those lines in j, built once per slice (a convex hull trick) and walked with j; otherwise
 * (or with useEnvelope off, for tests) every line evaluates every facet of its slice. The cost is about the
 * number of slices times the facets that meet one, plus the number of lines.
 *
 * Throws an itk::ExceptionObject for a hull below dimension 3 or a size outside [1, 2^20). */
void
SMSMGridHullLineIntervals(const SMSMGridConvexHull3D &                hull,
                          const std::array<std::int64_t, 3> &         size,
                          std::vector<std::array<std::uint32_t, 2>> & intervals,
                          bool                                        useEnvelope = true);

} // end namespace itk

#endif
