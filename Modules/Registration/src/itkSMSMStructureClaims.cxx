/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "detail/itkSMSMStructureClaims.h"

#include "itkBinaryThresholdImageFilter.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkRegionOfInterestImageFilter.h"
#include "itkSignedMaurerDistanceMapImageFilter.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace itk
{

SMSMStructureClaim::SMSMStructureClaim(const MaskType *        mask,
                                       const ImageRegion<3> &  region,
                                       const Image<float, 3> * image)
{
  // The depth: ITK's signed Maurer distance of the voxels outside V_s as its object is, inside V_s, the distance to
  // the nearest voxel centre outside it (the filter gives 0 on its object's border voxels, so V_s itself as the
  // object would give its border voxels the depth 0).
  auto crop = RegionOfInterestImageFilter<MaskType, MaskType>::New();
  crop->SetInput(mask);
  crop->SetRegionOfInterest(region);
  auto outside = BinaryThresholdImageFilter<MaskType, MaskType>::New();
  outside->SetInput(crop->GetOutput());
  outside->SetLowerThreshold(0);
  outside->SetUpperThreshold(0);
  outside->SetInsideValue(1);
  outside->SetOutsideValue(0);
  auto distance = SignedMaurerDistanceMapImageFilter<MaskType, DepthType>::New();
  distance->SetInput(outside->GetOutput());
  distance->SetBackgroundValue(0);
  distance->InsideIsPositiveOff();
  distance->SquaredDistanceOff();
  distance->UseImageSpacingOn();
  distance->SetNumberOfWorkUnits(1);
  distance->Update();
  m_Depth = distance->GetOutput();
  m_Depth->DisconnectPipeline();
  const auto & spacing = mask->GetSpacing();
  m_Tie = 1e-4 * std::min(spacing[0], std::min(spacing[1], spacing[2]));

  std::vector<float> values;
  for (ImageRegionConstIteratorWithIndex<MaskType> it(mask, region); !it.IsAtEnd(); ++it)
  {
    if (it.Get() != 0)
    {
      values.push_back(image->GetPixel(it.GetIndex()));
    }
  }
  if (values.empty())
  {
    return;
  }
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  m_Median = *middle;
  for (float & v : values)
  {
    v = static_cast<float>(std::abs(v - m_Median));
  }
  std::nth_element(values.begin(), middle, values.end());
  m_Sigma = 1.4826 * *middle;
}

double
SMSMStructureClaim::Depth(const Image<float, 3>::PointType & x) const
{
  DepthType::IndexType index;
  return m_Depth->TransformPhysicalPointToIndex(x, index) ? std::max(0.0f, m_Depth->GetPixel(index)) : 0.0;
}

double
SMSMStructureClaim::Misfit(double intensity) const
{
  const double deviation = std::abs(intensity - m_Median);
  return m_Sigma > 0.0 ? deviation / m_Sigma : (deviation > 0.0 ? NumericTraits<double>::max() : 0.0);
}

bool
SMSMStructureClaim::Wins(const SMSMStructureClaim &         a,
                         const SMSMStructureClaim &         b,
                         const Image<float, 3>::PointType & x,
                         double                             I)
{
  const double da = a.Depth(x);
  const double db = b.Depth(x);
  if (std::abs(da - db) > std::max(a.m_Tie, b.m_Tie))
  {
    return da > db;
  }
  return a.Misfit(I) < b.Misfit(I);
}

} // end namespace itk
