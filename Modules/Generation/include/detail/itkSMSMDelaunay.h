/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMDelaunay_h
#define itkSMSMDelaunay_h

#include "itkPoint.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace itk
{

/** The edges of the 3D Delaunay triangulation of a point set (CGAL's Delaunay_triangulation_3 with the
 * exact-predicates, inexact-constructions kernel; CGAL stays inside the library).
 *
 * Returns every finite edge as a pair of point indices (i < j), sorted ascending. The triangulation
 * handles every dimension itself: no points or one point give no edges, two points one edge, collinear
 * points (a rod) the chain of consecutive points, coplanar points (a plate) the 2D Delaunay triangulation.
 * A point equal to another point of the set is skipped: of a set of equal points only one (the same one
 * for the same input) appears in the edges, the others get none. The result depends only on the points,
 * never on threads or memory layout. Throws an itk::ExceptionObject for a non-finite coordinate or more
 * than 2^32 - 1 points.
 *
 * \ingroup StableMassSpringModels
 */
std::vector<std::pair<std::uint32_t, std::uint32_t>>
SMSMDelaunayEdges(const std::vector<Point<double, 3>> & points);

} // end namespace itk

#endif
