/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSensorCentroidThinningFilter_hxx
#define itkSensorCentroidThinningFilter_hxx

#include "itkSensorCentroidThinningFilter.h"

#include "itkSMSMImageBuffer.h"
#include "itkSMSMUnionFind.h"

#include "itkMultiThreaderBase.h"
#include "itkSMSMAbort.h"
#include "itkSMSMPointLocator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <tuple>
#include <type_traits>

namespace itk
{

namespace SensorCentroidThinningDetail
{
inline std::string
ToText(double value)
{
  std::ostringstream os;
  os << std::setprecision(10) << value;
  return os.str();
}

/** The middle order statistics of t: the k0-th and k1-th smallest (from 0, k0 <= k1 <= k0 + 1) of the finite
 * values t(v) of `values`, exactly, reading the values twice and reordering nothing. Every t(v) must lie in
 * [lowest, highest]. The values are counted into buckets by a monotone (non-decreasing) map of t; the t of
 * the bucket holding the k0-th are copied out and selected from in the same way, in place, until few are
 * left (each round has fewer, as the smallest and the largest fall in different buckets). */
template <typename TValue, typename TTransform>
void
SelectMiddle(const std::vector<TValue> & values,
             double                      lowest,
             double                      highest,
             TTransform                  t,
             std::size_t                 k0,
             std::size_t                 k1,
             double &                    x0,
             double &                    x1)
{
  constexpr std::size_t    buckets = 4096;
  std::vector<std::size_t> counts(buckets);
  std::vector<double>      subset;
  std::size_t              before = 0; // values below the subset
  bool                     x1Known = k1 == k0;
  // One round over the values w of `source` with t(w) in [lo, hi]: counts them into buckets, copies those of
  // k0's bucket into `out` (which may be `source`'s storage: the i-th copied value replaces one already
  // read) and returns the smallest and largest copied; and finds k1 when it is in another bucket.
  const auto round = [&](auto &&     source,
                         std::size_t size,
                         auto &&     transform,
                         double      lo,
                         double      hi,
                         auto &&     store,
                         double &    subsetLow,
                         double &    subsetHigh) {
    const double scale = static_cast<double>(buckets - 1) / (hi - lo);
    const auto   bucketOf = [&](double x) {
      const double b = (x - lo) * scale;
      return b > 0.0 ? std::min(buckets - 1, static_cast<std::size_t>(b)) : std::size_t{ 0 };
    };
    std::fill(counts.begin(), counts.end(), 0);
    for (std::size_t i = 0; i < size; ++i)
    {
      ++counts[bucketOf(transform(source[i]))];
    }
    std::size_t b0 = 0;
    while (before + counts[b0] <= k0)
    {
      before += counts[b0];
      ++b0;
    }
    std::size_t b1 = b0;
    if (!x1Known && before + counts[b0] <= k1)
    {
      // k1 is the smallest of the next bucket that holds values.
      b1 = b0 + 1;
      while (counts[b1] == 0)
      {
        ++b1;
      }
    }
    double      above = std::numeric_limits<double>::infinity();
    std::size_t copied = 0;
    subsetLow = std::numeric_limits<double>::infinity();
    subsetHigh = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < size; ++i)
    {
      const double      x = transform(source[i]);
      const std::size_t b = bucketOf(x);
      if (b == b0)
      {
        store(copied++, x);
        subsetLow = std::min(subsetLow, x);
        subsetHigh = std::max(subsetHigh, x);
      }
      else if (b == b1)
      {
        above = std::min(above, x);
      }
    }
    if (b1 != b0)
    {
      x1 = above;
      x1Known = true;
    }
    return copied;
  };
  double low = 0.0;
  double high = 0.0;
  subset.reserve(64);
  const std::size_t first = round(
    values,
    values.size(),
    [&](const TValue & v) { return t(static_cast<double>(v)); },
    lowest,
    highest,
    [&](std::size_t, double x) { subset.push_back(x); },
    low,
    high);
  subset.resize(first);
  const auto identity = [](double x) { return x; };
  while (subset.size() > 64 && high > low)
  {
    const std::size_t kept = round(
      subset, subset.size(), identity, low, high, [&](std::size_t i, double x) { subset[i] = x; }, low, high);
    subset.resize(kept);
  }
  const auto at0 = subset.begin() + static_cast<std::ptrdiff_t>(k0 - before);
  std::nth_element(subset.begin(), at0, subset.end());
  x0 = *at0;
  if (!x1Known)
  {
    x1 = *std::min_element(at0 + 1, subset.end());
  }
}

/** The median of t(v) over the values (the mean of the two middle ones for an even count), exactly, with
 * every t(v) in [lowest, highest]; see SelectMiddle(). */
template <typename TValue, typename TTransform>
double
MedianOf(const std::vector<TValue> & values, double lowest, double highest, TTransform t)
{
  if (values.empty())
  {
    return 0.0;
  }
  if (!(highest > lowest))
  {
    return t(static_cast<double>(values.front()));
  }
  const std::size_t half = values.size() / 2;
  const std::size_t k0 = values.size() % 2 == 1 ? half : half - 1;
  double            x0 = 0.0;
  double            x1 = 0.0;
  SelectMiddle(values, lowest, highest, t, k0, half, x0, x1);
  return k0 == half ? x0 : 0.5 * (x0 + x1);
}

/** Median of finite values (the mean of the two middle values for an even count); may reorder the values. */
inline double
Median(std::vector<double> & values)
{
  if (values.empty())
  {
    return 0.0;
  }
  const std::size_t half = values.size() / 2;
  if (values.size() > 4096)
  {
    // The same order statistics, without reordering all values.
    const auto range = std::minmax_element(values.begin(), values.end());
    return MedianOf(values, *range.first, *range.second, [](double v) { return v; });
  }
  std::nth_element(values.begin(), values.begin() + half, values.end());
  const double upper = values[half];
  if (values.size() % 2 == 1)
  {
    return upper;
  }
  const double lower = *std::max_element(values.begin(), values.begin() + half);
  return 0.5 * (lower + upper);
}

/** A dense grid of cubic cells, at least `minimumCellSize` wide, over the bounding box of some points
 * (grown by a cell on every side); points outside are clamped into the border cells, which keeps
 * neighbour searches of radius <= minimumCellSize exact for query points inside the box. */
class CellGrid
{
public:
  using PointType = Point<double, 3>;
  CellGrid(const std::vector<PointType> & points, double minimumCellSize)
  {
    PointType lower = points.front();
    PointType upper = points.front();
    for (const PointType & p : points)
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        lower[d] = std::min(lower[d], p[d]);
        upper[d] = std::max(upper[d], p[d]);
      }
    }
    m_CellSize = minimumCellSize;
    // At most about 4 million cells.
    while (true)
    {
      double cellsTotal = 1.0;
      for (unsigned int d = 0; d < 3; ++d)
      {
        m_Lower[d] = lower[d] - m_CellSize;
        m_Size[d] = static_cast<std::int64_t>(std::floor((upper[d] - lower[d]) / m_CellSize)) + 3;
        cellsTotal *= static_cast<double>(m_Size[d]);
      }
      if (cellsTotal <= 4.0e6)
      {
        break;
      }
      m_CellSize *= 1.25;
    }
  }
  double
  GetCellSize() const
  {
    return m_CellSize;
  }
  std::size_t
  GetNumberOfCells() const
  {
    return static_cast<std::size_t>(m_Size[0] * m_Size[1] * m_Size[2]);
  }
  std::size_t
  LinearCell(const PointType & p) const
  {
    std::int64_t c[3];
    for (unsigned int d = 0; d < 3; ++d)
    {
      const double t = std::floor((p[d] - m_Lower[d]) / m_CellSize);
      c[d] = t < 0.0 ? 0 : std::min(m_Size[d] - 1, static_cast<std::int64_t>(t));
    }
    return static_cast<std::size_t>(c[0] + m_Size[0] * (c[1] + m_Size[1] * c[2]));
  }
  /** Which half of its cell (as clamped by LinearCell) a point is in along each axis, as a number 0..7. */
  unsigned int
  Octant(const PointType & p) const
  {
    unsigned int octant = 0;
    for (unsigned int d = 0; d < 3; ++d)
    {
      const double t = (p[d] - m_Lower[d]) / m_CellSize;
      const double c = std::floor(t);
      if (c >= 0.0 && c < static_cast<double>(m_Size[d]) && t - c >= 0.5)
      {
        octant |= 1u << d;
      }
    }
    return octant;
  }
  /** Calls visit(linear cell) for the (up to) 27 cells around a cell, in a fixed order. */
  template <typename TVisit>
  void
  ForEachNeighbourCell(std::size_t cell, TVisit visit) const
  {
    const auto         linear = static_cast<std::int64_t>(cell);
    const std::int64_t x = linear % m_Size[0];
    const std::int64_t y = (linear / m_Size[0]) % m_Size[1];
    const std::int64_t z = linear / (m_Size[0] * m_Size[1]);
    for (std::int64_t k = std::max<std::int64_t>(0, z - 1); k <= std::min(m_Size[2] - 1, z + 1); ++k)
    {
      for (std::int64_t j = std::max<std::int64_t>(0, y - 1); j <= std::min(m_Size[1] - 1, y + 1); ++j)
      {
        for (std::int64_t i = std::max<std::int64_t>(0, x - 1); i <= std::min(m_Size[0] - 1, x + 1); ++i)
        {
          visit(static_cast<std::size_t>(i + m_Size[0] * (j + m_Size[1] * k)));
        }
      }
    }
  }

private:
  double       m_CellSize{ 1.0 };
  double       m_Lower[3]{ 0.0, 0.0, 0.0 };
  std::int64_t m_Size[3]{ 1, 1, 1 };
};
/** Merges points closer than a merge distance, in index order, to their mean: point i (not merged yet) takes
 * every later point j not merged yet with squared distance < mergeDistance^2, summed in the order in which
 * SMSMPointLocator::ForEachWithinRadius (cells of the merge distance) visits them: cell z, y, x, then index.
 * The close points are found through a CellGrid when its cells are at least the merge distance wide (no
 * hashing), else with an SMSMPointLocator; the result is the same. Keeps its working memory between calls. */
class SensorMerger
{
public:
  using PointType = Point<double, 3>;
  /** Writes the merged points to `merged` and returns the number of points merged into others. */
  std::size_t
  Merge(const std::vector<PointType> & points,
        const CellGrid &               cells,
        double                         mergeDistance,
        std::vector<PointType> &       merged)
  {
    const std::size_t n = points.size();
    const bool        byCells = mergeDistance <= cells.GetCellSize();
    m_Cell.resize(n);
    for (std::size_t i = 0; i < n; ++i)
    {
      m_Cell[i] = cells.LinearCell(points[i]);
    }
    if (byCells)
    {
      // Counting sort into the cells: ascending index within a cell.
      m_CellStart.assign(cells.GetNumberOfCells() + 1, 0);
      for (std::size_t i = 0; i < n; ++i)
      {
        ++m_CellStart[m_Cell[i] + 1];
      }
      std::partial_sum(m_CellStart.begin(), m_CellStart.end(), m_CellStart.begin());
      m_Fill.assign(m_CellStart.begin(), m_CellStart.end() - 1);
      m_ByCell.resize(n);
      for (std::size_t i = 0; i < n; ++i)
      {
        m_ByCell[m_Fill[m_Cell[i]]++] = static_cast<std::uint32_t>(i);
      }
    }
    else
    {
      m_Locator.Build(points, mergeDistance);
    }
    m_Merged.assign(n, 0);
    merged.clear();
    std::size_t  merges = 0;
    const double mergeDistance2 = mergeDistance * mergeDistance;
    // The locator's cell of a coordinate, and its query range [x - distance, x + distance].
    const auto mergeCell = [mergeDistance](double x) {
      return static_cast<std::int64_t>(std::floor(x / mergeDistance));
    };
    for (std::size_t i = 0; i < n; ++i)
    {
      if (m_Merged[i])
      {
        continue;
      }
      double     sum[3] = { points[i][0], points[i][1], points[i][2] };
      double     total = 1.0;
      const auto add = [&](std::size_t j) {
        m_Merged[j] = 1;
        sum[0] += points[j][0];
        sum[1] += points[j][1];
        sum[2] += points[j][2];
        total += 1.0;
        ++merges;
      };
      if (byCells)
      {
        std::int64_t lower[3];
        std::int64_t upper[3];
        for (unsigned int d = 0; d < 3; ++d)
        {
          lower[d] = mergeCell(points[i][d] - mergeDistance);
          upper[d] = mergeCell(points[i][d] + mergeDistance);
        }
        m_Close.clear();
        // Points within the merge distance (<= the cell size) are in the 27 cells around.
        cells.ForEachNeighbourCell(m_Cell[i], [&](std::size_t c) {
          for (std::uint32_t m = m_CellStart[c]; m < m_CellStart[c + 1]; ++m)
          {
            const std::uint32_t j = m_ByCell[m];
            if (j <= i || m_Merged[j] || !(points[i].SquaredEuclideanDistanceTo(points[j]) < mergeDistance2))
            {
              continue;
            }
            const Close entry{ { mergeCell(points[j][2]), mergeCell(points[j][1]), mergeCell(points[j][0]) }, j };
            bool        visited = true; // in the locator's query range
            for (unsigned int d = 0; d < 3; ++d)
            {
              visited = visited && entry.cell[2 - d] >= lower[d] && entry.cell[2 - d] <= upper[d];
            }
            if (visited)
            {
              m_Close.push_back(entry);
            }
          }
        });
        std::sort(m_Close.begin(), m_Close.end(), [](const Close & a, const Close & b) {
          return std::tie(a.cell[0], a.cell[1], a.cell[2], a.index) <
                 std::tie(b.cell[0], b.cell[1], b.cell[2], b.index);
        });
        for (const Close & entry : m_Close)
        {
          add(entry.index);
        }
      }
      else
      {
        m_Locator.ForEachWithinRadius(points[i], mergeDistance, [&](SMSMPointLocator::IndexType j, double d2) {
          if (j > i && !m_Merged[j] && d2 < mergeDistance2)
          {
            add(j);
          }
        });
      }
      PointType p;
      for (unsigned int d = 0; d < 3; ++d)
      {
        p[d] = sum[d] / total;
      }
      merged.push_back(p);
    }
    return merges;
  }
  /** The CellGrid cell of every point of the last Merge(). */
  const std::vector<std::size_t> &
  GetCells() const
  {
    return m_Cell;
  }

private:
  struct Close
  {
    std::int64_t  cell[3]; // z, y, x
    std::uint32_t index;
  };
  std::vector<std::size_t>   m_Cell;
  std::vector<std::uint32_t> m_CellStart;
  std::vector<std::uint32_t> m_Fill;
  std::vector<std::uint32_t> m_ByCell;
  std::vector<char>          m_Merged;
  std::vector<Close>         m_Close;
  SMSMPointLocator           m_Locator;
};
} // namespace SensorCentroidThinningDetail

template <typename TLabelImage, typename TIntensityImage>
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::SensorCentroidThinningFilter()
{
  this->AddRequiredInputName("RegionImage", 0);
  this->AddOptionalInputName("IntensityImage", 1);
  this->SetNumberOfRequiredOutputs(1);
  this->SetNthOutput(0, this->MakeOutput(0));
}

template <typename TLabelImage, typename TIntensityImage>
DataObject::Pointer
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::MakeOutput(DataObjectPointerArraySizeType)
{
  return ModelType::New().GetPointer();
}

template <typename TLabelImage, typename TIntensityImage>
auto
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::GetOutput() -> ModelType *
{
  return itkDynamicCastInDebugMode<ModelType *>(this->ProcessObject::GetOutput(0));
}

template <typename TLabelImage, typename TIntensityImage>
auto
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::GetOutput() const -> const ModelType *
{
  return itkDynamicCastInDebugMode<const ModelType *>(this->ProcessObject::GetOutput(0));
}

template <typename TLabelImage, typename TIntensityImage>
void
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::VerifyInputsAndParameters() const
{
  const LabelImageType * image = this->GetRegionImage();
  if (image == nullptr)
  {
    itkExceptionMacro("No region image: call SetRegionImage() (or SetInput()) first.");
  }
  if (!(m_NeighbourhoodRadius > 0.0) || !std::isfinite(m_NeighbourhoodRadius))
  {
    itkExceptionMacro("NeighbourhoodRadius is " << m_NeighbourhoodRadius
                                                << " mm; it must be positive and finite (it sets the sensor "
                                                   "spacing, e.g. 8 mm).");
  }
  const auto region = image->GetBufferedRegion();
  if (region.GetNumberOfPixels() == 0)
  {
    itkExceptionMacro("The region image is empty (size " << region.GetSize() << ").");
  }
  const auto spacing = image->GetSpacing();
  for (unsigned int d = 0; d < ImageDimension; ++d)
  {
    if (!(spacing[d] > 0.0) || !std::isfinite(spacing[d]))
    {
      itkExceptionMacro("The region image has spacing " << spacing << "; every spacing must be positive.");
    }
  }
  const IntensityImageType * intensity = this->GetIntensityImage();
  if (intensity != nullptr)
  {
    const double tolerance = 1e-6;
    bool same = intensity->GetLargestPossibleRegion().GetSize() == image->GetLargestPossibleRegion().GetSize() &&
                intensity->GetLargestPossibleRegion().GetIndex() == image->GetLargestPossibleRegion().GetIndex();
    for (unsigned int d = 0; d < ImageDimension && same; ++d)
    {
      same = std::abs(intensity->GetSpacing()[d] - spacing[d]) <= tolerance * spacing[d] &&
             std::abs(intensity->GetOrigin()[d] - image->GetOrigin()[d]) <= tolerance * spacing[d];
      for (unsigned int k = 0; k < ImageDimension && same; ++k)
      {
        same = std::abs(intensity->GetDirection()(d, k) - image->GetDirection()(d, k)) <= tolerance;
      }
    }
    if (!same)
    {
      itkExceptionMacro("The intensity image is not on the grid of the region image (region image: region "
                        << image->GetLargestPossibleRegion() << " spacing " << spacing << " origin "
                        << image->GetOrigin() << " direction " << image->GetDirection() << "; intensity image: region "
                        << intensity->GetLargestPossibleRegion() << " spacing " << intensity->GetSpacing() << " origin "
                        << intensity->GetOrigin() << " direction " << intensity->GetDirection()
                        << "). Resample it onto the region image's grid first.");
    }
  }
}

template <typename TLabelImage, typename TIntensityImage>
void
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::ExtractRuns(std::vector<Run> &         runs,
                                                                        std::vector<std::size_t> & rowStart,
                                                                        std::size_t &              regionVoxels)
{
  const LabelImageType * image = this->GetRegionImage();
  const auto             size = image->GetBufferedRegion().GetSize();
  const auto             nx = static_cast<std::int64_t>(size[0]);
  const std::size_t      ny = size[1];
  const std::size_t      nz = size[2];
  const LabelPixelType * buffer = image->GetBufferPointer();
  const LabelPixelType   label = m_RegionLabel;
  runs.clear();
  rowStart.assign(ny * nz + 1, 0);
  regionVoxels = 0;
  // Slices in parallel, each into its own list (rowStart first holds the index within the slice's list), then
  // joined in slice order: the same runs in the same order for any number of threads.
  // Only the search region is read (all of the buffered region without one).
  std::array<std::size_t, 3> searchLower;
  std::array<std::size_t, 3> searchUpper;
  SMSMSearchBox(image->GetBufferedRegion(), m_SearchRegion, searchLower, searchUpper);
  const std::int64_t            lower[3] = { static_cast<std::int64_t>(searchLower[0]),
                                             static_cast<std::int64_t>(searchLower[1]),
                                             static_cast<std::int64_t>(searchLower[2]) };
  const std::int64_t            upper[3] = { static_cast<std::int64_t>(searchUpper[0]),
                                             static_cast<std::int64_t>(searchUpper[1]),
                                             static_cast<std::int64_t>(searchUpper[2]) }; // exclusive
  std::vector<std::vector<Run>> sliceRuns(nz);
  std::vector<std::size_t>      sliceVoxels(nz, 0);
  const auto                    extractSlice = [&](std::size_t z) {
    std::vector<Run> & out = sliceRuns[z];
    const bool sliceInside = static_cast<std::int64_t>(z) >= lower[2] && static_cast<std::int64_t>(z) < upper[2];
    for (std::size_t y = 0; y < ny; ++y)
    {
      const std::size_t row = y + ny * z;
      rowStart[row] = out.size();
      if (!sliceInside || static_cast<std::int64_t>(y) < lower[1] || static_cast<std::int64_t>(y) >= upper[1])
      {
        continue;
      }
      const LabelPixelType * line = buffer + row * static_cast<std::size_t>(nx);
      if (!SMSMLineHolds(line, lower[0], upper[0], label))
      {
        continue;
      }
      std::int64_t x = lower[0];
      while (x < upper[0])
      {
        if (line[x] != label)
        {
          ++x;
          continue;
        }
        const std::int64_t begin = x;
        while (x < upper[0] && line[x] == label)
        {
          ++x;
        }
        out.push_back(Run{ begin, x - 1 });
        sliceVoxels[z] += static_cast<std::size_t>(x - begin);
      }
    }
  };
  MultiThreaderBase * threader = this->GetMultiThreader();
  threader->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  // A few million voxels take less than waking the thread pool ten times (the same runs either way).
  double readVoxels = 1.0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    readVoxels *= static_cast<double>(upper[d] - lower[d]);
  }
  const bool        parallel = readVoxels >= 4.0e6;
  const std::size_t chunk = std::max<std::size_t>(1, (nz + 9) / 10);
  for (std::size_t z0 = 0; z0 < nz; z0 += chunk)
  {
    const std::size_t z1 = std::min(nz, z0 + chunk);
    if (parallel)
    {
      threader->ParallelizeArray(
        z0, z1, [&](SizeValueType z) { extractSlice(z); }, nullptr);
    }
    else
    {
      for (std::size_t z = z0; z < z1; ++z)
      {
        extractSlice(z);
      }
    }
    SMSMUpdateProgressOrAbort(this, 0.05 * static_cast<double>(z1) / static_cast<double>(nz));
  }
  std::size_t total = 0;
  for (std::size_t z = 0; z < nz; ++z)
  {
    total += sliceRuns[z].size();
  }
  runs.reserve(total);
  for (std::size_t z = 0; z < nz; ++z)
  {
    const std::size_t offset = runs.size();
    for (std::size_t y = 0; y < ny; ++y)
    {
      rowStart[y + ny * z] += offset;
    }
    runs.insert(runs.end(), sliceRuns[z].begin(), sliceRuns[z].end());
    std::vector<Run>().swap(sliceRuns[z]);
    regionVoxels += sliceVoxels[z];
  }
  rowStart[ny * nz] = runs.size();
}

template <typename TLabelImage, typename TIntensityImage>
auto
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::Seed(const std::vector<Run> &         runs,
                                                                 const std::vector<std::size_t> & rowStart,
                                                                 std::size_t                      regionVoxels) const
  -> std::vector<PointType>
{
  using namespace SensorCentroidThinningDetail;
  const LabelImageType * image = this->GetRegionImage();
  const auto             region = image->GetBufferedRegion();
  const auto             spacing = image->GetSpacing();
  std::int64_t           n[3];
  std::int64_t           stride[3];
  std::int64_t           blocks[3];
  double                 blockVoxels = 1.0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    n[d] = static_cast<std::int64_t>(region.GetSize(d));
    stride[d] = std::max<std::int64_t>(1, std::llround(m_EffectiveSeedSpacing / spacing[d]));
    stride[d] = std::min(stride[d], n[d]);
    blocks[d] = (n[d] + stride[d] - 1) / stride[d];
    blockVoxels *= static_cast<double>(stride[d]);
  }
  const double regionVolume = static_cast<double>(regionVoxels) * spacing[0] * spacing[1] * spacing[2];
  const auto   refuse = [&](double atLeast) {
    const double suggestion = 1.25 * std::cbrt(regionVolume / static_cast<double>(m_MaximumNumberOfSeeds));
    itkExceptionMacro("Seeding region label "
                      << static_cast<typename NumericTraits<LabelPixelType>::PrintType>(m_RegionLabel)
                      << " with a seed spacing of " << m_EffectiveSeedSpacing << " mm (blocks of " << stride[0] << "x"
                      << stride[1] << "x" << stride[2] << " voxels) makes at least " << atLeast
                      << " seeds, more than MaximumNumberOfSeeds = " << m_MaximumNumberOfSeeds
                      << ". Use SetSeedSpacing(" << ToText(suggestion) << ") or larger (mm), a larger "
                      << "NeighbourhoodRadius, or raise MaximumNumberOfSeeds (about 100 MB per million seeds).");
  };
  // Every block holds at most blockVoxels region voxels: a lower bound of the seed count, checked before
  // any seed is stored.
  if (static_cast<double>(regionVoxels) / blockVoxels > static_cast<double>(m_MaximumNumberOfSeeds))
  {
    refuse(std::ceil(static_cast<double>(regionVoxels) / blockVoxels));
  }

  struct Candidate
  {
    double       d2{ 0.0 };
    std::int64_t x{ -1 };
    std::int64_t y{ 0 };
    std::int64_t z{ 0 };
    std::size_t  run{ 0 };
  };
  std::vector<PointType>   seeds;
  std::vector<std::size_t> seedRuns;
  std::vector<Candidate>   best(static_cast<std::size_t>(blocks[0]));
  const auto               start = region.GetIndex();
  const auto               toPoint = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    typename LabelImageType::IndexType index;
    index[0] = start[0] + x;
    index[1] = start[1] + y;
    index[2] = start[2] + z;
    PointType p;
    image->TransformIndexToPhysicalPoint(index, p);
    return p;
  };
  const auto blockCentre = [&](unsigned int d, std::int64_t b) {
    const std::int64_t first = b * stride[d];
    return static_cast<double>(first) + 0.5 * static_cast<double>(std::min(stride[d], n[d] - first) - 1);
  };
  for (std::int64_t bz = 0; bz < blocks[2]; ++bz)
  {
    const double cz = blockCentre(2, bz);
    for (std::int64_t by = 0; by < blocks[1]; ++by)
    {
      const double cy = blockCentre(1, by);
      // The blocks [firstBlock, lastBlock] of this block row met a run (best[] is all empty outside them).
      std::int64_t firstBlock = blocks[0];
      std::int64_t lastBlock = -1;
      for (std::int64_t z = bz * stride[2]; z < std::min(n[2], (bz + 1) * stride[2]); ++z)
      {
        for (std::int64_t y = by * stride[1]; y < std::min(n[1], (by + 1) * stride[1]); ++y)
        {
          const std::size_t row = static_cast<std::size_t>(y + n[1] * z);
          const double      dyz =
            ((y - cy) * spacing[1]) * ((y - cy) * spacing[1]) + ((z - cz) * spacing[2]) * ((z - cz) * spacing[2]);
          for (std::size_t r = rowStart[row]; r < rowStart[row + 1]; ++r)
          {
            firstBlock = std::min(firstBlock, runs[r].x0 / stride[0]);
            lastBlock = std::max(lastBlock, runs[r].x1 / stride[0]);
            for (std::int64_t bx = runs[r].x0 / stride[0]; bx <= runs[r].x1 / stride[0]; ++bx)
            {
              const std::int64_t lo = std::max(runs[r].x0, bx * stride[0]);
              const std::int64_t hi = std::min(runs[r].x1, bx * stride[0] + stride[0] - 1);
              const double       cx = blockCentre(0, bx);
              const std::int64_t x = std::min(hi, std::max(lo, static_cast<std::int64_t>(std::ceil(cx - 0.5))));
              const double       dx = (x - cx) * spacing[0];
              const double       d2 = dx * dx + dyz;
              Candidate &        c = best[static_cast<std::size_t>(bx)];
              if (c.x < 0 || d2 < c.d2)
              {
                c = Candidate{ d2, x, y, z, r };
              }
            }
          }
        }
      }
      for (std::int64_t bx = firstBlock; bx <= lastBlock; ++bx)
      {
        Candidate & c = best[static_cast<std::size_t>(bx)];
        if (c.x >= 0)
        {
          if (seeds.size() >= m_MaximumNumberOfSeeds)
          {
            refuse(static_cast<double>(seeds.size() + 1));
          }
          seeds.push_back(toPoint(c.x, c.y, c.z));
          seedRuns.push_back(c.run);
          c = Candidate{};
        }
      }
    }
  }

  // 26-connected components of the runs (union-find); a component without a seed gets one at its voxel
  // nearest to its centroid.
  SMSMUnionFind sets(runs.size());
  for (std::int64_t z = 0; z < n[2]; ++z)
  {
    for (std::int64_t y = 0; y < n[1]; ++y)
    {
      const std::size_t row = static_cast<std::size_t>(y + n[1] * z);
      // Neighbouring rows scanned before this one: (y-1, z) and (y-1..y+1, z-1).
      const std::int64_t neighbours[4][2] = { { y - 1, z }, { y - 1, z - 1 }, { y, z - 1 }, { y + 1, z - 1 } };
      for (const auto & nb : neighbours)
      {
        if (nb[0] < 0 || nb[0] >= n[1] || nb[1] < 0)
        {
          continue;
        }
        const std::size_t other = static_cast<std::size_t>(nb[0] + n[1] * nb[1]);
        std::size_t       i = rowStart[row];
        std::size_t       j = rowStart[other];
        while (i < rowStart[row + 1] && j < rowStart[other + 1])
        {
          if (runs[i].x0 <= runs[j].x1 + 1 && runs[j].x0 <= runs[i].x1 + 1)
          {
            sets.Unite(i, j);
          }
          if (runs[i].x1 < runs[j].x1)
          {
            ++i;
          }
          else
          {
            ++j;
          }
        }
      }
    }
  }
  std::vector<char> seeded(runs.size(), 0);
  for (const std::size_t r : seedRuns)
  {
    seeded[sets.Find(r)] = 1;
  }
  bool allSeeded = true; // the usual case: nothing more to do
  for (std::size_t r = 0; r < runs.size() && allSeeded; ++r)
  {
    allSeeded = seeded[sets.Find(r)] != 0;
  }
  if (allSeeded)
  {
    return seeds;
  }
  struct Component
  {
    double    sum[3]{ 0.0, 0.0, 0.0 };
    double    count{ 0.0 };
    Candidate best;
  };
  std::vector<std::size_t>         rootOfRun(runs.size());
  std::vector<std::size_t>         rowOfRun(runs.size());
  std::map<std::size_t, Component> unseeded;
  for (std::size_t row = 0; row + 1 < rowStart.size(); ++row)
  {
    for (std::size_t r = rowStart[row]; r < rowStart[row + 1]; ++r)
    {
      rowOfRun[r] = row;
      rootOfRun[r] = sets.Find(r);
      if (seeded[rootOfRun[r]])
      {
        continue;
      }
      Component &  c = unseeded[rootOfRun[r]];
      const double length = static_cast<double>(runs[r].x1 - runs[r].x0 + 1);
      c.sum[0] += 0.5 * static_cast<double>(runs[r].x0 + runs[r].x1) * length;
      c.sum[1] += static_cast<double>(row % static_cast<std::size_t>(n[1])) * length;
      c.sum[2] += static_cast<double>(row / static_cast<std::size_t>(n[1])) * length;
      c.count += length;
    }
  }
  if (!unseeded.empty())
  {
    for (std::size_t r = 0; r < runs.size(); ++r)
    {
      const auto it = unseeded.find(rootOfRun[r]);
      if (it == unseeded.end())
      {
        continue;
      }
      Component &        c = it->second;
      const double       cx = c.sum[0] / c.count;
      const double       cy = c.sum[1] / c.count;
      const double       cz = c.sum[2] / c.count;
      const std::int64_t y = static_cast<std::int64_t>(rowOfRun[r] % static_cast<std::size_t>(n[1]));
      const std::int64_t z = static_cast<std::int64_t>(rowOfRun[r] / static_cast<std::size_t>(n[1]));
      const std::int64_t x = std::min(runs[r].x1, std::max(runs[r].x0, static_cast<std::int64_t>(std::ceil(cx - 0.5))));
      const double       dx = (x - cx) * spacing[0];
      const double       dy = (y - cy) * spacing[1];
      const double       dz = (z - cz) * spacing[2];
      const double       d2 = dx * dx + dy * dy + dz * dz;
      if (c.best.x < 0 || d2 < c.best.d2)
      {
        c.best = Candidate{ d2, x, y, z, r };
      }
    }
    // In the order of the components' first runs (the roots are the smallest run indices).
    for (const auto & entry : unseeded)
    {
      if (seeds.size() >= m_MaximumNumberOfSeeds)
      {
        refuse(static_cast<double>(seeds.size() + 1));
      }
      seeds.push_back(toPoint(entry.second.best.x, entry.second.best.y, entry.second.best.z));
    }
  }
  return seeds;
}

template <typename TLabelImage, typename TIntensityImage>
bool
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::IsInRegion(const PointType & p) const
{
  const LabelImageType *             image = this->GetRegionImage();
  typename LabelImageType::IndexType index = image->TransformPhysicalPointToIndex(p);
  return image->GetBufferedRegion().IsInside(index) && image->GetPixel(index) == m_RegionLabel;
}

template <typename TLabelImage, typename TIntensityImage>
bool
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::NearestRegionVoxel(const PointType & p,
                                                                               double            maximumDistance,
                                                                               PointType &       result) const
{
  const LabelImageType * image = this->GetRegionImage();
  const auto             region = image->GetBufferedRegion();
  const auto             spacing = image->GetSpacing();
  const auto             continuous = image->template TransformPhysicalPointToContinuousIndex<double>(p);
  double                 minimumSpacing = spacing[0];
  std::int64_t           centre[3];
  std::int64_t           lower[3];
  std::int64_t           upper[3];
  for (unsigned int d = 0; d < 3; ++d)
  {
    minimumSpacing = std::min(minimumSpacing, spacing[d]);
    centre[d] = std::llround(continuous[d]);
    lower[d] = region.GetIndex(d);
    upper[d] = lower[d] + static_cast<std::int64_t>(region.GetSize(d)) - 1;
  }
  const auto maximumRing = static_cast<std::int64_t>(std::ceil(maximumDistance / minimumSpacing)) + 1;
  double     bestD2 = std::numeric_limits<double>::infinity();
  typename LabelImageType::IndexType bestIndex;
  bestIndex.Fill(0);
  typename LabelImageType::IndexType index;
  for (std::int64_t ring = 0; ring <= maximumRing; ++ring)
  {
    // Every voxel of ring k is at least k - 1/2 voxels away from p along one axis.
    const double inner = (static_cast<double>(ring) - 0.5) * minimumSpacing;
    if (ring > 0 && inner > 0.0 && inner * inner > bestD2)
    {
      break;
    }
    for (std::int64_t dz = -ring; dz <= ring; ++dz)
    {
      const std::int64_t z = centre[2] + dz;
      if (z < lower[2] || z > upper[2])
      {
        continue;
      }
      for (std::int64_t dy = -ring; dy <= ring; ++dy)
      {
        const std::int64_t y = centre[1] + dy;
        if (y < lower[1] || y > upper[1])
        {
          continue;
        }
        const bool         face = std::abs(dz) == ring || std::abs(dy) == ring;
        const std::int64_t step = face ? 1 : std::max<std::int64_t>(1, 2 * ring);
        for (std::int64_t dx = -ring; dx <= ring; dx += step)
        {
          const std::int64_t x = centre[0] + dx;
          if (x < lower[0] || x > upper[0])
          {
            continue;
          }
          index[0] = x;
          index[1] = y;
          index[2] = z;
          if (image->GetPixel(index) != m_RegionLabel)
          {
            continue;
          }
          const double ex = (x - continuous[0]) * spacing[0];
          const double ey = (y - continuous[1]) * spacing[1];
          const double ez = (z - continuous[2]) * spacing[2];
          const double d2 = ex * ex + ey * ey + ez * ez;
          if (d2 < bestD2)
          {
            bestD2 = d2;
            bestIndex = index;
          }
        }
      }
    }
  }
  if (!(bestD2 <= maximumDistance * maximumDistance))
  {
    return false;
  }
  image->TransformIndexToPhysicalPoint(bestIndex, result);
  return true;
}

template <typename TLabelImage, typename TIntensityImage>
void
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::AssignIntensities(std::vector<ModelType::Mass> &   masses,
                                                                              const std::vector<Run> &         runs,
                                                                              const std::vector<std::size_t> & rowStart,
                                                                              std::size_t regionVoxels)
{
  using namespace SensorCentroidThinningDetail;
  const IntensityImageType * intensity = this->GetIntensityImage();
  const LabelImageType *     image = this->GetRegionImage();
  double                     tolerance = m_IntensityTolerance;
  if (intensity != nullptr && !(tolerance > 0.0))
  {
    // A robust spread of the region's intensities, from at most 2^16 voxels evenly spread over the region: its
    // relative standard error is then below 1%, far below what a tolerance needs (the targets are sampled at
    // each sensor, not from this sample).
    const std::size_t every = std::max<std::size_t>(1, regionVoxels >> 15);
    // Stored as float when that holds every intensity exactly (float, 8- and 16-bit images): half the memory.
    using SampleType = std::conditional_t<std::numeric_limits<IntensityPixelType>::is_specialized &&
                                            std::numeric_limits<IntensityPixelType>::digits <= 24,
                                          float,
                                          double>;
    std::vector<SampleType> values;
    values.reserve(regionVoxels / every + 1);
    const auto start = image->GetBufferedRegion().GetIndex();
    const auto ny = static_cast<std::size_t>(image->GetBufferedRegion().GetSize(1));
    // Every `every`-th region voxel in memory order (the first one included); `skip` carries the voxels to
    // pass over from one run to the next. Read along each row of the intensity buffer.
    std::int64_t                           skip = 0;
    const auto                             step = static_cast<std::int64_t>(every);
    const IntensityPixelType *             intensityBuffer = intensity->GetBufferPointer();
    double                                 lowest = std::numeric_limits<double>::infinity();
    double                                 highest = -std::numeric_limits<double>::infinity();
    typename IntensityImageType::IndexType index;
    for (std::size_t row = 0; row + 1 < rowStart.size(); ++row)
    {
      if (rowStart[row] == rowStart[row + 1])
      {
        continue;
      }
      index[0] = start[0];
      index[1] = start[1] + static_cast<IndexValueType>(row % ny);
      index[2] = start[2] + static_cast<IndexValueType>(row / ny);
      const IntensityPixelType * line = intensityBuffer + intensity->ComputeOffset(index);
      for (std::size_t r = rowStart[row]; r < rowStart[row + 1]; ++r)
      {
        std::int64_t x = runs[r].x0 + skip;
        for (; x <= runs[r].x1; x += step)
        {
          // NaN or infinite voxels (corrupt or masked images) say nothing about the region's intensities.
          const double v = static_cast<double>(line[x]);
          if (std::isfinite(v))
          {
            values.push_back(static_cast<SampleType>(v));
            lowest = std::min(lowest, v);
            highest = std::max(highest, v);
          }
        }
        skip = x - (runs[r].x1 + 1);
      }
    }
    if (values.empty())
    {
      itkExceptionMacro("The sample intensity image has no finite intensity inside region label "
                        << static_cast<typename NumericTraits<LabelPixelType>::PrintType>(m_RegionLabel)
                        << " (NaN or infinite voxels only); give a valid image or a target intensity.");
    }
    // Exact medians (order statistics) without reordering or copying the values.
    const double median = MedianOf(values, lowest, highest, [](double v) { return v; });
    const double deviation = std::max(std::abs(lowest - median), std::abs(highest - median));
    tolerance = 1.4826 * MedianOf(values, 0.0, deviation, [median](double v) { return std::abs(v - median); });
    if (!(tolerance > 0.0))
    {
      double mean = 0.0;
      for (const double v : values)
      {
        mean += v;
      }
      mean /= static_cast<double>(values.size());
      double variance = 0.0;
      for (const double v : values)
      {
        variance += (v - mean) * (v - mean);
      }
      variance /= static_cast<double>(values.size());
      tolerance = std::sqrt(variance);
    }
    tolerance = std::max(tolerance, 1e-3 * std::max(1.0, std::abs(median)));
  }
  else if (!(tolerance > 0.0))
  {
    tolerance = 1.0;
  }
  m_EffectiveIntensityTolerance = tolerance;

  const bool   sample = intensity != nullptr && !m_UseGivenTargetIntensity;
  const auto   intensityRegion = sample ? intensity->GetBufferedRegion() : typename IntensityImageType::RegionType();
  const double fallback = m_UseGivenTargetIntensity ? m_TargetIntensity : 0.0;
  const auto   assign = [&](SizeValueType i) {
    ModelType::Mass & mass = masses[i];
    mass.intensityTolerance = tolerance;
    mass.targetIntensity = fallback;
    if (!sample)
    {
      return;
    }
    const auto          centre = intensity->TransformPhysicalPointToIndex(mass.position);
    std::vector<double> inside;
    std::vector<double> all;
    inside.reserve(27);
    all.reserve(27);
    typename IntensityImageType::IndexType index;
    for (int dz = -1; dz <= 1; ++dz)
    {
      for (int dy = -1; dy <= 1; ++dy)
      {
        for (int dx = -1; dx <= 1; ++dx)
        {
          index[0] = centre[0] + dx;
          index[1] = centre[1] + dy;
          index[2] = centre[2] + dz;
          if (!intensityRegion.IsInside(index))
          {
            continue;
          }
          const double v = static_cast<double>(intensity->GetPixel(index));
          if (!std::isfinite(v))
          {
            continue;
          }
          all.push_back(v);
          if (image->GetPixel(index) == m_RegionLabel)
          {
            inside.push_back(v);
          }
        }
      }
    }
    if (!inside.empty())
    {
      mass.targetIntensity = Median(inside);
    }
    else if (!all.empty())
    {
      mass.targetIntensity = Median(all);
    }
  };
  // A sensor takes a microsecond: threads only for many (the same result either way).
  if (masses.size() >= 4096)
  {
    this->GetMultiThreader()->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
    this->GetMultiThreader()->ParallelizeArray(0, masses.size(), assign, nullptr);
  }
  else
  {
    for (SizeValueType i = 0; i < masses.size(); ++i)
    {
      assign(i);
    }
  }
}

template <typename TLabelImage, typename TIntensityImage>
void
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::GenerateData()
{
  using namespace SensorCentroidThinningDetail;
  this->VerifyInputsAndParameters();
  const LabelImageType * image = this->GetRegionImage();
  const auto             spacing = image->GetSpacing();
  const double           radius = m_NeighbourhoodRadius;
  const double           minimumSpacing = std::min({ spacing[0], spacing[1], spacing[2] });
  m_EffectiveSeedSpacing = m_SeedSpacing > 0.0 ? m_SeedSpacing : std::max(radius / 4.0, minimumSpacing);
  m_EffectiveMergeDistance = m_MergeDistance > 0.0 ? m_MergeDistance : radius / 10.0;
  m_EffectiveTolerance = m_Tolerance > 0.0 ? m_Tolerance : radius / 100.0;
  m_NumberOfSeeds = 0;
  m_NumberOfInitialSensors = 0;
  m_NumberOfIterations = 0;
  m_Converged = false;
  this->UpdateProgress(0.0f);

  std::ostringstream timings;
  auto               lapStart = std::chrono::steady_clock::now();
  const auto         lap = [&timings, &lapStart](const char * step) {
    const auto now = std::chrono::steady_clock::now();
    timings << (timings.tellp() > 0 ? ", " : "") << step << ' ' << std::chrono::duration<double>(now - lapStart).count()
            << " s";
    lapStart = now;
  };
  m_Timings.clear();
  std::vector<Run>         runs;
  std::vector<std::size_t> rowStart;
  std::size_t              regionVoxels = 0;
  this->ExtractRuns(runs, rowStart, regionVoxels);
  lap("runs");
  if (regionVoxels == 0)
  {
    std::set<LabelPixelType> present;
    const LabelPixelType *   buffer = image->GetBufferPointer();
    const std::size_t        count = image->GetBufferedRegion().GetNumberOfPixels();
    for (std::size_t i = 0; i < count; ++i)
    {
      if (i == 0 || buffer[i] != buffer[i - 1])
      {
        present.insert(buffer[i]);
      }
    }
    std::ostringstream list;
    std::size_t        listed = 0;
    for (const LabelPixelType label : present)
    {
      if (listed == 20)
      {
        list << ", ... (" << present.size() << " labels)";
        break;
      }
      list << (listed++ > 0 ? ", " : "") << static_cast<typename NumericTraits<LabelPixelType>::PrintType>(label);
    }
    itkExceptionMacro("Region label " << static_cast<typename NumericTraits<LabelPixelType>::PrintType>(m_RegionLabel)
                                      << " is not in the region image; labels present: " << list.str()
                                      << ". Set the RegionLabel to one of them.");
  }

  const std::vector<PointType> seedPoints = this->Seed(runs, rowStart, regionVoxels);
  m_NumberOfSeeds = seedPoints.size();
  lap("seeds");
  SMSMUpdateProgressOrAbort(this, 0.1);

  // The seeds stay as a dense, fixed sample of the region; the sensors are a thinned subset that moves.
  const std::vector<PointType> & seeds = seedPoints;
  const std::size_t              numberOfSeeds = seeds.size();
  std::vector<PointType>         positions;
  MultiThreaderBase *            threader = this->GetMultiThreader();
  threader->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  const double mergeDistance = m_EffectiveMergeDistance;

  // Greedy thinning in seed order: a seed farther than the radius from every sensor so far (or from every
  // sensor of `existing`) becomes a sensor. Returns the number of sensors added.
  // A dense grid of cells (at least a radius wide) over the seeds: for the greedy thinning, the assignment
  // and the merging.
  const SensorCentroidThinningDetail::CellGrid cells(seeds, radius);
  // The sensors added by one greedy pass, as lists per cell (head per cell, then the next of each).
  constexpr std::uint32_t    none = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> greedyHead(cells.GetNumberOfCells(), none);
  std::vector<std::uint32_t> greedyNext;
  std::vector<std::size_t>   greedyCells;
  const auto                 addUncovered = [&](const std::vector<char> & covered) {
    const std::size_t first = positions.size();
    const double      radius2 = radius * radius;
    for (std::size_t s = 0; s < numberOfSeeds; ++s)
    {
      if (covered[s])
      {
        continue;
      }
      // Any sensor of this pass within the radius? (All are in the 27 cells around.)
      const std::size_t cell = cells.LinearCell(seeds[s]);
      bool              near = false;
      cells.ForEachNeighbourCell(cell, [&](std::size_t c) {
        for (std::uint32_t j = greedyHead[c]; j != none && !near; j = greedyNext[j])
        {
          near = seeds[s].SquaredEuclideanDistanceTo(positions[first + j]) <= radius2;
        }
      });
      if (near)
      {
        continue;
      }
      if (greedyHead[cell] == none)
      {
        greedyCells.push_back(cell);
      }
      greedyNext.push_back(greedyHead[cell]);
      greedyHead[cell] = static_cast<std::uint32_t>(positions.size() - first);
      positions.push_back(seeds[s]);
    }
    for (const std::size_t c : greedyCells)
    {
      greedyHead[c] = none;
    }
    greedyCells.clear();
    greedyNext.clear();
    return positions.size() - first;
  };
  addUncovered(std::vector<char>(numberOfSeeds, 0));
  m_NumberOfInitialSensors = positions.size();
  lap("initial sensors");

  // Lloyd iterations restricted to the neighbourhood: every seed belongs to its nearest sensor within the
  // radius; every sensor moves to the centroid of its seeds.
  const double radius2 = radius * radius;
  // The seeds are sorted into the cells once, and within a cell into its eight octants: a group of seeds (one octant of
  // one cell) with the bounding box of its seeds. The seeds' coordinates are copied side by side in group order.
  struct SeedGroup
  {
    std::size_t begin;
    std::size_t end;
    double      lower[3];
    double      upper[3];
  };
  struct SeedCell
  {
    std::size_t cell;
    std::size_t firstGroup;
    std::size_t endGroup;
  };
  std::vector<std::uint32_t> seedsByCell(numberOfSeeds);
  std::vector<double>        seedCoordinates(3 * numberOfSeeds);
  std::vector<SeedGroup>     seedGroups;
  std::vector<SeedCell>      seedCells;
  {
    std::vector<std::pair<std::size_t, std::uint32_t>> keyed(numberOfSeeds);
    for (std::size_t q = 0; q < numberOfSeeds; ++q)
    {
      keyed[q] = { 8 * cells.LinearCell(seeds[q]) + cells.Octant(seeds[q]), static_cast<std::uint32_t>(q) };
    }
    std::sort(keyed.begin(), keyed.end());
    for (std::size_t q = 0; q < numberOfSeeds; ++q)
    {
      const std::uint32_t s = keyed[q].second;
      seedsByCell[q] = s;
      for (unsigned int d = 0; d < 3; ++d)
      {
        seedCoordinates[3 * q + d] = seeds[s][d];
      }
      if (q == 0 || keyed[q].first != keyed[q - 1].first)
      {
        if (q == 0 || keyed[q].first / 8 != keyed[q - 1].first / 8)
        {
          seedCells.push_back(SeedCell{ keyed[q].first / 8, seedGroups.size(), seedGroups.size() });
        }
        SeedGroup group{ q, q, { seeds[s][0], seeds[s][1], seeds[s][2] }, { seeds[s][0], seeds[s][1], seeds[s][2] } };
        seedGroups.push_back(group);
        seedCells.back().endGroup = seedGroups.size();
      }
      SeedGroup & group = seedGroups.back();
      group.end = q + 1;
      for (unsigned int d = 0; d < 3; ++d)
      {
        group.lower[d] = std::min(group.lower[d], seeds[s][d]);
        group.upper[d] = std::max(group.upper[d], seeds[s][d]);
      }
    }
  }
  // Small inputs run on one thread: waking the pool costs more than the work (same result either way).
  const bool                 parallelAssignment = numberOfSeeds >= 20000;
  std::vector<std::uint32_t> sensorCellStart(cells.GetNumberOfCells() + 1, 0);
  std::vector<std::size_t>   sensorCell;
  std::vector<std::uint32_t> sensorsByCell;
  std::vector<std::uint32_t> owner(numberOfSeeds);
  // Between iterations most seeds keep their sensor. Per seed (in group order) the last full evaluation left
  // its sensor, the second nearest one, and a lower bound of the distance to every other sensor then (the
  // third nearest candidate, at most the radius: a sensor outside the 27 cells is at least a cell, >= radius,
  // away), and the local sensor movement so far at that time: per cell of seeds, the sum over the iterations
  // of the largest move of a sensor that started or ended it in the 27 cells around. No other sensor of the
  // 27 cells came closer since than that bound minus the local movement since (triangle inequality; a sensor
  // that was outside the 27 cells meanwhile was at least a cell away then, and every move after that is
  // counted); when the seed's own sensor is still nearer than that and than the second nearest one (both
  // distances now), and within the radius, by a margin far above rounding, the full evaluation would give
  // the same sensor (the unique nearest), so it is skipped. A cell of seeds around which no sensor moved at
  // all keeps the sensors of all its seeds. Adding or merging sensors renumbers them: every seed is
  // evaluated again.
  std::vector<std::uint32_t> lastOwner(numberOfSeeds, none);
  std::vector<std::uint32_t> lastSecond(numberOfSeeds, none);
  std::vector<double>        otherBound(numberOfSeeds, 0.0);
  std::vector<double>        movementAtBound(numberOfSeeds, 0.0);
  std::vector<std::uint32_t> seedCellOf(cells.GetNumberOfCells(), none);
  for (std::size_t k = 0; k < seedCells.size(); ++k)
  {
    seedCellOf[seedCells[k].cell] = static_cast<std::uint32_t>(k);
  }
  SensorCentroidThinningDetail::SensorMerger merger;
  std::vector<std::uint32_t>                 fill;
  std::vector<double>                        cellMovement(seedCells.size(), 0.0); // the local movement so far
  std::vector<double>                        cellStep(seedCells.size(), 0.0);     // its last increment
  bool                                       numberingKept = false;
  const double                               margin = 1e-7 * radius;
  for (unsigned int iteration = 0; iteration < m_MaximumNumberOfIterations; ++iteration)
  {
    SMSMThrowIfAborted(this);
    const std::size_t n = positions.size();
    // Sensors sorted into the cells (counting sort: ascending index within a cell).
    std::fill(sensorCellStart.begin(), sensorCellStart.end(), 0);
    sensorCell.resize(n);
    for (std::size_t i = 0; i < n; ++i)
    {
      sensorCell[i] = cells.LinearCell(positions[i]);
      ++sensorCellStart[sensorCell[i] + 1];
    }
    std::partial_sum(sensorCellStart.begin(), sensorCellStart.end(), sensorCellStart.begin());
    sensorsByCell.resize(n);
    fill.assign(sensorCellStart.begin(), sensorCellStart.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
    {
      sensorsByCell[fill[sensorCell[i]]++] = static_cast<std::uint32_t>(i);
    }
    // Every seed to its nearest sensor within the radius (ties to the lowest index): the result is the
    // smallest (squared distance, index) pair, whatever order the candidates are met in. One cell of seeds at
    // a time against the sensors of the 27 cells around it, culled per seed group: U = min(radius^2, the
    // smallest squared distance from a candidate to the farthest corner of the group's box) bounds the
    // nearest sensor's squared distance of every seed of the group, and a candidate whose squared distance
    // to the box exceeds U is neither the nearest nor tied with it. The bounds are summed in the order and
    // with the differences of the seed distances below (rounding is monotone, so they bound them exactly
    // too); a relative margin is kept on top.
    const auto assignCell = [&](std::size_t                  k,
                                std::vector<std::uint32_t> & candidates,
                                std::vector<double> &        coordinates,
                                std::vector<std::uint32_t> & kept,
                                std::vector<double> &        keptCoordinates,
                                std::vector<std::size_t> &   pending) {
      const SeedCell & cell = seedCells[k];
      if (numberingKept && cellStep[k] == 0.0)
      {
        return; // no sensor moved around: the same sensors as in the last iteration
      }
      const double movement = cellMovement[k];
      bool         gathered = false;
      for (std::size_t g = cell.firstGroup; g < cell.endGroup; ++g)
      {
        const SeedGroup & group = seedGroups[g];
        pending.clear();
        for (std::size_t q = group.begin; q < group.end; ++q)
        {
          const std::uint32_t o = lastOwner[q];
          if (numberingKept && o != none)
          {
            const double e0 = positions[o][0] - seedCoordinates[3 * q];
            const double e1 = positions[o][1] - seedCoordinates[3 * q + 1];
            const double e2 = positions[o][2] - seedCoordinates[3 * q + 2];
            const double d = std::sqrt(e0 * e0 + e1 * e1 + e2 * e2) + margin;
            if (d < radius && d < otherBound[q] - (movement - movementAtBound[q]))
            {
              const std::uint32_t o2 = lastSecond[q];
              bool                nearest = o2 == none;
              if (!nearest)
              {
                const double f0 = positions[o2][0] - seedCoordinates[3 * q];
                const double f1 = positions[o2][1] - seedCoordinates[3 * q + 1];
                const double f2 = positions[o2][2] - seedCoordinates[3 * q + 2];
                nearest = d < std::sqrt(f0 * f0 + f1 * f1 + f2 * f2);
              }
              if (nearest)
              {
                owner[seedsByCell[q]] = o;
                continue;
              }
            }
          }
          pending.push_back(q);
        }
        if (pending.empty())
        {
          continue;
        }
        if (!gathered)
        {
          gathered = true;
          candidates.clear();
          cells.ForEachNeighbourCell(cell.cell, [&](std::size_t c) {
            for (std::uint32_t m = sensorCellStart[c]; m < sensorCellStart[c + 1]; ++m)
            {
              candidates.push_back(sensorsByCell[m]);
            }
          });
          coordinates.resize(3 * candidates.size());
          for (std::size_t c = 0; c < candidates.size(); ++c)
          {
            for (unsigned int d = 0; d < 3; ++d)
            {
              coordinates[3 * c + d] = positions[candidates[c]][d];
            }
          }
        }
        // A few seeds are compared with every candidate; more share the culling of the candidates first.
        const bool cull = pending.size() > 2;
        double     bound = cull ? radius2 : std::numeric_limits<double>::infinity();
        for (std::size_t c = 0; cull && c < candidates.size(); ++c)
        {
          double far2 = 0.0;
          for (unsigned int d = 0; d < 3; ++d)
          {
            const double x = coordinates[3 * c + d];
            const double far = std::max(std::abs(x - group.lower[d]), std::abs(x - group.upper[d]));
            far2 += far * far;
          }
          bound = std::min(bound, far2);
        }
        bound += 1e-9 * bound;
        kept.clear();
        keptCoordinates.clear();
        double culledNear2 = radius2;
        for (std::size_t c = 0; c < candidates.size(); ++c)
        {
          if (!cull)
          {
            kept.push_back(candidates[c]);
            keptCoordinates.insert(keptCoordinates.end(), &coordinates[3 * c], &coordinates[3 * c] + 3);
            continue;
          }
          double near2 = 0.0;
          for (unsigned int d = 0; d < 3; ++d)
          {
            const double x = coordinates[3 * c + d];
            const double gap = std::max({ 0.0, group.lower[d] - x, x - group.upper[d] });
            near2 += gap * gap;
          }
          if (near2 <= bound)
          {
            kept.push_back(candidates[c]);
            keptCoordinates.insert(keptCoordinates.end(), &coordinates[3 * c], &coordinates[3 * c] + 3);
          }
          else
          {
            culledNear2 = std::min(culledNear2, near2);
          }
        }
        const std::size_t numberKept = kept.size();
        for (const std::size_t q : pending)
        {
          const double p0 = seedCoordinates[3 * q];
          const double p1 = seedCoordinates[3 * q + 1];
          const double p2 = seedCoordinates[3 * q + 2];
          // The smallest (squared distance, index) pair of the kept candidates and the second smallest
          // squared distance; the nearest is the seed's sensor when within the radius.
          std::uint32_t best = none;
          std::uint32_t second = none;
          double        bestD2 = std::numeric_limits<double>::infinity();
          double        secondD2 = std::numeric_limits<double>::infinity();
          double        thirdD2 = std::numeric_limits<double>::infinity();
          for (std::size_t c = 0; c < numberKept; ++c)
          {
            // Summed as Point::SquaredEuclideanDistanceTo does.
            const double e0 = keptCoordinates[3 * c] - p0;
            const double e1 = keptCoordinates[3 * c + 1] - p1;
            const double e2 = keptCoordinates[3 * c + 2] - p2;
            double       d2 = 0.0;
            d2 += e0 * e0;
            d2 += e1 * e1;
            d2 += e2 * e2;
            const std::uint32_t j = kept[c];
            if (d2 < bestD2 || (d2 == bestD2 && j < best))
            {
              thirdD2 = secondD2;
              secondD2 = bestD2;
              second = best;
              best = j;
              bestD2 = d2;
            }
            else if (d2 < secondD2)
            {
              thirdD2 = secondD2;
              secondD2 = d2;
              second = j;
            }
            else
            {
              thirdD2 = std::min(thirdD2, d2);
            }
          }
          if (!(bestD2 <= radius2))
          {
            best = none;
          }
          owner[seedsByCell[q]] = best;
          lastOwner[q] = best;
          lastSecond[q] = second;
          otherBound[q] = std::sqrt(std::min({ thirdD2, culledNear2, radius2 }));
          movementAtBound[q] = movement;
        }
      }
    };
    if (parallelAssignment)
    {
      threader->ParallelizeArray(
        0,
        seedCells.size(),
        [&](SizeValueType k) {
          std::vector<std::uint32_t> candidates, kept;
          std::vector<double>        coordinates, keptCoordinates;
          std::vector<std::size_t>   pending;
          assignCell(k, candidates, coordinates, kept, keptCoordinates, pending);
        },
        nullptr);
    }
    else
    {
      std::vector<std::uint32_t> candidates, kept;
      std::vector<double>        coordinates, keptCoordinates;
      std::vector<std::size_t>   pending;
      for (std::size_t k = 0; k < seedCells.size(); ++k)
      {
        assignCell(k, candidates, coordinates, kept, keptCoordinates, pending);
      }
    }
    numberingKept = true;
    m_NumberOfIterations = iteration + 1;
    SMSMUpdateProgressOrAbort(this, 0.1 + 0.8 * static_cast<double>(iteration + 1) / m_MaximumNumberOfIterations);

    // Seeds that no sensor covers (after sensors moved apart) get new sensors; then reassign.
    std::vector<char> covered(numberOfSeeds);
    bool              allCovered = true;
    for (std::size_t s = 0; s < numberOfSeeds; ++s)
    {
      covered[s] = owner[s] != none;
      allCovered = allCovered && covered[s];
    }
    if (!allCovered)
    {
      // Existing sensors are more than a radius away from every uncovered seed.
      addUncovered(covered);
      numberingKept = false;
      continue;
    }

    // Centroids, summed in seed order (deterministic).
    std::vector<double> sums(3 * n, 0.0);
    std::vector<double> counts(n, 0.0);
    for (std::size_t s = 0; s < numberOfSeeds; ++s)
    {
      const std::uint32_t o = owner[s];
      sums[3 * o] += seeds[s][0];
      sums[3 * o + 1] += seeds[s][1];
      sums[3 * o + 2] += seeds[s][2];
      counts[o] += 1.0;
    }
    std::vector<PointType> next(positions);
    std::vector<double>    moved(n, 0.0);
    const auto             moveSensor = [&](SizeValueType i) {
      if (!(counts[i] > 0.0))
      {
        return;
      }
      PointType centroid;
      for (unsigned int d = 0; d < 3; ++d)
      {
        centroid[d] = sums[3 * i + d] / counts[i];
      }
      if (!this->IsInRegion(centroid))
      {
        // The centroid of a cell of a thin curved wall may lie off the wall: back to the nearest region
        // voxel (the cell's seeds are in the region, within the radius of the centroid).
        PointType projected;
        centroid = this->NearestRegionVoxel(centroid, 2.0 * radius, projected) ? projected : positions[i];
      }
      next[i] = centroid;
      moved[i] = centroid.EuclideanDistanceTo(positions[i]);
    };
    if (n >= 1000)
    {
      threader->ParallelizeArray(0, n, moveSensor, nullptr);
    }
    else
    {
      for (SizeValueType i = 0; i < n; ++i)
      {
        moveSensor(i);
      }
    }

    // Merge sensors closer than the merge distance, in index order, to their mean.
    const std::size_t                merges = merger.Merge(next, cells, mergeDistance, positions);
    const std::vector<std::size_t> & nextCell = merger.GetCells();
    numberingKept = numberingKept && merges == 0;
    if (numberingKept)
    {
      // The local movement: every cell of seeds within the 27 cells around a sensor's old or new cell.
      std::fill(cellStep.begin(), cellStep.end(), 0.0);
      for (std::size_t i = 0; i < n; ++i)
      {
        if (!(moved[i] > 0.0))
        {
          continue;
        }
        const auto raise = [&](std::size_t c) {
          const std::uint32_t k = seedCellOf[c];
          if (k != none)
          {
            cellStep[k] = std::max(cellStep[k], moved[i]);
          }
        };
        cells.ForEachNeighbourCell(sensorCell[i], raise);
        if (nextCell[i] != sensorCell[i])
        {
          cells.ForEachNeighbourCell(nextCell[i], raise);
        }
      }
      for (std::size_t k = 0; k < seedCells.size(); ++k)
      {
        cellMovement[k] += cellStep[k];
      }
    }
    // Converged when the sensors move little on the whole (root mean square): the largest move alone would wait
    // for a few sensors creeping along a flat direction of the energy (a third of the iterations for the same
    // spacing and coverage, measured on the phantoms).
    double squaredMoves = 0.0;
    for (const double m : moved)
    {
      squaredMoves += m * m;
    }
    const double stopMove = n > 0 ? std::sqrt(squaredMoves / static_cast<double>(n)) : 0.0;
    if (merges == 0 && stopMove <= m_EffectiveTolerance)
    {
      m_Converged = true;
      break;
    }
  }

  lap("iterations");
  // Every final sensor in the region (a merged mean in a thin curved wall may have left it), in a
  // deterministic order, without duplicates.
  for (PointType & p : positions)
  {
    PointType projected;
    if (!this->IsInRegion(p) && this->NearestRegionVoxel(p, 2.0 * radius, projected))
    {
      p = projected;
    }
  }
  const auto lexicographic = [](const PointType & a, const PointType & b) {
    return std::lexicographical_compare(a.Begin(), a.End(), b.Begin(), b.End());
  };
  std::sort(positions.begin(), positions.end(), lexicographic);
  positions.erase(std::unique(positions.begin(), positions.end()), positions.end());

  std::vector<ModelType::Mass> masses(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i)
  {
    masses[i].position = positions[i];
    masses[i].group = 0;
    masses[i].sensorKind = ModelType::SensorKind::Intensity;
  }
  lap("projection");
  SMSMUpdateProgressOrAbort(this, 0.92);
  this->AssignIntensities(masses, runs, rowStart, regionVoxels);
  lap("intensities");
  m_Timings = timings.str();
  SMSMUpdateProgressOrAbort(this, 0.98);

  ModelType *            output = this->GetOutput();
  ModelType::SensorGroup group;
  const auto labelText = std::to_string(static_cast<typename NumericTraits<LabelPixelType>::PrintType>(m_RegionLabel));
  group.name = m_GroupName.empty() ? "volumetric-" + labelText : m_GroupName;
  group.kind = ModelType::GroupKind::Volumetric;
  group.sourceLabel = static_cast<int>(m_RegionLabel);
  auto & parameters = group.parameters;
  parameters["Generator"] = "SensorCentroidThinningFilter";
  parameters["RegionLabel"] = labelText;
  parameters["NeighbourhoodRadius"] = ToText(radius);
  parameters["SeedSpacing"] = ToText(m_EffectiveSeedSpacing);
  parameters["MergeDistance"] = ToText(m_EffectiveMergeDistance);
  parameters["Tolerance"] = ToText(m_EffectiveTolerance);
  parameters["MaximumNumberOfIterations"] = std::to_string(m_MaximumNumberOfIterations);
  parameters["MaximumNumberOfSeeds"] = std::to_string(m_MaximumNumberOfSeeds);
  parameters["IntensitySource"] =
    m_UseGivenTargetIntensity ? "given" : (this->GetIntensityImage() != nullptr ? "image" : "none");
  parameters["UseGivenTargetIntensity"] = m_UseGivenTargetIntensity ? "1" : "0";
  parameters["TargetIntensity"] = ToText(m_UseGivenTargetIntensity ? m_TargetIntensity : 0.0);
  parameters["IntensityTolerance"] = ToText(m_EffectiveIntensityTolerance);
  parameters["Seeds"] = std::to_string(m_NumberOfSeeds);
  parameters["InitialSensors"] = std::to_string(m_NumberOfInitialSensors);
  parameters["Iterations"] = std::to_string(m_NumberOfIterations);
  parameters["Converged"] = m_Converged ? "1" : "0";
  parameters["Sensors"] = std::to_string(masses.size());
  output->Initialize();
  output->AddGroup(group);
  for (const auto & mass : masses)
  {
    output->AddMass(mass);
  }
  this->UpdateProgress(1.0f);
}

template <typename TLabelImage, typename TIntensityImage>
void
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "RegionLabel: " << static_cast<typename NumericTraits<LabelPixelType>::PrintType>(m_RegionLabel)
     << std::endl;
  os << indent << "NeighbourhoodRadius: " << m_NeighbourhoodRadius << std::endl;
  os << indent << "SeedSpacing: " << m_SeedSpacing << std::endl;
  os << indent << "MergeDistance: " << m_MergeDistance << std::endl;
  os << indent << "Tolerance: " << m_Tolerance << std::endl;
  os << indent << "MaximumNumberOfIterations: " << m_MaximumNumberOfIterations << std::endl;
  os << indent << "MaximumNumberOfSeeds: " << m_MaximumNumberOfSeeds << std::endl;
  os << indent << "TargetIntensity: " << m_TargetIntensity << std::endl;
  os << indent << "UseGivenTargetIntensity: " << (m_UseGivenTargetIntensity ? "On" : "Off") << std::endl;
  os << indent << "IntensityTolerance: " << m_IntensityTolerance << std::endl;
  os << indent << "GroupName: " << m_GroupName << std::endl;
  os << indent << "SearchRegion: " << m_SearchRegion << std::endl;
  os << indent << "NumberOfSeeds: " << m_NumberOfSeeds << std::endl;
  os << indent << "NumberOfInitialSensors: " << m_NumberOfInitialSensors << std::endl;
  os << indent << "NumberOfIterations: " << m_NumberOfIterations << std::endl;
  os << indent << "Converged: " << (m_Converged ? "true" : "false") << std::endl;
  os << indent << "EffectiveSeedSpacing: " << m_EffectiveSeedSpacing << std::endl;
  os << indent << "EffectiveMergeDistance: " << m_EffectiveMergeDistance << std::endl;
  os << indent << "EffectiveTolerance: " << m_EffectiveTolerance << std::endl;
  os << indent << "EffectiveIntensityTolerance: " << m_EffectiveIntensityTolerance << std::endl;
}

} // end namespace itk

#endif
