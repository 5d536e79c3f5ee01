/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMPointLocator_h
#define itkSMSMPointLocator_h

#include "itkPoint.h"

#include <cstdint>
#include <functional>
#include <limits>
#include <unordered_map>
#include <utility>
#include <vector>

namespace itk
{

/** \class SMSMPointLocator
 * \brief Spatial hash (a uniform grid of cubic cells) over a fixed set of 3D points, for radius and
 * nearest-neighbour queries in time proportional to the neighbours, never to all points.
 *
 * Queries are deterministic: cells are visited in a fixed order and points within a cell in ascending
 * index order, and ties in nearest-neighbour queries go to the lowest index. The locator is immutable
 * after Build(), so concurrent queries from several threads are safe.
 *
 * \ingroup StableMassSpringModels
 */
class SMSMPointLocator
{
public:
  using PointType = Point<double, 3>;
  using IndexType = std::uint32_t;
  static constexpr IndexType InvalidIndex = std::numeric_limits<IndexType>::max();

  SMSMPointLocator() = default;

  /** Builds the grid over the points with the given cell size (mm, > 0). A cell size near the typical
   * query radius is best. The points are copied. */
  void
  Build(const std::vector<PointType> & points, double cellSize);

  std::size_t
  GetNumberOfPoints() const
  {
    return m_Points.size();
  }
  const PointType &
  GetPoint(IndexType i) const
  {
    return m_Points[i];
  }
  double
  GetCellSize() const
  {
    return m_CellSize;
  }

  /** Calls visit(index, squaredDistance) for every point with squared distance <= radius^2 to p, cells in
   * a fixed order and points of a cell in ascending index order. */
  void
  ForEachWithinRadius(const PointType & p, double radius, const std::function<void(IndexType, double)> & visit) const;

  /** Indices of the points within the radius, ascending. */
  std::vector<IndexType>
  FindWithinRadius(const PointType & p, double radius) const;

  /** Closest point to p for which accept(index) is true (all points if accept is empty), or InvalidIndex
   * when none is accepted. Ties go to the lowest index. */
  IndexType
  FindClosest(const PointType & p, const std::function<bool(IndexType)> & accept = {}) const;

private:
  using CellCoordinate = std::int64_t;
  std::uint64_t
  Key(CellCoordinate x, CellCoordinate y, CellCoordinate z) const;
  void
  CellOf(const PointType & p, CellCoordinate c[3]) const;

  std::vector<PointType>                                             m_Points;
  std::vector<IndexType>                                             m_Order;
  std::unordered_map<std::uint64_t, std::pair<IndexType, IndexType>> m_Cells;
  double                                                             m_CellSize{ 1.0 };
  CellCoordinate                                                     m_Lower[3]{ 0, 0, 0 };
  CellCoordinate                                                     m_Upper[3]{ 0, 0, 0 };
};

} // end namespace itk

#endif
