/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMImageBlock_h
#define itkSMSMImageBlock_h

#include "itkImageRegionConstIterator.h"
#include "detail/itkSMSMVectorMath.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace itk
{

/** \class SMSMImageBlock
 * \brief A box of an image as a float buffer (first index fastest) with its geometry: size, the physical
 * position of its first voxel, the spacing, and the matrix that maps a physical offset to a continuous index
 * offset (the inverse of direction * diag(spacing)). The input of SMSMImageFeatures.
 * \ingroup StableMassSpringModels
 */
struct SMSMImageBlock
{
  std::vector<float>         values;
  std::array<std::size_t, 3> size{ { 0, 0, 0 } };
  SMSMVector3                origin{ 0, 0, 0 };
  SMSMVector3                spacing{ 1, 1, 1 };
  SMSMMatrix3                physicalToIndex{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };

  bool
  IsEmpty() const
  {
    return values.empty();
  }
};

/** The matrix that maps a physical offset to a continuous index offset of a 3D image, diag(1 / spacing) D^-1, from
 * ImageBase's inverse direction (ImageBase keeps its own product private): one computation for every grid that the
 * module walks in index space.
 * \ingroup StableMassSpringModels */
template <typename TImage>
SMSMMatrix3
SMSMPhysicalToIndexMatrix(const TImage * image)
{
  SMSMMatrix3 matrix;
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      matrix[3 * r + c] = image->GetInverseDirection()[r][c] / image->GetSpacing()[r];
    }
  }
  return matrix;
}

/** The voxels of a 3D image (any scalar pixel type) inside the axis-aligned physical box [lower, upper] grown by
 * margin mm, intersected with the image's buffered region (an empty block when they do not meet). The box is
 * mapped to index space through the image's full geometry, so any orientation is honoured.
 * \ingroup StableMassSpringModels */
template <typename TImage>
SMSMImageBlock
SMSMExtractImageBlock(const TImage * image, const SMSMVector3 & lower, const SMSMVector3 & upper, double margin)
{
  static_assert(TImage::ImageDimension == 3, "SMSMExtractImageBlock reads 3D images");
  using RegionType = typename TImage::RegionType;
  const RegionType imageRegion = image->GetBufferedRegion();
  SMSMImageBlock   block;
  block.physicalToIndex = SMSMPhysicalToIndexMatrix(image);
  for (unsigned int r = 0; r < 3; ++r)
  {
    block.spacing[r] = image->GetSpacing()[r];
  }
  IndexValueType low[3];
  IndexValueType high[3];
  for (unsigned int a = 0; a < 3; ++a)
  {
    low[a] = NumericTraits<IndexValueType>::max();
    high[a] = NumericTraits<IndexValueType>::NonpositiveMin();
  }
  for (unsigned int corner = 0; corner < 8; ++corner)
  {
    typename TImage::PointType p;
    for (unsigned int a = 0; a < 3; ++a)
    {
      p[a] = ((corner >> a) & 1u) ? upper[a] + margin : lower[a] - margin;
    }
    const ContinuousIndex<double, 3> q = image->template TransformPhysicalPointToContinuousIndex<double, double>(p);
    for (unsigned int a = 0; a < 3; ++a)
    {
      // Clamp before converting: a box far outside must not overflow the index type.
      const double lo = std::clamp(std::floor(q[a]) - 1.0, -1e15, 1e15);
      const double hi = std::clamp(std::ceil(q[a]) + 1.0, -1e15, 1e15);
      low[a] = std::min(low[a], static_cast<IndexValueType>(lo));
      high[a] = std::max(high[a], static_cast<IndexValueType>(hi));
    }
  }
  typename RegionType::IndexType index;
  typename RegionType::SizeType  size;
  for (unsigned int a = 0; a < 3; ++a)
  {
    const IndexValueType first = std::max(low[a], imageRegion.GetIndex(a));
    const IndexValueType last =
      std::min(high[a], imageRegion.GetIndex(a) + static_cast<IndexValueType>(imageRegion.GetSize(a)) - 1);
    if (last < first)
    {
      block.size = { { 0, 0, 0 } };
      return block;
    }
    index[a] = first;
    size[a] = static_cast<SizeValueType>(last - first + 1);
    block.size[a] = size[a];
  }
  const RegionType crop(index, size);
  block.values.reserve(crop.GetNumberOfPixels());
  for (ImageRegionConstIterator<TImage> it(image, crop); !it.IsAtEnd(); ++it)
  {
    block.values.push_back(static_cast<float>(it.Get()));
  }
  typename TImage::PointType origin;
  image->TransformIndexToPhysicalPoint(index, origin);
  block.origin = { origin[0], origin[1], origin[2] };
  return block;
}

/** The interquartile range of a block's finite values, from at most 2^16 of them evenly spread (0 for none): a
 * robust scale of the intensities, so that edge strengths compare between images of different gain.
 * \ingroup StableMassSpringModels */
inline double
SMSMInterquartileRange(const SMSMImageBlock & block)
{
  const std::size_t n = block.values.size();
  if (n == 0)
  {
    return 0.0;
  }
  const std::size_t  stride = std::max<std::size_t>(1, n >> 16);
  std::vector<float> sample;
  sample.reserve(n / stride + 1);
  for (std::size_t i = 0; i < n; i += stride)
  {
    if (std::isfinite(block.values[i]))
    {
      sample.push_back(block.values[i]);
    }
  }
  if (sample.empty())
  {
    return 0.0;
  }
  auto quantile = [&sample](double q) {
    auto at = sample.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(sample.size() - 1));
    std::nth_element(sample.begin(), at, sample.end());
    return static_cast<double>(*at);
  };
  const double upper = quantile(0.75);
  return upper - quantile(0.25);
}

} // end namespace itk

#endif
