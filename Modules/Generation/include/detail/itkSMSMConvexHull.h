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
#include <vector>

namespace itk
{

/** \brief The 3D convex hull of a point set, as triangles and as the planes of its facets.
 *
 * Computed by SMSMComputeConvexHull3D() from a CGAL 3D triangulation of the points (exact predicates; its
 * facets on the infinite vertex are the hull's triangles). CGAL stays in the compiled source, so this header is
 * cheap to include. RegionMarkingFilter uses it for the Hull inner region.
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
  /** For each triangle, the index of its plane in planes; NoPlane for a numerically degenerate triangle (its
   * neighbours bound the hull). */
  std::vector<std::size_t> trianglePlanes;

  static constexpr std::size_t NoPlane = static_cast<std::size_t>(-1);
};

/** Convex hull of points (physical coordinates). Deterministic (the same points in the same order give the
 * same hull); about O(n log n) for n points. */
SMSMConvexHull3D
SMSMComputeConvexHull3D(const std::vector<std::array<double, 3>> & points);

} // end namespace itk

#endif
