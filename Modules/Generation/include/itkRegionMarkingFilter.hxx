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
/** A run of equal voxels along the first axis of one grid line: first and last position (inclusive). */
struct Run
{
  std::uint32_t x0;
  std::uint32_t x1;
};

/** Connected components of the voxels equal to one value, as runs joined by a union-find. */
struct RunComponents
{
  std::vector<Run>           runs;
  std::vector<std::size_t>   rowStart; // first run of line j + size[1] * k; one entry more than lines
  std::vector<std::uint32_t> root;     // per run: the smallest run index of its component
};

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

/** Components of the voxels equal to `value` in a dense grid (memory order, first index fastest), face
 * connected or (fullyConnected) 26-connected. `perSlice(fraction)` is called after every slice of each of the
 * two passes (runs, then joins); it may throw to stop. */
template <typename TPerSlice>
RunComponents
FindComponents(const std::uint8_t * labels,
               const std::size_t    size[3],
               std::uint8_t         value,
               bool                 fullyConnected,
               TPerSlice &&         perSlice)
{
  const std::size_t n0 = size[0];
  const std::size_t n1 = size[1];
  const std::size_t n2 = size[2];
  RunComponents     c;
  c.rowStart.assign(n1 * n2 + 1, 0);
  for (std::size_t k = 0; k < n2; ++k)
  {
    for (std::size_t j = 0; j < n1; ++j)
    {
      const std::size_t    row = j + n1 * k;
      const std::uint8_t * line = labels + n0 * row;
      c.rowStart[row] = c.runs.size();
      for (std::size_t i = 0; i < n0;)
      {
        if (line[i] != value)
        {
          ++i;
          continue;
        }
        const std::size_t i0 = i;
        while (i < n0 && line[i] == value)
        {
          ++i;
        }
        c.runs.push_back({ static_cast<std::uint32_t>(i0), static_cast<std::uint32_t>(i - 1) });
      }
    }
    perSlice(0.5 * static_cast<double>(k + 1) / static_cast<double>(n2));
  }
  c.rowStart[n1 * n2] = c.runs.size();

  // Join overlapping runs of neighbouring lines: the lines before this one in (j, k) order, so every pair of
  // neighbouring lines is met once. 26-connectivity also joins runs that touch diagonally (gap 1).
  std::vector<std::uint32_t> & parent = c.root;
  parent.resize(c.runs.size());
  for (std::size_t r = 0; r < parent.size(); ++r)
  {
    parent[r] = static_cast<std::uint32_t>(r);
  }
  const std::uint32_t gap = fullyConnected ? 1 : 0;
  const auto          join = [&](std::size_t a, std::size_t b) {
    std::size_t       i = c.rowStart[a];
    std::size_t       j = c.rowStart[b];
    const std::size_t iEnd = c.rowStart[a + 1];
    const std::size_t jEnd = c.rowStart[b + 1];
    while (i < iEnd && j < jEnd)
    {
      const Run & p = c.runs[i];
      const Run & q = c.runs[j];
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
    perSlice(0.5 + 0.5 * static_cast<double>(k + 1) / static_cast<double>(n2));
  }
  for (std::size_t r = 0; r < parent.size(); ++r)
  {
    parent[r] = FindRoot(parent, static_cast<std::uint32_t>(r));
  }
  return c;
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
RegionMarkingFilter<TInputImage, TOutputImage>::RemoveSmallComponents(std::uint8_t * labels,
                                                                      std::uint8_t   label,
                                                                      double         progressStart,
                                                                      double         progressEnd) -> ComponentCount
{
  ComponentCount count;
  double         reported = progressStart;
  const auto     perSlice = [&](double fraction) {
    const double p = progressStart + (progressEnd - progressStart) * fraction;
    if (p >= reported + 0.02 || fraction >= 1.0)
    {
      reported = p;
      this->ProgressOrAbort(p);
    }
    else
    {
      SMSMThrowIfAborted(this);
    }
  };
  const RegionMarkingDetail::RunComponents components =
    RegionMarkingDetail::FindComponents(labels, m_CropSize, label, m_FullyConnected, perSlice);
  const std::size_t          numberOfRuns = components.runs.size();
  std::vector<SizeValueType> voxels(numberOfRuns, 0);
  for (std::size_t r = 0; r < numberOfRuns; ++r)
  {
    voxels[components.root[r]] += components.runs[r].x1 - components.runs[r].x0 + 1;
  }
  const double      voxelVolume = m_VoxelVolume;
  const double      minimumVolume = m_MinimumComponentVolume;
  std::vector<bool> removed(numberOfRuns, false);
  for (std::size_t r = 0; r < numberOfRuns; ++r)
  {
    if (components.root[r] != r)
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
    const std::size_t lines = m_CropSize[1] * m_CropSize[2];
    for (std::size_t line = 0; line < lines; ++line)
    {
      for (std::size_t r = components.rowStart[line]; r < components.rowStart[line + 1]; ++r)
      {
        if (removed[components.root[r]])
        {
          const RegionMarkingDetail::Run & run = components.runs[r];
          std::fill(labels + m_CropSize[0] * line + run.x0,
                    labels + m_CropSize[0] * line + run.x1 + 1,
                    static_cast<std::uint8_t>(BackgroundLabel));
        }
      }
    }
  }
  return count;
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::MarkFilledRegion(std::uint8_t * labels)
{
  // Background components (face connectivity) of the crop; those that touch the crop's border reach the image
  // border (outside the crop all is background), the others are enclosed: inner.
  const SizeValueType                      n0 = m_CropSize[0];
  const SizeValueType                      n1 = m_CropSize[1];
  const SizeValueType                      n2 = m_CropSize[2];
  const auto                               background = static_cast<std::uint8_t>(BackgroundLabel);
  const RegionMarkingDetail::RunComponents components = RegionMarkingDetail::FindComponents(
    labels, m_CropSize, background, false, [this](double) { SMSMThrowIfAborted(this); });
  const std::size_t numberOfRuns = components.runs.size();
  std::vector<bool> outside(numberOfRuns, false);
  const std::size_t lines = n1 * n2;
  for (std::size_t line = 0; line < lines; ++line)
  {
    const SizeValueType j = line % n1;
    const SizeValueType k = line / n1;
    const bool          borderLine = (k == 0 || k + 1 == n2 || j == 0 || j + 1 == n1);
    for (std::size_t r = components.rowStart[line]; r < components.rowStart[line + 1]; ++r)
    {
      const RegionMarkingDetail::Run & run = components.runs[r];
      if (borderLine || run.x0 == 0 || run.x1 + 1 == n0)
      {
        outside[components.root[r]] = true;
      }
    }
  }
  SMSMThrowIfAborted(this);
  for (std::size_t line = 0; line < lines; ++line)
  {
    for (std::size_t r = components.rowStart[line]; r < components.rowStart[line + 1]; ++r)
    {
      if (!outside[components.root[r]])
      {
        const RegionMarkingDetail::Run & run = components.runs[r];
        std::fill(labels + n0 * line + run.x0, labels + n0 * line + run.x1 + 1, static_cast<std::uint8_t>(InnerLabel));
      }
    }
  }
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::MarkHullRegion(std::uint8_t * labels, const ImageBase<3> * geometry)
{
  const SizeValueType n0 = m_Size[0];
  const auto          object = static_cast<std::uint8_t>(ObjectLabel);
  const auto          background = static_cast<std::uint8_t>(BackgroundLabel);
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
  // (all object voxels lie in the crop), and of those only the vertices of each slice's 2D hull count: a point
  // inside (or on an edge of) its slice's hull is a convex combination of that slice's other points, so it is
  // no vertex of the 3D hull, and leaving it out gives the same hull. The 2D hulls are computed exactly, on
  // the integer grid positions (the map to space is affine: it keeps convex combinations). j and k below
  // are image positions.
  std::vector<std::array<double, 3>> points;
  SizeValueType                      jMin = s1 + c1, jMax = 0, kMin = s2 + c2, kMax = 0;
  using GridPoint = std::array<std::int64_t, 2>; // (j, i) in the crop
  std::vector<GridPoint> slicePoints;
  std::vector<GridPoint> chain;
  // > 0 when o -> a -> b turns counter-clockwise; exact for grid positions (|values| < 2^32).
  const auto turn = [](const GridPoint & o, const GridPoint & a, const GridPoint & b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  for (SizeValueType k = 0; k < c2; ++k)
  {
    slicePoints.clear();
    for (SizeValueType j = 0; j < c1; ++j)
    {
      const std::uint8_t * line = labels + this->CropIndex(0, j, k);
      SizeValueType        first = 0;
      while (first < c0 && line[first] != object)
      {
        ++first;
      }
      if (first == c0)
      {
        continue;
      }
      SizeValueType last = c0 - 1;
      while (line[last] != object)
      {
        --last;
      }
      slicePoints.push_back({ static_cast<std::int64_t>(j), static_cast<std::int64_t>(first) });
      if (last != first)
      {
        slicePoints.push_back({ static_cast<std::int64_t>(j), static_cast<std::int64_t>(last) });
      }
      jMin = std::min(jMin, s1 + j);
      jMax = std::max(jMax, s1 + j);
      kMin = std::min(kMin, s2 + k);
      kMax = std::max(kMax, s2 + k);
    }
    // Andrew's monotone chain on the points, already sorted by (j, i) and distinct; strict turns only, so
    // points on a hull edge are dropped.
    chain.clear();
    if (slicePoints.size() <= 2)
    {
      chain = slicePoints;
    }
    else
    {
      chain.resize(2 * slicePoints.size());
      std::size_t h = 0;
      for (std::size_t q = 0; q < slicePoints.size(); ++q)
      {
        while (h >= 2 && turn(chain[h - 2], chain[h - 1], slicePoints[q]) <= 0)
        {
          --h;
        }
        chain[h++] = slicePoints[q];
      }
      const std::size_t lowerSize = h + 1;
      for (std::size_t q = slicePoints.size() - 1; q-- > 0;)
      {
        while (h >= lowerSize && turn(chain[h - 2], chain[h - 1], slicePoints[q]) <= 0)
        {
          --h;
        }
        chain[h++] = slicePoints[q];
      }
      chain.resize(h - 1); // the last point repeats the first
    }
    for (const GridPoint & g : chain)
    {
      points.push_back(centre(static_cast<double>(s0 + static_cast<SizeValueType>(g[1])),
                              static_cast<double>(s1 + static_cast<SizeValueType>(g[0])),
                              static_cast<double>(s2 + k)));
    }
  }
  this->ProgressOrAbort(0.5);
  const SMSMConvexHull3D hull = SMSMComputeConvexHull3D(points);
  m_NumberOfHullPlanes = hull.planes.size();
  this->ProgressOrAbort(0.6);
  if (hull.dimension < 3 || hull.planes.empty())
  {
    return; // A flat (or thinner) object encloses no volume.
  }

  // Each line of voxels along the first index axis, p(t) = p0 + t d (t: first index), is inside the hull for
  // t in the intersection of the intervals n.(p0 + t d) <= c + tolerance over all facet planes. The hull of
  // voxel centres lies within the object's lines [jMin, jMax] x [kMin, kMax] (j and k are affine in space),
  // and within the crop along the first axis.
  const double                       tolerance = 1e-6 * std::min({ spacing[0], spacing[1], spacing[2] });
  const std::array<double, 3>        d{ m[0][0], m[1][0], m[2][0] };
  std::vector<std::array<double, 2>> planeDirection(hull.planes.size()); // {n.d, c + tolerance}
  for (std::size_t p = 0; p < hull.planes.size(); ++p)
  {
    const auto & q = hull.planes[p];
    planeDirection[p] = { q[0] * d[0] + q[1] * d[1] + q[2] * d[2], q[3] + tolerance };
  }
  const double      parallel = 1e-12 * spacing[0];
  std::atomic<bool> stopped{ false };
  // Blocks of blockLines x blockLines lines (j, k), in parallel; they write disjoint voxels, so the result does
  // not depend on the number of threads.
  constexpr SizeValueType blockLines = 16;
  const SizeValueType     jBlocks = (jMax - jMin) / blockLines + 1;
  const SizeValueType     kBlocks = (kMax - kMin) / blockLines + 1;
  const auto              markBlock = [&](SizeValueType block) {
    if (stopped.load(std::memory_order_relaxed) || this->GetAbortGenerateData())
    {
      stopped = true;
      return;
    }
    const SizeValueType jBlock = jMin + (block % jBlocks) * blockLines;
    const SizeValueType kBlock = kMin + (block / jBlocks) * blockLines;
    const SizeValueType jLast = std::min(jMax, jBlock + blockLines - 1);
    const SizeValueType kLast = std::min(kMax, kBlock + blockLines - 1);
    // The planes that can bound a line of the block: each plane's bound b/a is affine in (j, k), so over the
    // block it lies between its values at the block's four corner lines (up to rounding, covered by a wide
    // margin). A plane whose smallest bound in the block exceeds the largest value of the tightest upper bound
    // never sets the minimum (and likewise for lower bounds): the lines below evaluate only the other planes,
    // with the same arithmetic, so the intervals are exactly those of all planes.
    const std::size_t          numberOfPlanes = hull.planes.size();
    std::vector<std::uint32_t> candidates;
    std::vector<double>        lower(numberOfPlanes), upper(numberOfPlanes);
    const auto                 bound = [&](std::size_t p, const std::array<double, 3> & p0, double & scale) {
      const auto & q = hull.planes[p];
      scale = std::abs(planeDirection[p][1]) + std::abs(q[0] * p0[0]) + std::abs(q[1] * p0[1]) + std::abs(q[2] * p0[2]);
      return (planeDirection[p][1] - (q[0] * p0[0] + q[1] * p0[1] + q[2] * p0[2])) / planeDirection[p][0];
    };
    const std::array<std::array<double, 3>, 4> corners{
      { centre(0.0, static_cast<double>(jBlock), static_cast<double>(kBlock)),
        centre(0.0, static_cast<double>(jLast), static_cast<double>(kBlock)),
        centre(0.0, static_cast<double>(jBlock), static_cast<double>(kLast)),
        centre(0.0, static_cast<double>(jLast), static_cast<double>(kLast)) }
    };
    double upperLimit = static_cast<double>(n0 - 1);
    double lowerLimit = 0.0;
    for (std::size_t p = 0; p < numberOfPlanes; ++p)
    {
      const double a = planeDirection[p][0];
      if (std::abs(a) <= parallel)
      {
        continue;
      }
      double smallest = std::numeric_limits<double>::infinity();
      double largest = -std::numeric_limits<double>::infinity();
      double scale = 0.0;
      for (const auto & corner : corners)
      {
        double       cornerScale = 0.0;
        const double value = bound(p, corner, cornerScale);
        smallest = std::min(smallest, value);
        largest = std::max(largest, value);
        scale = std::max(scale, cornerScale);
      }
      const double margin =
        1e-9 * ((scale + 1.0) / std::abs(a) + std::max(std::abs(smallest), std::abs(largest)) + 1.0);
      lower[p] = smallest - margin;
      upper[p] = largest + margin;
      if (a > 0.0)
      {
        upperLimit = std::min(upperLimit, upper[p]);
      }
      else
      {
        lowerLimit = std::max(lowerLimit, lower[p]);
      }
    }
    for (std::size_t p = 0; p < numberOfPlanes; ++p)
    {
      const double a = planeDirection[p][0];
      if (std::abs(a) <= parallel || (a > 0.0 && lower[p] <= upperLimit) || (a < 0.0 && upper[p] >= lowerLimit))
      {
        candidates.push_back(static_cast<std::uint32_t>(p));
      }
    }
    for (SizeValueType k = kBlock; k <= kLast; ++k)
    {
      for (SizeValueType j = jBlock; j <= jLast; ++j)
      {
        const std::array<double, 3> p0 = centre(0.0, static_cast<double>(j), static_cast<double>(k));
        double                      tMin = 0.0;
        double                      tMax = static_cast<double>(n0 - 1);
        for (std::size_t c = 0; c < candidates.size() && tMin <= tMax; ++c)
        {
          const std::size_t p = candidates[c];
          const auto &      q = hull.planes[p];
          const double      a = planeDirection[p][0];
          const double      b = planeDirection[p][1] - (q[0] * p0[0] + q[1] * p0[1] + q[2] * p0[2]);
          if (std::abs(a) <= parallel)
          {
            if (b < 0.0)
            {
              tMax = -1.0; // The line runs outside this plane.
            }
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
        if (!(tMin <= tMax) || tMax < 0.0)
        {
          continue;
        }
        const auto first = std::max<SizeValueType>(s0, static_cast<SizeValueType>(std::ceil(tMin)));
        const auto last =
          std::min<SizeValueType>({ n0 - 1, s0 + c0 - 1, static_cast<SizeValueType>(std::floor(tMax)) });
        std::uint8_t * line = labels + this->CropIndex(0, j - s1, k - s2);
        for (SizeValueType i = first; i <= last; ++i)
        {
          if (line[i - s0] == background)
          {
            line[i - s0] = static_cast<std::uint8_t>(InnerLabel);
          }
        }
      }
    }
  };
  this->GetMultiThreader()->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  this->GetMultiThreader()->ParallelizeArray(
    0, jBlocks * kBlocks, [&](SizeValueType block) { markBlock(block); }, nullptr);
  SMSMThrowIfAborted(this);
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::GenerateData()
{
  using InputPixelType = typename TInputImage::PixelType;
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
  m_CropStride[0] = 1;
  m_CropStride[1] = m_CropSize[0];
  m_CropStride[2] = m_CropSize[0] * m_CropSize[1];
  m_CropTotal = m_CropStride[2] * m_CropSize[2];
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

  // The label buffer of the crop: 1 on the object, 0 elsewhere.
  std::vector<std::uint8_t> labels(m_CropTotal);
  {
    const auto objectValue = static_cast<InputPixelType>(scan.label); // a value of the image, so exact
    for (SizeValueType k = 0; k < m_CropSize[2]; ++k)
    {
      for (SizeValueType j = 0; j < m_CropSize[1]; ++j)
      {
        typename TInputImage::IndexType index = region.GetIndex();
        index[0] += static_cast<IndexValueType>(m_CropStart[0]);
        index[1] += static_cast<IndexValueType>(m_CropStart[1] + j);
        index[2] += static_cast<IndexValueType>(m_CropStart[2] + k);
        const InputPixelType * row = input->GetBufferPointer() + input->ComputeOffset(index);
        std::uint8_t *         out = labels.data() + this->CropIndex(0, j, k);
        for (SizeValueType i = 0; i < m_CropSize[0]; ++i)
        {
          out[i] = static_cast<std::uint8_t>(row[i] == objectValue);
        }
      }
      SMSMThrowIfAborted(this);
    }
  }
  this->ProgressOrAbort(0.1);
  // 2. Object specks go first: they must neither shape the hull nor leave holes in a filled region.
  const ComponentCount objectCount =
    this->RemoveSmallComponents(labels.data(), static_cast<std::uint8_t>(ObjectLabel), 0.1, 0.4);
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
  this->ProgressOrAbort(0.4);
  // 3. The inner region.
  switch (m_InnerRegionMethod)
  {
    case InnerRegionEnum::None:
      break;
    case InnerRegionEnum::Fill:
      this->MarkFilledRegion(labels.data());
      break;
    case InnerRegionEnum::Hull:
      this->MarkHullRegion(labels.data(), input);
      break;
  }
  this->ProgressOrAbort(0.7);
  // 4. Inner specks.
  if (m_InnerRegionMethod != InnerRegionEnum::None)
  {
    const ComponentCount innerCount =
      this->RemoveSmallComponents(labels.data(), static_cast<std::uint8_t>(InnerLabel), 0.7, 0.95);
    m_NumberOfInnerComponents = innerCount.kept;
    m_NumberOfRemovedInnerComponents = innerCount.removed;
    m_NumberOfRemovedInnerVoxels = innerCount.removedVoxels;
  }
  this->ProgressOrAbort(0.95);
  // The output: same grid as the input, background outside the crop; every voxel is written once, in memory
  // order.
  TOutputImage * output = this->GetOutput();
  output->SetBufferedRegion(output->GetRequestedRegion());
  if (output->GetBufferedRegion() != region)
  {
    itkExceptionMacro("Internal error: the output region " << output->GetBufferedRegion()
                                                           << " differs from the input region " << region);
  }
  SMSMAllocateUninitialised(output);
  OutputPixelType * out = output->GetBufferPointer();
  const auto        zero = static_cast<OutputPixelType>(BackgroundLabel);
  for (SizeValueType z = 0; z < m_Size[2]; ++z)
  {
    for (SizeValueType y = 0; y < m_Size[1]; ++y, out += m_Size[0])
    {
      if (z < m_CropStart[2] || z >= m_CropStart[2] + m_CropSize[2] || y < m_CropStart[1] ||
          y >= m_CropStart[1] + m_CropSize[1])
      {
        std::fill(out, out + m_Size[0], zero);
        continue;
      }
      const std::uint8_t * line = labels.data() + this->CropIndex(0, y - m_CropStart[1], z - m_CropStart[2]);
      std::fill(out, out + m_CropStart[0], zero);
      std::fill(out + m_CropStart[0] + m_CropSize[0], out + m_Size[0], zero);
      OutputPixelType * row = out + m_CropStart[0];
      SizeValueType     objectVoxels = 0;
      SizeValueType     innerVoxels = 0;
      for (SizeValueType i = 0; i < m_CropSize[0]; ++i)
      {
        const std::uint8_t l = line[i];
        row[i] = static_cast<OutputPixelType>(l);
        objectVoxels += (l == static_cast<std::uint8_t>(ObjectLabel));
        innerVoxels += (l == static_cast<std::uint8_t>(InnerLabel));
      }
      m_NumberOfObjectVoxels += objectVoxels;
      m_NumberOfInnerVoxels += innerVoxels;
    }
  }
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
  os << indent << "CropStride: " << m_CropStride[0] << " " << m_CropStride[1] << " " << m_CropStride[2] << std::endl;
  os << indent << "CropTotal: " << m_CropTotal << std::endl;
  os << indent << "LabelledRegion: " << m_LabelledRegion << std::endl;
}

} // end namespace itk

#endif
