/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "detail/itkSMSMPointLocator.h"

#include "itkMacro.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace itk
{

void
SMSMPointLocator::CellOf(const PointType & p, CellCoordinate c[3]) const
{
  for (unsigned int d = 0; d < 3; ++d)
  {
    c[d] = static_cast<CellCoordinate>(std::floor(p[d] / m_CellSize));
  }
}

std::uint64_t
SMSMPointLocator::Key(CellCoordinate x, CellCoordinate y, CellCoordinate z) const
{
  // 21 bits per axis relative to the lower corner of the occupied cells.
  const auto ux = static_cast<std::uint64_t>(x - m_Lower[0]);
  const auto uy = static_cast<std::uint64_t>(y - m_Lower[1]);
  const auto uz = static_cast<std::uint64_t>(z - m_Lower[2]);
  return (uz << 42) | (uy << 21) | ux;
}

void
SMSMPointLocator::Build(const std::vector<PointType> & points, double cellSize)
{
  if (!(cellSize > 0.0) || !std::isfinite(cellSize))
  {
    itkGenericExceptionMacro("SMSMPointLocator: the cell size must be positive and finite, not " << cellSize << ".");
  }
  if (points.size() >= static_cast<std::size_t>(InvalidIndex))
  {
    itkGenericExceptionMacro("SMSMPointLocator: too many points (" << points.size() << ").");
  }
  m_Points = points;
  m_CellSize = cellSize;
  m_Cells.clear();
  m_Order.clear();
  if (m_Points.empty())
  {
    return;
  }
  std::vector<std::array<CellCoordinate, 3>> cells(m_Points.size());
  for (unsigned int d = 0; d < 3; ++d)
  {
    m_Lower[d] = std::numeric_limits<CellCoordinate>::max();
    m_Upper[d] = std::numeric_limits<CellCoordinate>::min();
  }
  for (std::size_t i = 0; i < m_Points.size(); ++i)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (!std::isfinite(m_Points[i][d]))
      {
        itkGenericExceptionMacro("SMSMPointLocator: point " << i << " is not finite (" << m_Points[i] << ").");
      }
    }
    CellOf(m_Points[i], cells[i].data());
    for (unsigned int d = 0; d < 3; ++d)
    {
      m_Lower[d] = std::min(m_Lower[d], cells[i][d]);
      m_Upper[d] = std::max(m_Upper[d], cells[i][d]);
    }
  }
  const CellCoordinate limit = (CellCoordinate{ 1 } << 21) - 2;
  for (unsigned int d = 0; d < 3; ++d)
  {
    if (m_Upper[d] - m_Lower[d] > limit)
    {
      itkGenericExceptionMacro("SMSMPointLocator: the points span more than " << limit << " cells of " << cellSize
                                                                              << " mm; use a larger cell size.");
    }
  }
  std::vector<std::pair<std::uint64_t, IndexType>> keyed(m_Points.size());
  for (std::size_t i = 0; i < m_Points.size(); ++i)
  {
    keyed[i] = { Key(cells[i][0], cells[i][1], cells[i][2]), static_cast<IndexType>(i) };
  }
  std::sort(keyed.begin(), keyed.end());
  m_Order.resize(keyed.size());
  m_Cells.reserve(keyed.size());
  std::size_t begin = 0;
  for (std::size_t i = 0; i < keyed.size(); ++i)
  {
    m_Order[i] = keyed[i].second;
    if (i + 1 == keyed.size() || keyed[i + 1].first != keyed[i].first)
    {
      m_Cells.emplace(keyed[i].first, std::make_pair(static_cast<IndexType>(begin), static_cast<IndexType>(i + 1)));
      begin = i + 1;
    }
  }
}

void
SMSMPointLocator::ForEachWithinRadius(const PointType &                              p,
                                      double                                         radius,
                                      const std::function<void(IndexType, double)> & visit) const
{
  if (m_Points.empty() || !(radius >= 0.0))
  {
    return;
  }
  const double   r2 = radius * radius;
  CellCoordinate lo[3];
  CellCoordinate hi[3];
  for (unsigned int d = 0; d < 3; ++d)
  {
    lo[d] = std::max(m_Lower[d], static_cast<CellCoordinate>(std::floor((p[d] - radius) / m_CellSize)));
    hi[d] = std::min(m_Upper[d], static_cast<CellCoordinate>(std::floor((p[d] + radius) / m_CellSize)));
    if (lo[d] > hi[d])
    {
      return;
    }
  }
  for (CellCoordinate z = lo[2]; z <= hi[2]; ++z)
  {
    for (CellCoordinate y = lo[1]; y <= hi[1]; ++y)
    {
      for (CellCoordinate x = lo[0]; x <= hi[0]; ++x)
      {
        const auto it = m_Cells.find(Key(x, y, z));
        if (it == m_Cells.end())
        {
          continue;
        }
        for (IndexType k = it->second.first; k < it->second.second; ++k)
        {
          const IndexType i = m_Order[k];
          const double    d2 = p.SquaredEuclideanDistanceTo(m_Points[i]);
          if (d2 <= r2)
          {
            visit(i, d2);
          }
        }
      }
    }
  }
}

std::vector<SMSMPointLocator::IndexType>
SMSMPointLocator::FindWithinRadius(const PointType & p, double radius) const
{
  std::vector<IndexType> result;
  this->ForEachWithinRadius(p, radius, [&result](IndexType i, double) { result.push_back(i); });
  std::sort(result.begin(), result.end());
  return result;
}

SMSMPointLocator::IndexType
SMSMPointLocator::FindClosest(const PointType & p, const std::function<bool(IndexType)> & accept) const
{
  if (m_Points.empty())
  {
    return InvalidIndex;
  }
  CellCoordinate c[3];
  CellOf(p, c);
  // Clamp the start cell into the occupied box; rings grow until no closer point can exist.
  CellCoordinate start[3];
  CellCoordinate maxRing = 0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    start[d] = std::min(std::max(c[d], m_Lower[d]), m_Upper[d]);
    maxRing = std::max({ maxRing, start[d] - m_Lower[d], m_Upper[d] - start[d] });
  }
  // Distance from p to the clamped start cell (p may lie outside the occupied box).
  double outside2 = 0.0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    const double cellLo = start[d] * m_CellSize;
    const double cellHi = cellLo + m_CellSize;
    const double gap = p[d] < cellLo ? cellLo - p[d] : (p[d] > cellHi ? p[d] - cellHi : 0.0);
    outside2 += gap * gap;
  }
  IndexType best = InvalidIndex;
  double    bestD2 = std::numeric_limits<double>::infinity();
  for (CellCoordinate ring = 0; ring <= maxRing; ++ring)
  {
    // A point in ring r is at least (r - 1) cells away along one axis, and at least the gap between p and
    // the occupied box along the others.
    if (ring > 0 && best != InvalidIndex)
    {
      const double inner = (ring - 1) * m_CellSize;
      if (outside2 + inner * inner > bestD2)
      {
        break;
      }
    }
    for (CellCoordinate z = start[2] - ring; z <= start[2] + ring; ++z)
    {
      if (z < m_Lower[2] || z > m_Upper[2])
      {
        continue;
      }
      for (CellCoordinate y = start[1] - ring; y <= start[1] + ring; ++y)
      {
        if (y < m_Lower[1] || y > m_Upper[1])
        {
          continue;
        }
        const bool onShell = std::abs(z - start[2]) == ring || std::abs(y - start[1]) == ring;
        for (CellCoordinate x = start[0] - ring; x <= start[0] + ring;
             x += (onShell ? 1 : 2 * std::max<CellCoordinate>(ring, 1)))
        {
          if (x < m_Lower[0] || x > m_Upper[0])
          {
            continue;
          }
          const auto it = m_Cells.find(Key(x, y, z));
          if (it == m_Cells.end())
          {
            continue;
          }
          for (IndexType k = it->second.first; k < it->second.second; ++k)
          {
            const IndexType i = m_Order[k];
            const double    d2 = p.SquaredEuclideanDistanceTo(m_Points[i]);
            if ((d2 < bestD2 || (d2 == bestD2 && i < best)) && (!accept || accept(i)))
            {
              best = i;
              bestD2 = d2;
            }
          }
        }
      }
    }
  }
  return best;
}

} // end namespace itk
