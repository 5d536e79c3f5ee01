/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRegionMarkingFilter_hxx
#define itkRegionMarkingFilter_hxx

#include "itkRegionMarkingFilter.h"
#include "itkSMSMBinaryInput.h"
#include "itkSMSMConvexHull.h"
#include "itkMultiThreaderBase.h"
#include "itkSMSMAbort.h"
#include "itkSMSMImageBuffer.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

namespace itk
{

template <typename TInputImage, typename TOutputImage>
RegionMarkingFilter<TInputImage, TOutputImage>::RegionMarkingFilter()
{
  this->SetNumberOfRequiredInputs(1);
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  if (auto * input = const_cast<TInputImage *>(this->GetInput()))
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::EnlargeOutputRequestedRegion(DataObject * output)
{
  Superclass::EnlargeOutputRequestedRegion(output);
  output->SetRequestedRegionToLargestPossibleRegion();
}

namespace RegionMarkingDetail
{
inline std::uint32_t
FindRoot(std::vector<std::uint32_t> & parent, std::uint32_t x)
{
  while (parent[x] != x)
  {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

/** Component of every run of a run list over a grid of n1 x n2 lines: the smallest run index of its component.
 * Runs of neighbouring lines (face neighbours, and with fullyConnected also the diagonal ones) join when they
 * overlap (fullyConnected: also when they touch diagonally, gap 1). `check()` is called every few thousand lines
 * (it may throw to stop). */
template <typename TRunList, typename TCheck>
std::vector<std::uint32_t>
JoinRuns(const TRunList & c, std::size_t n1, std::size_t n2, bool fullyConnected, TCheck && check)
{
  std::vector<std::uint32_t> parent(c.runs.size());
  for (std::size_t r = 0; r < parent.size(); ++r)
  {
    parent[r] = static_cast<std::uint32_t>(r);
  }
  const std::uint32_t gap = fullyConnected ? 1 : 0;
  // Join overlapping runs of neighbouring lines: the lines before this one in (j, k) order, so every pair of
  // neighbouring lines is met once.
  const auto join = [&](std::size_t a, std::size_t b) {
    std::size_t       i = c.rowStart[a];
    std::size_t       j = c.rowStart[b];
    const std::size_t iEnd = c.rowStart[a + 1];
    const std::size_t jEnd = c.rowStart[b + 1];
    while (i < iEnd && j < jEnd)
    {
      const auto & p = c.runs[i];
      const auto & q = c.runs[j];
      if (p.x0 <= q.x1 + gap && q.x0 <= p.x1 + gap)
      {
        std::uint32_t x = FindRoot(parent, static_cast<std::uint32_t>(i));
        std::uint32_t y = FindRoot(parent, static_cast<std::uint32_t>(j));
        if (x != y)
        {
          if (x < y)
          {
            parent[y] = x;
          }
          else
          {
            parent[x] = y;
          }
        }
      }
      if (p.x1 < q.x1)
      {
        ++i;
      }
      else
      {
        ++j;
      }
    }
  };
  for (std::size_t k = 0; k < n2; ++k)
  {
    for (std::size_t j = 0; j < n1; ++j)
    {
      const std::size_t row = j + n1 * k;
      if (c.rowStart[row] == c.rowStart[row + 1])
      {
        continue;
      }
      if (j > 0)
      {
        join(row, row - 1);
      }
      if (k > 0)
      {
        join(row, row - n1);
        if (fullyConnected)
        {
          if (j > 0)
          {
            join(row, row - n1 - 1);
          }
          if (j + 1 < n1)
          {
            join(row, row - n1 + 1);
          }
        }
      }
    }
    if ((k & 63) == 63)
    {
      check();
    }
  }
  for (std::size_t r = 0; r < parent.size(); ++r)
  {
    parent[r] = FindRoot(parent, static_cast<std::uint32_t>(r));
  }
  return parent;
}

/** Appends to `out` the runs of [first, last] (crop positions, inclusive) that are not covered by the runs of
 * line `line` of `object` (which are sorted and disjoint). */
template <typename TRunList, typename TRun>
void
AppendGaps(const TRunList & object, std::size_t line, std::uint32_t first, std::uint32_t last, std::vector<TRun> & out)
{
  std::uint32_t next = first; // first position not yet decided
  for (std::size_t r = object.rowStart[line]; r < object.rowStart[line + 1] && next <= last; ++r)
  {
    const auto & run = object.runs[r];
    if (run.x1 < next)
    {
      continue;
    }
    if (run.x0 > next)
    {
      out.push_back({ next, std::min(last, run.x0 - 1) });
    }
    next = run.x1 + 1;
  }
  if (next <= last)
  {
    out.push_back({ next, last });
  }
}
} // namespace RegionMarkingDetail

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::ProgressOrAbort(double progress)
{
  SMSMUpdateProgressOrAbort(this, progress);
}

template <typename TInputImage, typename TOutputImage>
auto
RegionMarkingFilter<TInputImage, TOutputImage>::RemoveSmallComponents(RunList & list, double progressEnd)
  -> ComponentCount
{
  ComponentCount                   count;
  const std::vector<std::uint32_t> root = RegionMarkingDetail::JoinRuns(
    list, m_CropSize[1], m_CropSize[2], m_FullyConnected, [this]() { SMSMThrowIfAborted(this); });
  const std::size_t          numberOfRuns = list.runs.size();
  std::vector<SizeValueType> voxels(numberOfRuns, 0);
  for (std::size_t r = 0; r < numberOfRuns; ++r)
  {
    voxels[root[r]] += list.runs[r].x1 - list.runs[r].x0 + 1;
  }
  const double      voxelVolume = m_VoxelVolume;
  const double      minimumVolume = m_MinimumComponentVolume;
  std::vector<bool> removed(numberOfRuns, false);
  for (std::size_t r = 0; r < numberOfRuns; ++r)
  {
    if (root[r] != r)
    {
      continue;
    }
    count.largestVoxels = std::max<SizeValueType>(count.largestVoxels, voxels[r]);
    if (static_cast<double>(voxels[r]) * voxelVolume < minimumVolume)
    {
      removed[r] = true;
      ++count.removed;
      count.removedVoxels += voxels[r];
    }
    else
    {
      ++count.kept;
    }
  }
  if (count.removed > 0)
  {
    // Keep the runs of the kept components, in order.
    const std::size_t lines = list.rowStart.size() - 1;
    std::size_t       kept = 0;
    for (std::size_t line = 0; line < lines; ++line)
    {
      const std::size_t begin = list.rowStart[line];
      const std::size_t end = list.rowStart[line + 1];
      list.rowStart[line] = kept;
      for (std::size_t r = begin; r < end; ++r)
      {
        if (!removed[root[r]])
        {
          list.runs[kept++] = list.runs[r];
        }
      }
    }
    list.rowStart[lines] = kept;
    list.runs.resize(kept);
  }
  this->ProgressOrAbort(progressEnd);
  return count;
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::ExtractObjectRuns(const TInputImage * input,
                                                                  double              objectValue,
                                                                  RunList &           object,
                                                                  double              progressEnd)
{
  using InputPixelType = typename TInputImage::PixelType;
  using Run = typename RunList::Run;
  const auto          value = static_cast<InputPixelType>(objectValue); // a value of the image, so exact
  const SizeValueType c0 = m_CropSize[0];
  const SizeValueType c1 = m_CropSize[1];
  const SizeValueType c2 = m_CropSize[2];
  const auto          region = input->GetLargestPossibleRegion();
  // Each crop slice on its own (in parallel): its runs and the number of runs of each of its lines; then the
  // slices in order.
  std::vector<std::vector<Run>>           sliceRuns(c2);
  std::vector<std::vector<std::uint32_t>> lineRuns(c2);
  const auto                              extract = [&](SizeValueType k) {
    std::vector<Run> &           runs = sliceRuns[k];
    std::vector<std::uint32_t> & counts = lineRuns[k];
    counts.assign(c1, 0);
    for (SizeValueType j = 0; j < c1; ++j)
    {
      typename TInputImage::IndexType index = region.GetIndex();
      index[0] += static_cast<IndexValueType>(m_CropStart[0]);
      index[1] += static_cast<IndexValueType>(m_CropStart[1] + j);
      index[2] += static_cast<IndexValueType>(m_CropStart[2] + k);
      const InputPixelType * row = input->GetBufferPointer() + input->ComputeOffset(index);
      const std::size_t      before = runs.size();
      SizeValueType          i = SMSMFindInLine<true>(row, SizeValueType{ 0 }, c0, value);
      while (i < c0)
      {
        const SizeValueType end = SMSMFindInLine<false>(row, i, c0, value);
        runs.push_back({ static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(end - 1) });
        i = end < c0 ? SMSMFindInLine<true>(row, end, c0, value) : c0;
      }
      counts[j] = static_cast<std::uint32_t>(runs.size() - before);
    }
  };
  MultiThreaderBase * threader = this->GetMultiThreader();
  threader->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  const double        progressStart = this->GetProgress();
  const SizeValueType minimumSlices =
    std::max<SizeValueType>(1, (SizeValueType{ 1 } << 21) / std::max<SizeValueType>(1, c0 * c1));
  const SizeValueType chunk = std::max<SizeValueType>(minimumSlices, (c2 + 9) / 10);
  for (SizeValueType k0 = 0; k0 < c2; k0 += chunk)
  {
    const SizeValueType k1 = std::min(c2, k0 + chunk);
    threader->ParallelizeArray(
      k0, k1, [&](SizeValueType k) { extract(k); }, nullptr);
    this->ProgressOrAbort(progressStart +
                          (progressEnd - progressStart) * static_cast<double>(k1) / static_cast<double>(c2));
  }
  std::size_t total = 0;
  for (const auto & runs : sliceRuns)
  {
    total += runs.size();
  }
  object.runs.clear();
  object.runs.reserve(total);
  object.rowStart.assign(c1 * c2 + 1, 0);
  for (SizeValueType k = 0; k < c2; ++k)
  {
    for (SizeValueType j = 0; j < c1; ++j)
    {
      object.rowStart[j + c1 * k + 1] = object.rowStart[j + c1 * k] + lineRuns[k][j];
    }
    object.runs.insert(object.runs.end(), sliceRuns[k].begin(), sliceRuns[k].end());
    std::vector<Run>().swap(sliceRuns[k]);
  }
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::MarkFilledRegion(const RunList & object, RunList & inner)
{
  // Background components (face connectivity) of the crop; those that touch the crop's border reach the image
  // border (outside the crop all is background), the others are enclosed: inner. The background runs of a line
  // are the gaps between its object runs.
  const SizeValueType c0 = m_CropSize[0];
  const SizeValueType c1 = m_CropSize[1];
  const SizeValueType c2 = m_CropSize[2];
  const std::size_t   lines = c1 * c2;
  RunList             background;
  background.rowStart.assign(lines + 1, 0);
  for (std::size_t line = 0; line < lines; ++line)
  {
    background.rowStart[line] = background.runs.size();
    RegionMarkingDetail::AppendGaps(object, line, 0, static_cast<std::uint32_t>(c0 - 1), background.runs);
  }
  background.rowStart[lines] = background.runs.size();
  SMSMThrowIfAborted(this);
  const std::vector<std::uint32_t> root =
    RegionMarkingDetail::JoinRuns(background, c1, c2, false, [this]() { SMSMThrowIfAborted(this); });
  std::vector<bool> outside(background.runs.size(), false);
  for (std::size_t line = 0; line < lines; ++line)
  {
    const SizeValueType j = line % c1;
    const SizeValueType k = line / c1;
    const bool          borderLine = (k == 0 || k + 1 == c2 || j == 0 || j + 1 == c1);
    for (std::size_t r = background.rowStart[line]; r < background.rowStart[line + 1]; ++r)
    {
      const auto & run = background.runs[r];
      if (borderLine || run.x0 == 0 || run.x1 + 1 == c0)
      {
        outside[root[r]] = true;
      }
    }
  }
  inner.runs.clear();
  inner.rowStart.assign(lines + 1, 0);
  for (std::size_t line = 0; line < lines; ++line)
  {
    inner.rowStart[line] = inner.runs.size();
    for (std::size_t r = background.rowStart[line]; r < background.rowStart[line + 1]; ++r)
    {
      if (!outside[root[r]])
      {
        inner.runs.push_back(background.runs[r]);
      }
    }
  }
  inner.rowStart[lines] = inner.runs.size();
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::MarkHullRegion(const RunList &      object,
                                                               RunList &            inner,
                                                               const ImageBase<3> * geometry)
{
  const SizeValueType c0 = m_CropSize[0];
  const SizeValueType c1 = m_CropSize[1];
  const SizeValueType c2 = m_CropSize[2];
  const SizeValueType s0 = m_CropStart[0];
  const SizeValueType s1 = m_CropStart[1];
  const SizeValueType s2 = m_CropStart[2];

  // Voxel centre of grid position (i, j, k) of the image: origin + D * diag(spacing) * (start + (i, j, k)).
  const auto &                         direction = geometry->GetDirection();
  const auto &                         spacing = geometry->GetSpacing();
  const auto &                         origin = geometry->GetOrigin();
  const ImageBase<3>::IndexType        start = geometry->GetLargestPossibleRegion().GetIndex();
  std::array<std::array<double, 3>, 3> m; // m[row][column]
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      m[r][c] = direction[r][c] * spacing[c];
    }
  }
  const auto centre = [&](double i, double j, double k) {
    const double          g[3] = { static_cast<double>(start[0]) + i,
                                   static_cast<double>(start[1]) + j,
                                   static_cast<double>(start[2]) + k };
    std::array<double, 3> p;
    for (unsigned int r = 0; r < 3; ++r)
    {
      p[r] = origin[r] + m[r][0] * g[0] + m[r][1] * g[1] + m[r][2] * g[2];
    }
    return p;
  };

  // The hull of all object voxel centres is the hull of the first and last object voxel of each grid line
  // (all object voxels lie in the crop). Of those only the vertices of the 2D hulls of the slices k = const and
  // j = const count: a vertex of the 3D hull (an extreme point of the object) is an extreme point of the object
  // in every plane through it, and the object in a slice has the line end points of the slice as its extreme
  // points; a point that is no vertex of one of its two slices' hulls is a convex combination of other object
  // points, so leaving it out gives the same hull. The 2D hulls are computed exactly, on the integer grid
  // positions (the map to space is affine: it keeps convex combinations). j and k below are image positions.
  using GridPoint = std::array<std::int64_t, 2>;
  // > 0 when o -> a -> b turns counter-clockwise; exact for grid positions (|values| < 2^32).
  const auto turn = [](const GridPoint & o, const GridPoint & a, const GridPoint & b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  // Andrew's monotone chain on points sorted and distinct; strict turns only, so points on a hull edge are
  // dropped. Returns the positions (in `sorted`) of the hull's vertices.
  std::vector<std::size_t> chain;
  const auto               hullVertices = [&](const std::vector<GridPoint> & sorted) {
    chain.clear();
    if (sorted.size() <= 2)
    {
      for (std::size_t q = 0; q < sorted.size(); ++q)
      {
        chain.push_back(q);
      }
      return;
    }
    chain.resize(2 * sorted.size());
    std::size_t h = 0;
    for (std::size_t q = 0; q < sorted.size(); ++q)
    {
      while (h >= 2 && turn(sorted[chain[h - 2]], sorted[chain[h - 1]], sorted[q]) <= 0)
      {
        --h;
      }
      chain[h++] = q;
    }
    const std::size_t lowerSize = h + 1;
    for (std::size_t q = sorted.size() - 1; q-- > 0;)
    {
      while (h >= lowerSize && turn(sorted[chain[h - 2]], sorted[chain[h - 1]], sorted[q]) <= 0)
      {
        --h;
      }
      chain[h++] = q;
    }
    chain.resize(h - 1); // the last point repeats the first
  };
  // Per line: bit 0/1 its first/last voxel is a vertex of its k-slice's hull, bit 2/3 of its j-slice's hull (a
  // line with one voxel has only a first).
  std::vector<std::uint8_t>  vertexFlags(c1 * c2, 0);
  std::vector<GridPoint>     slicePoints;
  std::vector<std::uint32_t> sliceEnds; // line * 2 + (0: first, 1: last) of each slice point
  const auto                 addLine = [&](std::size_t line, std::int64_t position) {
    if (object.rowStart[line] == object.rowStart[line + 1])
    {
      return;
    }
    const auto first = static_cast<std::int64_t>(object.runs[object.rowStart[line]].x0);
    const auto last = static_cast<std::int64_t>(object.runs[object.rowStart[line + 1] - 1].x1);
    slicePoints.push_back({ position, first });
    sliceEnds.push_back(static_cast<std::uint32_t>(2 * line));
    if (last != first)
    {
      slicePoints.push_back({ position, last });
      sliceEnds.push_back(static_cast<std::uint32_t>(2 * line + 1));
    }
  };
  for (SizeValueType k = 0; k < c2; ++k)
  {
    // Points (j, i), sorted.
    slicePoints.clear();
    sliceEnds.clear();
    for (SizeValueType j = 0; j < c1; ++j)
    {
      const std::size_t line = j + c1 * k;
      if (object.rowStart[line] == object.rowStart[line + 1])
      {
        continue;
      }
      addLine(line, static_cast<std::int64_t>(j));
    }
    hullVertices(slicePoints);
    for (const std::size_t q : chain)
    {
      vertexFlags[sliceEnds[q] / 2] |= static_cast<std::uint8_t>(1u << (sliceEnds[q] % 2));
    }
  }
  for (SizeValueType j = 0; j < c1; ++j)
  {
    // Points (k, i), sorted.
    slicePoints.clear();
    sliceEnds.clear();
    for (SizeValueType k = 0; k < c2; ++k)
    {
      addLine(j + c1 * k, static_cast<std::int64_t>(k));
    }
    hullVertices(slicePoints);
    for (const std::size_t q : chain)
    {
      vertexFlags[sliceEnds[q] / 2] |= static_cast<std::uint8_t>(4u << (sliceEnds[q] % 2));
    }
  }
  // The points that are vertices of both slices' hulls, in line order, as crop grid positions.
  std::vector<std::array<std::int64_t, 3>> gridPoints;
  for (SizeValueType k = 0; k < c2; ++k)
  {
    for (SizeValueType j = 0; j < c1; ++j)
    {
      const std::size_t  line = j + c1 * k;
      const std::uint8_t flags = vertexFlags[line];
      for (unsigned int end = 0; end < 2; ++end)
      {
        if ((flags & (1u << end)) != 0 && (flags & (4u << end)) != 0)
        {
          const auto & run = end == 0 ? object.runs[object.rowStart[line]] : object.runs[object.rowStart[line + 1] - 1];
          gridPoints.push_back({ static_cast<std::int64_t>(end == 0 ? run.x0 : run.x1),
                                 static_cast<std::int64_t>(j),
                                 static_cast<std::int64_t>(k) });
        }
      }
    }
  }
  this->ProgressOrAbort(0.5);
  // Per crop line the crop positions [first, last] inside the hull (empty: first > last).
  std::vector<std::array<std::uint32_t, 2>> intervals;
  constexpr SizeValueType                   exactLimit = SizeValueType{ 1 } << 20;
  if (c0 < exactLimit && c1 < exactLimit && c2 < exactLimit)
  {
    // The hull is computed exactly on the crop's grid positions; the map to space is affine, so a voxel centre is
    // inside the hull of the object's voxel centres exactly when its grid position is inside the hull of theirs,
    // and the lines' intervals are computed exactly on the grid too.
    const SMSMGridConvexHull3D gridHull = SMSMComputeGridConvexHull3D(gridPoints);
    m_NumberOfHullPlanes = gridHull.planes.size();
    this->ProgressOrAbort(0.6);
    if (gridHull.dimension < 3)
    {
      inner.runs.clear();
      inner.rowStart.assign(c1 * c2 + 1, 0);
      return; // A flat (or thinner) object encloses no volume.
    }
    SMSMGridHullLineIntervals(
      gridHull,
      { static_cast<std::int64_t>(c0), static_cast<std::int64_t>(c1), static_cast<std::int64_t>(c2) },
      intervals);
  }
  else
  {
    // Crops of 2^20 voxels or more along an axis (outside the exact hull's range): the triangulation hull of the
    // voxel centres, its facet planes in space {n, c} (unit outward normal; inside n.x <= c), and on each line
    // p(t) = p0 + t d (t: the first index) the interval of t inside every facet's half-space, with a tolerance.
    std::vector<std::array<double, 3>> points;
    points.reserve(gridPoints.size());
    for (const auto & g : gridPoints)
    {
      points.push_back(centre(static_cast<double>(s0 + static_cast<SizeValueType>(g[0])),
                              static_cast<double>(s1 + static_cast<SizeValueType>(g[1])),
                              static_cast<double>(s2 + static_cast<SizeValueType>(g[2]))));
    }
    const SMSMConvexHull3D triangulationHull = SMSMComputeConvexHull3D(points);
    m_NumberOfHullPlanes = triangulationHull.planes.size();
    this->ProgressOrAbort(0.6);
    if (triangulationHull.dimension < 3 || triangulationHull.planes.empty())
    {
      inner.runs.clear();
      inner.rowStart.assign(c1 * c2 + 1, 0);
      return;
    }
    const double                tolerance = 1e-6 * std::min({ spacing[0], spacing[1], spacing[2] });
    const double                parallel = 1e-12 * spacing[0];
    const std::array<double, 3> d{ m[0][0], m[1][0], m[2][0] };
    intervals.assign(c1 * c2, { { 1, 0 } });
    const auto markSlice = [&](SizeValueType k) {
      for (SizeValueType j = 0; j < c1; ++j)
      {
        const std::array<double, 3> p0 = centre(0.0, static_cast<double>(s1 + j), static_cast<double>(s2 + k));
        double                      tMin = static_cast<double>(s0);
        double                      tMax = static_cast<double>(s0 + c0 - 1);
        for (const auto & q : triangulationHull.planes)
        {
          const double a = q[0] * d[0] + q[1] * d[1] + q[2] * d[2];
          const double b = q[3] + tolerance - (q[0] * p0[0] + q[1] * p0[1] + q[2] * p0[2]);
          if (std::abs(a) <= parallel)
          {
            tMax = b < 0.0 ? -1.0 : tMax; // The line runs outside this plane.
          }
          else if (a > 0.0)
          {
            tMax = std::min(tMax, b / a);
          }
          else
          {
            tMin = std::max(tMin, b / a);
          }
        }
        if (tMin <= tMax && std::ceil(tMin) <= std::floor(tMax))
        {
          intervals[j + c1 * k] = { static_cast<std::uint32_t>(static_cast<SizeValueType>(std::ceil(tMin)) - s0),
                                    static_cast<std::uint32_t>(static_cast<SizeValueType>(std::floor(tMax)) - s0) };
        }
      }
    };
    std::atomic<bool> stopped{ false };
    this->GetMultiThreader()->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
    this->GetMultiThreader()->ParallelizeArray(
      0,
      c2,
      [&](SizeValueType k) {
        if (stopped.load(std::memory_order_relaxed) || this->GetAbortGenerateData())
        {
          stopped = true;
          return;
        }
        markSlice(k);
      },
      nullptr);
    SMSMThrowIfAborted(this);
  }
  // The inner runs: each line's interval minus the object.
  inner.rowStart.assign(c1 * c2 + 1, 0);
  for (std::size_t line = 0; line < c1 * c2; ++line)
  {
    inner.rowStart[line] = inner.runs.size();
    const auto & interval = intervals[line];
    if (interval[0] <= interval[1])
    {
      RegionMarkingDetail::AppendGaps(object, line, interval[0], interval[1], inner.runs);
    }
  }
  inner.rowStart[c1 * c2] = inner.runs.size();
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::WriteOutput(const RunList & object, const RunList & inner)
{
  // The output: same grid as the input, fresh zero memory (background); only the crop's runs are written, slices
  // in parallel (disjoint voxels).
  TOutputImage * output = this->GetOutput();
  SMSMAllocateZeroed(output);
  OutputPixelType *   buffer = output->GetBufferPointer();
  const SizeValueType c1 = m_CropSize[1];
  const SizeValueType c2 = m_CropSize[2];
  const auto          write = [&](SizeValueType k) {
    for (SizeValueType j = 0; j < c1; ++j)
    {
      const std::size_t line = j + c1 * k;
      OutputPixelType * row =
        buffer + m_CropStart[0] + m_Size[0] * ((m_CropStart[1] + j) + m_Size[1] * (m_CropStart[2] + k));
      for (std::size_t r = object.rowStart[line]; r < object.rowStart[line + 1]; ++r)
      {
        std::fill(row + object.runs[r].x0, row + object.runs[r].x1 + 1, static_cast<OutputPixelType>(ObjectLabel));
      }
      for (std::size_t r = inner.rowStart[line]; r < inner.rowStart[line + 1]; ++r)
      {
        std::fill(row + inner.runs[r].x0, row + inner.runs[r].x1 + 1, static_cast<OutputPixelType>(InnerLabel));
      }
    }
  };
  MultiThreaderBase * threader = this->GetMultiThreader();
  threader->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  threader->ParallelizeArray(
    0, c2, [&](SizeValueType k) { write(k); }, nullptr);
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::GenerateData()
{
  const std::string who = "RegionMarkingFilter";
  m_NumberOfObjectVoxels = 0;
  m_NumberOfInnerVoxels = 0;
  m_NumberOfObjectComponents = 0;
  m_NumberOfInnerComponents = 0;
  m_NumberOfRemovedObjectComponents = 0;
  m_NumberOfRemovedInnerComponents = 0;
  m_NumberOfRemovedObjectVoxels = 0;
  m_NumberOfRemovedInnerVoxels = 0;
  m_NumberOfHullPlanes = 0;
  this->ProgressOrAbort(0.0);

  if (!(m_MinimumComponentVolume >= 0.0))
  {
    itkExceptionMacro("The minimum component volume must be a number >= 0 mm^3, not " << m_MinimumComponentVolume
                                                                                      << ".");
  }
  // 1. Checks, the object's label and bounding box.
  const TInputImage * input = this->GetInput();
  this->GetMultiThreader()->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  const auto scan = SMSMScanSegmentation(
    input,
    m_InputObjectLabel,
    who,
    [&](double fraction) { this->ProgressOrAbort(0.1 * fraction); },
    this->GetMultiThreader());
  const typename TInputImage::RegionType region = input->GetLargestPossibleRegion();
  for (unsigned int d = 0; d < 3; ++d)
  {
    m_Size[d] = region.GetSize(d);
    m_CropStart[d] = scan.lower[d] > 0 ? scan.lower[d] - 1 : 0;
    m_CropSize[d] = std::min<SizeValueType>(m_Size[d] - 1, scan.upper[d] + 1) - m_CropStart[d] + 1;
  }
  m_CropTotal = m_CropSize[0] * m_CropSize[1] * m_CropSize[2];
  if (m_CropTotal >= static_cast<SizeValueType>(std::numeric_limits<std::uint32_t>::max()))
  {
    itkExceptionMacro("The object's bounding box has " << m_CropTotal
                                                       << " voxels; region marking handles up to about 4 * 10^9 "
                                                          "voxels. Crop or resample the segmentation.");
  }
  {
    typename TOutputImage::IndexType labelledStart = region.GetIndex();
    typename TOutputImage::SizeType  labelledSize;
    for (unsigned int d = 0; d < 3; ++d)
    {
      labelledStart[d] += static_cast<IndexValueType>(m_CropStart[d]);
      labelledSize[d] = m_CropSize[d];
    }
    m_LabelledRegion = typename TOutputImage::RegionType(labelledStart, labelledSize);
  }
  const auto & spacing = input->GetSpacing();
  m_VoxelVolume = spacing[0] * spacing[1] * spacing[2];
  TOutputImage * output = this->GetOutput();
  output->SetBufferedRegion(output->GetRequestedRegion());
  if (output->GetBufferedRegion() != region)
  {
    itkExceptionMacro("Internal error: the output region " << output->GetBufferedRegion()
                                                           << " differs from the input region " << region);
  }

  // The object's runs in the crop.
  RunList object;
  this->ExtractObjectRuns(input, scan.label, object, 0.3);
  // 2. Object specks go first: they must neither shape the hull nor leave holes in a filled region.
  const ComponentCount objectCount = this->RemoveSmallComponents(object, 0.4);
  m_NumberOfObjectComponents = objectCount.kept;
  m_NumberOfRemovedObjectComponents = objectCount.removed;
  m_NumberOfRemovedObjectVoxels = objectCount.removedVoxels;
  if (objectCount.kept == 0)
  {
    itkExceptionMacro("every object component is smaller than the minimum component volume ("
                      << m_MinimumComponentVolume << " mm^3; the largest has "
                      << static_cast<double>(objectCount.largestVoxels) * m_VoxelVolume
                      << " mm^3), so nothing is left; lower SetMinimumComponentVolume / --min-component.");
  }
  // 3. The inner region.
  RunList inner;
  inner.rowStart.assign(m_CropSize[1] * m_CropSize[2] + 1, 0);
  switch (m_InnerRegionMethod)
  {
    case InnerRegionEnum::None:
      break;
    case InnerRegionEnum::Fill:
      this->MarkFilledRegion(object, inner);
      break;
    case InnerRegionEnum::Hull:
      this->MarkHullRegion(object, inner, input);
      break;
  }
  this->ProgressOrAbort(0.7);
  // 4. Inner specks.
  if (m_InnerRegionMethod != InnerRegionEnum::None)
  {
    const ComponentCount innerCount = this->RemoveSmallComponents(inner, 0.9);
    m_NumberOfInnerComponents = innerCount.kept;
    m_NumberOfRemovedInnerComponents = innerCount.removed;
    m_NumberOfRemovedInnerVoxels = innerCount.removedVoxels;
  }
  m_NumberOfObjectVoxels = object.Voxels();
  m_NumberOfInnerVoxels = inner.Voxels();
  this->ProgressOrAbort(0.9);
  this->WriteOutput(object, inner);
  this->UpdateProgress(1.0f);
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "InputObjectLabel: " << m_InputObjectLabel << std::endl;
  os << indent << "InnerRegionMethod: " << m_InnerRegionMethod << std::endl;
  os << indent << "MinimumComponentVolume: " << m_MinimumComponentVolume << " mm^3" << std::endl;
  os << indent << "FullyConnected: " << (m_FullyConnected ? "On" : "Off") << std::endl;
  os << indent << "NumberOfObjectVoxels: " << m_NumberOfObjectVoxels << std::endl;
  os << indent << "NumberOfInnerVoxels: " << m_NumberOfInnerVoxels << std::endl;
  os << indent << "NumberOfObjectComponents: " << m_NumberOfObjectComponents << std::endl;
  os << indent << "NumberOfInnerComponents: " << m_NumberOfInnerComponents << std::endl;
  os << indent << "NumberOfRemovedObjectComponents: " << m_NumberOfRemovedObjectComponents << std::endl;
  os << indent << "NumberOfRemovedInnerComponents: " << m_NumberOfRemovedInnerComponents << std::endl;
  os << indent << "NumberOfRemovedObjectVoxels: " << m_NumberOfRemovedObjectVoxels << std::endl;
  os << indent << "NumberOfRemovedInnerVoxels: " << m_NumberOfRemovedInnerVoxels << std::endl;
  os << indent << "NumberOfHullPlanes: " << m_NumberOfHullPlanes << std::endl;
  os << indent << "VoxelVolume: " << m_VoxelVolume << " mm^3" << std::endl;
  os << indent << "Size: " << m_Size[0] << " " << m_Size[1] << " " << m_Size[2] << std::endl;
  os << indent << "CropStart: " << m_CropStart[0] << " " << m_CropStart[1] << " " << m_CropStart[2] << std::endl;
  os << indent << "CropSize: " << m_CropSize[0] << " " << m_CropSize[1] << " " << m_CropSize[2] << std::endl;
  os << indent << "CropTotal: " << m_CropTotal << std::endl;
  os << indent << "LabelledRegion: " << m_LabelledRegion << std::endl;
}

} // end namespace itk

#endif
