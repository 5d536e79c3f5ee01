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
  const SizeValueType n0 = m_Size[0];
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
  SizeValueType              jMin = s1 + c1, jMax = 0, kMin = s2 + c2, kMax = 0;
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
      jMin = std::min(jMin, s1 + j);
      jMax = std::max(jMax, s1 + j);
      kMin = std::min(kMin, s2 + k);
      kMax = std::max(kMax, s2 + k);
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
  // The hull's facet planes in space {n, c} (unit outward normal; inside n.x <= c). The hull is computed
  // exactly on the crop's grid positions (the map to space is affine, so it maps the hull of the positions onto
  // the hull of the voxel centres), each plane then mapped to space: a crop plane n.g <= c with g = G - start -
  // cropStart for the grid position G = m^-1 (x - origin) is N.x <= c + n.(start + cropStart) + N.origin with
  // N = m^-T n. Crops of 2^20 voxels or more along an axis (outside the exact hull's range) use the
  // triangulation hull of the voxel centres.
  int                                dimension = -1;
  std::vector<std::array<double, 4>> planes;
  constexpr SizeValueType            exactLimit = SizeValueType{ 1 } << 20;
  if (c0 < exactLimit && c1 < exactLimit && c2 < exactLimit)
  {
    const SMSMGridConvexHull3D gridHull = SMSMComputeGridConvexHull3D(gridPoints);
    dimension = gridHull.dimension;
    // m^-1 by cofactors (m is invertible: direction cosines times positive spacings).
    const double determinant = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                               m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    std::array<std::array<double, 3>, 3> inverse{};
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int c = 0; c < 3; ++c)
      {
        // inverse[r][c] = cofactor of m[c][r] / det.
        const unsigned int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1i = (r + 1) % 3, c2i = (r + 2) % 3;
        inverse[r][c] = (m[r1][c1i] * m[r2][c2i] - m[r1][c2i] * m[r2][c1i]) / determinant;
      }
    }
    const double shift[3] = { static_cast<double>(start[0]) + static_cast<double>(s0),
                              static_cast<double>(start[1]) + static_cast<double>(s1),
                              static_cast<double>(start[2]) + static_cast<double>(s2) };
    planes.reserve(gridHull.planes.size());
    for (const auto & q : gridHull.planes)
    {
      const double          n[3] = { static_cast<double>(q[0]), static_cast<double>(q[1]), static_cast<double>(q[2]) };
      std::array<double, 3> normal{};
      for (unsigned int r = 0; r < 3; ++r)
      {
        normal[r] = inverse[0][r] * n[0] + inverse[1][r] * n[1] + inverse[2][r] * n[2];
      }
      const double offset = static_cast<double>(q[3]) + n[0] * shift[0] + n[1] * shift[1] + n[2] * shift[2] +
                            normal[0] * origin[0] + normal[1] * origin[1] + normal[2] * origin[2];
      const double length = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
      planes.push_back({ normal[0] / length, normal[1] / length, normal[2] / length, offset / length });
    }
  }
  else
  {
    std::vector<std::array<double, 3>> points;
    points.reserve(gridPoints.size());
    for (const auto & g : gridPoints)
    {
      points.push_back(centre(static_cast<double>(s0 + static_cast<SizeValueType>(g[0])),
                              static_cast<double>(s1 + static_cast<SizeValueType>(g[1])),
                              static_cast<double>(s2 + static_cast<SizeValueType>(g[2]))));
    }
    SMSMConvexHull3D triangulationHull = SMSMComputeConvexHull3D(points);
    dimension = triangulationHull.dimension;
    planes = std::move(triangulationHull.planes);
  }
  m_NumberOfHullPlanes = planes.size();
  this->ProgressOrAbort(0.6);
  if (dimension < 3 || planes.empty())
  {
    inner.runs.clear();
    inner.rowStart.assign(c1 * c2 + 1, 0);
    return; // A flat (or thinner) object encloses no volume.
  }

  // Each line of voxels along the first index axis, p(t) = p0 + t d (t: first index), is inside the hull for
  // t in the intersection of the intervals n.(p0 + t d) <= c + tolerance over all facet planes. The hull of
  // voxel centres lies within the object's lines [jMin, jMax] x [kMin, kMax] (j and k are affine in space),
  // and within the crop along the first axis.
  const double                       tolerance = 1e-6 * std::min({ spacing[0], spacing[1], spacing[2] });
  const std::array<double, 3>        d{ m[0][0], m[1][0], m[2][0] };
  std::vector<std::array<double, 2>> planeDirection(planes.size()); // {n.d, c + tolerance}
  for (std::size_t p = 0; p < planes.size(); ++p)
  {
    const auto & q = planes[p];
    planeDirection[p] = { q[0] * d[0] + q[1] * d[1] + q[2] * d[2], q[3] + tolerance };
  }
  const double      parallel = 1e-12 * spacing[0];
  std::atomic<bool> stopped{ false };
  // Per crop line the crop positions [first, last] inside the hull (empty: first > last).
  std::vector<std::array<std::uint32_t, 2>> intervals(c1 * c2, { { 1, 0 } });
  // A line's interval is [max(0, max of the bounds b/a of the planes with a < 0), min(n0 - 1, min of the bounds of
  // the planes with a > 0)], empty when a plane parallel to the line has b < 0; every bound is computed as
  // (c + tolerance - n.p0) / (n.d). Most planes can be left out of the min and the max without changing them,
  // so that the lines evaluate few planes, with that same arithmetic: the intervals are exactly those of all
  // planes. Each plane's bound is affine in the line's (j, k): about alpha + beta j + gamma k. Over a box of lines
  // it lies between the values at the box's corners, widened by a margin far above the rounding of either
  // evaluation (1e-9 relative to every term; rounding is about 1e-16): [lower, upper]. A plane whose lower
  // exceeds the smallest upper of the planes with a > 0 never sets a line's minimum (and likewise for the
  // maximum); when the smallest upper of the box is below the largest lower, no line of the box meets the hull.
  // A line evaluates the remaining planes with a > 0 in increasing order of lower and stops once lower exceeds
  // its minimum so far (the bounds that follow are larger), and likewise for a < 0.
  const std::size_t numberOfPlanes = planes.size();
  struct Affine
  {
    double alpha, beta, gamma, margin;
  };
  std::vector<Affine>         affine(numberOfPlanes, Affine{ 0.0, 0.0, 0.0, 0.0 });
  const std::array<double, 3> corner00 = centre(0.0, 0.0, 0.0);
  const std::array<double, 3> stepJ{ m[0][1], m[1][1], m[2][1] };
  const std::array<double, 3> stepK{ m[0][2], m[1][2], m[2][2] };
  {
    // Per coordinate, a bound of every term of a line start origin + m (start + (0, j, k)) over the lines
    // [jMin, jMax] x [kMin, kMax]: the scale of its rounding.
    const double          largestIndex[3] = { std::abs(static_cast<double>(start[0])),
                                              std::max(std::abs(static_cast<double>(start[1]) + static_cast<double>(jMin)),
                                              std::abs(static_cast<double>(start[1]) + static_cast<double>(jMax))),
                                              std::max(std::abs(static_cast<double>(start[2]) + static_cast<double>(kMin)),
                                              std::abs(static_cast<double>(start[2]) + static_cast<double>(kMax))) };
    std::array<double, 3> largest{ 0.0, 0.0, 0.0 };
    for (unsigned int r = 0; r < 3; ++r)
    {
      largest[r] = std::abs(origin[r]);
      for (unsigned int c = 0; c < 3; ++c)
      {
        largest[r] += std::abs(m[r][c]) * largestIndex[c];
      }
    }
    for (std::size_t p = 0; p < numberOfPlanes; ++p)
    {
      const double a = planeDirection[p][0];
      if (std::abs(a) <= parallel)
      {
        continue;
      }
      const auto & q = planes[p];
      Affine &     f = affine[p];
      f.alpha = (planeDirection[p][1] - (q[0] * corner00[0] + q[1] * corner00[1] + q[2] * corner00[2])) / a;
      f.beta = -(q[0] * stepJ[0] + q[1] * stepJ[1] + q[2] * stepJ[2]) / a;
      f.gamma = -(q[0] * stepK[0] + q[1] * stepK[1] + q[2] * stepK[2]) / a;
      const double scale = std::abs(planeDirection[p][1]) + std::abs(q[0] * corner00[0]) +
                           std::abs(q[1] * corner00[1]) + std::abs(q[2] * corner00[2]) + std::abs(q[0]) * largest[0] +
                           std::abs(q[1]) * largest[1] + std::abs(q[2]) * largest[2];
      double largestBound = 0.0;
      for (const SizeValueType j : { jMin, jMax })
      {
        for (const SizeValueType k : { kMin, kMax })
        {
          largestBound = std::max(
            largestBound, std::abs(f.alpha + f.beta * static_cast<double>(j) + f.gamma * static_cast<double>(k)));
        }
      }
      f.margin = 1e-9 * ((scale + 1.0) / std::abs(a) + largestBound + 1.0);
    }
  }
  // A candidate plane of a box of lines: its lower (a > 0) or upper (a < 0) in the box, and its index.
  struct Candidate
  {
    double        key;
    std::uint32_t plane;
  };
  struct Candidates
  {
    std::vector<Candidate>     upperBounds; // a > 0, by increasing lower
    std::vector<Candidate>     lowerBounds; // a < 0, by decreasing upper
    std::vector<std::uint32_t> parallelPlanes;
    std::vector<double>        lower, upper; // of `from`, scratch
  };
  // The candidates of the box [j0, j1] x [k0, k1] among the planes `from`; false when no line of the box meets
  // the hull.
  const auto cull = [&](const std::vector<std::uint32_t> & from,
                        SizeValueType                      j0,
                        SizeValueType                      j1,
                        SizeValueType                      k0,
                        SizeValueType                      k1,
                        Candidates &                       to) {
    double upperLimit = static_cast<double>(n0 - 1);
    double lowerLimit = 0.0;
    to.lower.resize(from.size());
    to.upper.resize(from.size());
    const double dj0 = static_cast<double>(j0), dj1 = static_cast<double>(j1);
    const double dk0 = static_cast<double>(k0), dk1 = static_cast<double>(k1);
    for (std::size_t c = 0; c < from.size(); ++c)
    {
      const std::uint32_t p = from[c];
      const double        a = planeDirection[p][0];
      if (std::abs(a) <= parallel)
      {
        continue;
      }
      const Affine & f = affine[p];
      const double   bj0 = f.beta * dj0, bj1 = f.beta * dj1, gk0 = f.gamma * dk0, gk1 = f.gamma * dk1;
      to.lower[c] = f.alpha + std::min(bj0, bj1) + std::min(gk0, gk1) - f.margin;
      to.upper[c] = f.alpha + std::max(bj0, bj1) + std::max(gk0, gk1) + f.margin;
      if (a > 0.0)
      {
        upperLimit = std::min(upperLimit, to.upper[c]);
      }
      else
      {
        lowerLimit = std::max(lowerLimit, to.lower[c]);
      }
    }
    to.upperBounds.clear();
    to.lowerBounds.clear();
    to.parallelPlanes.clear();
    if (upperLimit < lowerLimit)
    {
      // Every line of the box has tMax <= upperLimit < lowerLimit <= tMin: all are outside the hull.
      return false;
    }
    for (std::size_t c = 0; c < from.size(); ++c)
    {
      const std::uint32_t p = from[c];
      const double        a = planeDirection[p][0];
      if (std::abs(a) <= parallel)
      {
        to.parallelPlanes.push_back(p);
      }
      else if (a > 0.0 && to.lower[c] <= upperLimit)
      {
        to.upperBounds.push_back({ to.lower[c], p });
      }
      else if (a < 0.0 && to.upper[c] >= lowerLimit)
      {
        to.lowerBounds.push_back({ to.upper[c], p });
      }
    }
    return true;
  };
  const auto planesOf = [](const Candidates & c, std::vector<std::uint32_t> & planes) {
    planes.clear();
    planes.insert(planes.end(), c.parallelPlanes.begin(), c.parallelPlanes.end());
    for (const Candidate & u : c.upperBounds)
    {
      planes.push_back(u.plane);
    }
    for (const Candidate & l : c.lowerBounds)
    {
      planes.push_back(l.plane);
    }
  };
  // The interval of every line of [jFirst, jLast] x [kFirst, kLast] from the candidates of that box.
  const auto markLines =
    [&](Candidates & c, SizeValueType jFirst, SizeValueType jLast, SizeValueType kFirst, SizeValueType kLast) {
      std::sort(c.upperBounds.begin(), c.upperBounds.end(), [](const Candidate & x, const Candidate & y) {
        return x.key < y.key || (x.key == y.key && x.plane < y.plane);
      });
      std::sort(c.lowerBounds.begin(), c.lowerBounds.end(), [](const Candidate & x, const Candidate & y) {
        return x.key > y.key || (x.key == y.key && x.plane < y.plane);
      });
      for (SizeValueType k = kFirst; k <= kLast; ++k)
      {
        for (SizeValueType j = jFirst; j <= jLast; ++j)
        {
          const std::array<double, 3> p0 = centre(0.0, static_cast<double>(j), static_cast<double>(k));
          const auto                  boundOf = [&](std::uint32_t p) {
            const auto & q = planes[p];
            return planeDirection[p][1] - (q[0] * p0[0] + q[1] * p0[1] + q[2] * p0[2]);
          };
          bool outside = false;
          for (const std::uint32_t p : c.parallelPlanes)
          {
            outside = outside || boundOf(p) < 0.0; // The line runs outside this plane.
          }
          if (outside)
          {
            continue;
          }
          double tMax = static_cast<double>(n0 - 1);
          for (const Candidate & u : c.upperBounds)
          {
            if (u.key > tMax)
            {
              break;
            }
            tMax = std::min(tMax, boundOf(u.plane) / planeDirection[u.plane][0]);
          }
          if (tMax < 0.0)
          {
            continue;
          }
          double tMin = 0.0;
          for (const Candidate & l : c.lowerBounds)
          {
            if (l.key < tMin || tMin > tMax)
            {
              break;
            }
            tMin = std::max(tMin, boundOf(l.plane) / planeDirection[l.plane][0]);
          }
          if (!(tMin <= tMax))
          {
            continue;
          }
          const auto first = std::max<SizeValueType>(s0, static_cast<SizeValueType>(std::ceil(tMin)));
          const auto last =
            std::min<SizeValueType>({ n0 - 1, s0 + c0 - 1, static_cast<SizeValueType>(std::floor(tMax)) });
          if (first <= last)
          {
            intervals[(j - s1) + c1 * (k - s2)] = { static_cast<std::uint32_t>(first - s0),
                                                    static_cast<std::uint32_t>(last - s0) };
          }
        }
      }
    };
  std::vector<std::uint32_t> allPlanes(numberOfPlanes);
  for (std::size_t p = 0; p < numberOfPlanes; ++p)
  {
    allPlanes[p] = static_cast<std::uint32_t>(p);
  }
  // Three levels of boxes of lines (j, k): the planes are culled for each top box of topLines x topLines lines
  // (first, for all top boxes), then from those for each of its blocks of blockLines x blockLines lines (in
  // parallel), then from those for each sub-block of subLines x subLines lines, whose lines are marked. Blocks
  // write disjoint lines, so the result does not depend on the number of threads.
  constexpr SizeValueType                 topLines = 64;
  constexpr SizeValueType                 blockLines = 16;
  constexpr SizeValueType                 subLines = 4;
  const SizeValueType                     jTops = (jMax - jMin) / topLines + 1;
  const SizeValueType                     kTops = (kMax - kMin) / topLines + 1;
  std::vector<char>                       topMeets(jTops * kTops, 0);
  std::vector<std::vector<std::uint32_t>> topPlanes(jTops * kTops);
  {
    Candidates topCandidates;
    for (SizeValueType top = 0; top < jTops * kTops; ++top)
    {
      const SizeValueType j0 = jMin + (top % jTops) * topLines;
      const SizeValueType k0 = kMin + (top / jTops) * topLines;
      if (cull(allPlanes, j0, std::min(jMax, j0 + topLines - 1), k0, std::min(kMax, k0 + topLines - 1), topCandidates))
      {
        topMeets[top] = 1;
        planesOf(topCandidates, topPlanes[top]);
      }
    }
  }
  const SizeValueType jBlocks = (jMax - jMin) / blockLines + 1;
  const SizeValueType kBlocks = (kMax - kMin) / blockLines + 1;
  const auto          markBlock = [&](SizeValueType block) {
    if (stopped.load(std::memory_order_relaxed) || this->GetAbortGenerateData())
    {
      stopped = true;
      return;
    }
    const SizeValueType jBlock = jMin + (block % jBlocks) * blockLines;
    const SizeValueType kBlock = kMin + (block / jBlocks) * blockLines;
    const SizeValueType top = (jBlock - jMin) / topLines + jTops * ((kBlock - kMin) / topLines);
    if (!topMeets[top])
    {
      return;
    }
    const SizeValueType        jBlockLast = std::min(jMax, jBlock + blockLines - 1);
    const SizeValueType        kBlockLast = std::min(kMax, kBlock + blockLines - 1);
    Candidates                 blockCandidates, candidates;
    std::vector<std::uint32_t> blockPlanes;
    if (!cull(topPlanes[top], jBlock, jBlockLast, kBlock, kBlockLast, blockCandidates))
    {
      return;
    }
    planesOf(blockCandidates, blockPlanes);
    for (SizeValueType kSub = kBlock; kSub <= kBlockLast; kSub += subLines)
    {
      for (SizeValueType jSub = jBlock; jSub <= jBlockLast; jSub += subLines)
      {
        const SizeValueType jLast = std::min(jBlockLast, jSub + subLines - 1);
        const SizeValueType kLast = std::min(kBlockLast, kSub + subLines - 1);
        if (cull(blockPlanes, jSub, jLast, kSub, kLast, candidates))
        {
          markLines(candidates, jSub, jLast, kSub, kLast);
        }
      }
    }
  };
  this->GetMultiThreader()->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  this->GetMultiThreader()->ParallelizeArray(
    0, jBlocks * kBlocks, [&](SizeValueType block) { markBlock(block); }, nullptr);
  SMSMThrowIfAborted(this);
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
