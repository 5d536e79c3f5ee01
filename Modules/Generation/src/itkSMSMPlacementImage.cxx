/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMPlacementImage.h"

#include "itkBinShrinkImageFilter.h"
#include "itkBinaryThresholdImageFilter.h"
#include "itkImageRegionConstIterator.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkNearestNeighborInterpolateImageFunction.h"
#include "itkRegionOfInterestImageFilter.h"
#include "itkResampleImageFilter.h"
#include "itkSmoothingRecursiveGaussianImageFilter.h"

#include <algorithm>
#include <cmath>

namespace itk
{
namespace
{
using FloatImageType = Image<float, 3>;
using LabelImageType = Image<unsigned char, 3>;

/** The index region of an image that holds the physical box [lower, upper] grown by pad voxels, clipped to the
 * image; empty when they do not meet. */
template <typename TImage>
typename TImage::RegionType
BoxRegion(const TImage * image, const SMSMVector3 & lower, const SMSMVector3 & upper, double pad)
{
  const auto & largest = image->GetLargestPossibleRegion();
  double       lo[3] = { 1e300, 1e300, 1e300 };
  double       hi[3] = { -1e300, -1e300, -1e300 };
  for (unsigned int corner = 0; corner < 8; ++corner)
  {
    typename TImage::PointType p;
    for (unsigned int a = 0; a < 3; ++a)
    {
      p[a] = ((corner >> a) & 1u) ? upper[a] : lower[a];
    }
    ContinuousIndex<double, 3> index;
    image->TransformPhysicalPointToContinuousIndex(p, index);
    for (unsigned int a = 0; a < 3; ++a)
    {
      lo[a] = std::min(lo[a], index[a]);
      hi[a] = std::max(hi[a], index[a]);
    }
  }
  typename TImage::RegionType region;
  for (unsigned int a = 0; a < 3; ++a)
  {
    const double first = std::max<double>(largest.GetIndex(a), std::floor(lo[a] - pad));
    const double last = std::min<double>(largest.GetUpperIndex()[a], std::ceil(hi[a] + pad));
    if (last < first)
    {
      return typename TImage::RegionType();
    }
    region.SetIndex(a, static_cast<IndexValueType>(first));
    region.SetSize(a, static_cast<SizeValueType>(last - first + 1));
  }
  return region;
}
} // namespace

StableMassSpringModel::PlacementImage
SMSMMakePlacementImage(const FloatImageType * intensity,
                       const LabelImageType * regions,
                       const SMSMVector3 &    objectLower,
                       const SMSMVector3 &    objectUpper,
                       unsigned int           targetVoxels,
                       double                 marginFactor,
                       double                 minimumMargin)
{
  if (regions == nullptr)
  {
    itkGenericExceptionMacro("Cannot make a placement image without the sample's regions.");
  }
  double largest = 0.0;
  for (unsigned int a = 0; a < 3; ++a)
  {
    largest = std::max(largest, objectUpper[a] - objectLower[a]);
  }
  if (!(largest > 0.0) || !std::isfinite(largest))
  {
    itkGenericExceptionMacro("Cannot make a placement image: the object's box is empty.");
  }
  // The box: the object's with a margin, within the sample's physical extent.
  const double margin = std::max(minimumMargin, marginFactor * largest);
  SMSMVector3  lower;
  SMSMVector3  upper;
  SMSMVector3  sampleLower{ 1e300, 1e300, 1e300 };
  SMSMVector3  sampleUpper{ -1e300, -1e300, -1e300 };
  const auto & region = regions->GetLargestPossibleRegion();
  for (unsigned int corner = 0; corner < 8; ++corner)
  {
    LabelImageType::IndexType index = region.GetIndex();
    for (unsigned int a = 0; a < 3; ++a)
    {
      if ((corner >> a) & 1u)
      {
        index[a] += static_cast<IndexValueType>(region.GetSize(a)) - 1;
      }
    }
    LabelImageType::PointType p;
    regions->TransformIndexToPhysicalPoint(index, p);
    for (unsigned int a = 0; a < 3; ++a)
    {
      sampleLower[a] = std::min(sampleLower[a], p[a]);
      sampleUpper[a] = std::max(sampleUpper[a], p[a]);
    }
  }
  const auto & sampleSpacing = regions->GetSpacing();
  const double finest = std::min({ sampleSpacing[0], sampleSpacing[1], sampleSpacing[2] });
  double       boxLargest = 0.0;
  for (unsigned int a = 0; a < 3; ++a)
  {
    lower[a] = std::max(objectLower[a] - margin, sampleLower[a]);
    upper[a] = std::min(objectUpper[a] + margin, sampleUpper[a]);
    if (!(upper[a] > lower[a]))
    {
      itkGenericExceptionMacro("Cannot make a placement image: the object's box does not meet the sample image.");
    }
    boxLargest = std::max(boxLargest, upper[a] - lower[a]);
  }
  const double spacing = std::max(boxLargest / std::max(4u, targetVoxels), finest);

  StableMassSpringModel::PlacementImage placement;
  FloatImageType::SizeType              size;
  for (unsigned int a = 0; a < 3; ++a)
  {
    placement.size[a] =
      static_cast<std::uint32_t>(std::clamp(std::floor((upper[a] - lower[a]) / spacing) + 1.0, 2.0, 1024.0));
    size[a] = placement.size[a];
    // Centre the grid in the box.
    placement.origin[a] = 0.5 * (lower[a] + upper[a]) - 0.5 * spacing * (placement.size[a] - 1);
    placement.spacing[a] = spacing;
  }
  placement.direction.SetIdentity();
  placement.fromMask = intensity == nullptr;

  // The source of the intensities: the sample image, or the object mask as 0/1 floats.
  const double            sigma = 0.5 * spacing;
  const double            padVoxels = 3.0 * sigma / finest + 2.0;
  FloatImageType::Pointer source;
  if (intensity != nullptr)
  {
    auto roi = RegionOfInterestImageFilter<FloatImageType, FloatImageType>::New();
    roi->SetInput(intensity);
    roi->SetRegionOfInterest(BoxRegion(intensity, lower, upper, padVoxels));
    roi->Update();
    source = roi->GetOutput();
  }
  else
  {
    auto roi = RegionOfInterestImageFilter<LabelImageType, LabelImageType>::New();
    roi->SetInput(regions);
    roi->SetRegionOfInterest(BoxRegion(regions, lower, upper, padVoxels));
    auto binary = BinaryThresholdImageFilter<LabelImageType, FloatImageType>::New();
    binary->SetInput(roi->GetOutput());
    binary->SetLowerThreshold(1);
    binary->SetInsideValue(1.0f);
    binary->SetOutsideValue(0.0f);
    binary->Update();
    source = binary->GetOutput();
  }
  source->DisconnectPipeline();
  // The smoothing's width is many sample voxels on a fine grid: averaging blocks of up to sigma first keeps the
  // result (the blur grows by about 4%) at a fraction of the cost.
  using ShrinkType = BinShrinkImageFilter<FloatImageType, FloatImageType>;
  ShrinkType::ShrinkFactorsType factors;
  for (unsigned int a = 0; a < 3; ++a)
  {
    const SizeValueType extent = source->GetLargestPossibleRegion().GetSize(a);
    factors[a] = static_cast<unsigned int>(std::clamp<SizeValueType>(
      static_cast<SizeValueType>(sigma / source->GetSpacing()[a]), 1, std::max<SizeValueType>(1, extent / 4)));
  }
  if (factors[0] * factors[1] * factors[2] > 1)
  {
    auto shrink = ShrinkType::New();
    shrink->SetInput(source);
    shrink->SetShrinkFactors(factors);
    shrink->Update();
    source = shrink->GetOutput();
    source->DisconnectPipeline();
  }
  bool smoothable = true;
  for (unsigned int a = 0; a < 3; ++a)
  {
    smoothable = smoothable && source->GetLargestPossibleRegion().GetSize(a) >= 4;
  }
  if (smoothable && spacing > finest)
  {
    auto smooth = SmoothingRecursiveGaussianImageFilter<FloatImageType, FloatImageType>::New();
    smooth->SetInput(source);
    smooth->SetSigma(sigma);
    smooth->Update();
    source = smooth->GetOutput();
    source->DisconnectPipeline();
  }
  FloatImageType::PointType     origin;
  FloatImageType::SpacingType   spacings;
  FloatImageType::DirectionType direction;
  direction.SetIdentity();
  for (unsigned int a = 0; a < 3; ++a)
  {
    origin[a] = placement.origin[a];
    spacings[a] = spacing;
  }
  {
    auto resample = ResampleImageFilter<FloatImageType, FloatImageType>::New();
    resample->SetInput(source);
    resample->SetInterpolator(LinearInterpolateImageFunction<FloatImageType, double>::New());
    resample->SetSize(size);
    resample->SetOutputOrigin(origin);
    resample->SetOutputSpacing(spacings);
    resample->SetOutputDirection(direction);
    resample->SetDefaultPixelValue(0.0f);
    resample->Update();
    const FloatImageType * out = resample->GetOutput();
    placement.intensities.reserve(placement.GetNumberOfVoxels());
    for (ImageRegionConstIterator<FloatImageType> it(out, out->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
    {
      placement.intensities.push_back(std::isfinite(it.Get()) ? it.Get() : 0.0f);
    }
  }
  {
    auto resample = ResampleImageFilter<LabelImageType, LabelImageType>::New();
    resample->SetInput(regions);
    resample->SetInterpolator(NearestNeighborInterpolateImageFunction<LabelImageType, double>::New());
    resample->SetSize(size);
    resample->SetOutputOrigin(origin);
    resample->SetOutputSpacing(spacings);
    resample->SetOutputDirection(direction);
    resample->SetDefaultPixelValue(0);
    resample->Update();
    const LabelImageType * out = resample->GetOutput();
    placement.mask.reserve(placement.GetNumberOfVoxels());
    for (ImageRegionConstIterator<LabelImageType> it(out, out->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
    {
      placement.mask.push_back(it.Get() > 0 ? 1 : 0);
    }
    // Every object voxel also marks the coarse voxel it lies in, so that an object thinner than the coarse grid
    // (a rod, a shell, a plate) keeps its mask.
    for (ImageRegionConstIteratorWithIndex<LabelImageType> it(regions,
                                                              BoxRegion(regions, objectLower, objectUpper, 1.0));
         !it.IsAtEnd();
         ++it)
    {
      if (it.Get() == 0)
      {
        continue;
      }
      LabelImageType::PointType p;
      regions->TransformIndexToPhysicalPoint(it.GetIndex(), p);
      LabelImageType::IndexType index;
      if (out->TransformPhysicalPointToIndex(p, index))
      {
        placement.mask[out->ComputeOffset(index)] = 1;
      }
    }
  }
  if (std::none_of(placement.mask.begin(), placement.mask.end(), [](std::uint8_t v) { return v != 0; }))
  {
    itkGenericExceptionMacro("Cannot make a placement image: the object vanishes on the coarse grid of " << spacing
                                                                                                         << " mm.");
  }
  return placement;
}

} // end namespace itk
