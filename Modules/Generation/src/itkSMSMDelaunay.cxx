/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include "detail/itkSMSMDelaunay.h"

#include "itkMacro.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace itk
{
namespace
{
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, Kernel>;
using DataStructure = CGAL::Triangulation_data_structure_3<VertexBase>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, DataStructure>;
using CGALPoint = Kernel::Point_3;
} // namespace

std::vector<std::pair<std::uint32_t, std::uint32_t>>
SMSMDelaunayEdges(const std::vector<Point<double, 3>> & points)
{
  using EdgeList = std::vector<std::pair<std::uint32_t, std::uint32_t>>;
  if (points.size() >= static_cast<std::size_t>(std::numeric_limits<std::uint32_t>::max()))
  {
    itkGenericExceptionMacro("SMSMDelaunayEdges: too many points (" << points.size() << "); at most "
                                                                    << std::numeric_limits<std::uint32_t>::max() - 1
                                                                    << " are supported.");
  }
  std::vector<std::pair<CGALPoint, std::uint32_t>> input;
  input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    const auto & p = points[i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
    {
      itkGenericExceptionMacro("SMSMDelaunayEdges: point " << i << " is not finite (" << p << ").");
    }
    input.emplace_back(CGALPoint(p[0], p[1], p[2]), static_cast<std::uint32_t>(i));
  }
  EdgeList edges;
  if (input.size() < 2)
  {
    return edges;
  }
  // The range insertion sorts the points spatially (deterministically) first; a point equal to a point
  // already inserted is not inserted again, so it gets no edges.
  Delaunay triangulation(input.begin(), input.end());
  edges.reserve(7 * input.size());
  for (auto it = triangulation.finite_edges_begin(); it != triangulation.finite_edges_end(); ++it)
  {
    std::uint32_t a = it->first->vertex(it->second)->info();
    std::uint32_t b = it->first->vertex(it->third)->info();
    if (a == b)
    {
      continue;
    }
    if (a > b)
    {
      std::swap(a, b);
    }
    edges.emplace_back(a, b);
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

} // end namespace itk
