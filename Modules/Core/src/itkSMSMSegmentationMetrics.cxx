/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMSegmentationMetrics.h"

#include "itkBinaryThresholdImageFilter.h"
#include "itkMacro.h"
#include "itkSignedMaurerDistanceMapImageFilter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace itk
{
namespace
{
using MaskImageType = Image<unsigned char, 3>;
using DistanceImageType = Image<float, 3>;

std::string
MatrixText(const MaskImageType::DirectionType & m)
{
  std::ostringstream out;
  out << "[";
  for (unsigned int r = 0; r < 3; ++r)
  {
    out << (r ? ", [" : "[") << m[r][0] << ", " << m[r][1] << ", " << m[r][2] << "]";
  }
  out << "]";
  return out.str();
}

void
CheckSameGrid(const MaskImageType * reference, const MaskImageType * segmentation)
{
  const auto & refRegion = reference->GetLargestPossibleRegion();
  const auto & segRegion = segmentation->GetLargestPossibleRegion();
  if (refRegion.GetSize() != segRegion.GetSize() || refRegion.GetIndex() != segRegion.GetIndex())
  {
    itkGenericExceptionMacro("The reference and the segmentation are on different grids: the reference has "
                             << refRegion.GetSize() << " voxels starting at index " << refRegion.GetIndex()
                             << ", the segmentation " << segRegion.GetSize() << " starting at " << segRegion.GetIndex()
                             << ". Resample the segmentation onto the reference's grid first (nearest neighbour).");
  }
  const auto & rs = reference->GetSpacing();
  const auto & ss = segmentation->GetSpacing();
  double       minSpacing = std::numeric_limits<double>::infinity();
  for (unsigned int d = 0; d < 3; ++d)
  {
    minSpacing = std::min(minSpacing, rs[d]);
    if (std::abs(rs[d] - ss[d]) > 1e-4 * std::max(rs[d], ss[d]))
    {
      itkGenericExceptionMacro(
        "The reference and the segmentation are on different grids: their spacing differs (reference "
        << rs << " mm, segmentation " << ss
        << " mm). Resample the segmentation onto the reference's grid first (nearest neighbour).");
    }
  }
  const auto & ro = reference->GetOrigin();
  const auto & so = segmentation->GetOrigin();
  for (unsigned int d = 0; d < 3; ++d)
  {
    if (std::abs(ro[d] - so[d]) > 1e-4 * minSpacing)
    {
      itkGenericExceptionMacro(
        "The reference and the segmentation are on different grids: their origin differs (reference "
        << ro << ", segmentation " << so
        << "). Resample the segmentation onto the reference's grid first (nearest neighbour).");
    }
  }
  const auto & rd = reference->GetDirection();
  const auto & sd = segmentation->GetDirection();
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      if (std::abs(rd[r][c] - sd[r][c]) > 1e-4)
      {
        itkGenericExceptionMacro(
          "The reference and the segmentation are on different grids: their direction cosines "
          "differ (reference "
          << MatrixText(rd) << ", segmentation " << MatrixText(sd)
          << "). Resample the segmentation onto the reference's grid first (nearest neighbour).");
      }
    }
  }
}

/** Linear offsets of the object voxels that have a face neighbour outside the object or the image. */
std::vector<std::size_t>
BoundaryVoxels(const MaskImageType * image)
{
  const auto               size = image->GetBufferedRegion().GetSize();
  const std::size_t        nx = size[0];
  const std::size_t        ny = size[1];
  const std::size_t        nz = size[2];
  const unsigned char *    buffer = image->GetBufferPointer();
  std::vector<std::size_t> result;
  for (std::size_t z = 0; z < nz; ++z)
  {
    for (std::size_t y = 0; y < ny; ++y)
    {
      for (std::size_t x = 0; x < nx; ++x)
      {
        const std::size_t i = x + nx * (y + ny * z);
        if (buffer[i] == 0)
        {
          continue;
        }
        const bool boundary = x == 0 || y == 0 || z == 0 || x + 1 == nx || y + 1 == ny || z + 1 == nz ||
                              buffer[i - 1] == 0 || buffer[i + 1] == 0 || buffer[i - nx] == 0 || buffer[i + nx] == 0 ||
                              buffer[i - nx * ny] == 0 || buffer[i + nx * ny] == 0;
        if (boundary)
        {
          result.push_back(i);
        }
      }
    }
  }
  return result;
}

/** Distance (mm) from every voxel to the closest of the given voxels (0 on them). */
DistanceImageType::Pointer
DistanceToVoxels(const MaskImageType * grid, const std::vector<std::size_t> & voxels)
{
  auto marks = MaskImageType::New();
  marks->CopyInformation(grid);
  marks->SetRegions(grid->GetBufferedRegion());
  marks->Allocate(true);
  unsigned char * buffer = marks->GetBufferPointer();
  for (const std::size_t i : voxels)
  {
    buffer[i] = 1;
  }
  using DistanceFilterType = SignedMaurerDistanceMapImageFilter<MaskImageType, DistanceImageType>;
  auto distance = DistanceFilterType::New();
  distance->SetInput(marks);
  distance->SetUseImageSpacing(true);
  distance->SetSquaredDistance(false);
  distance->SetInsideIsPositive(false);
  distance->SetBackgroundValue(0);
  distance->Update();
  return distance->GetOutput();
}
} // namespace

std::ostream &
operator<<(std::ostream & os, const SMSMSegmentationMetrics & m)
{
  return os << "Dice " << m.dice << ", Jaccard " << m.jaccard << ", Hausdorff " << m.hausdorff << " mm, 95% Hausdorff "
            << m.hausdorff95 << " mm, mean surface distance " << m.meanSurfaceDistance << " mm (reference "
            << m.referenceVoxels << " voxels, segmentation " << m.segmentationVoxels << ", both "
            << m.intersectionVoxels << ")";
}

SMSMSegmentationMetrics
ComputeSMSMSegmentationMetrics(const Image<unsigned char, 3> * reference, const Image<unsigned char, 3> * segmentation)
{
  if (reference == nullptr || segmentation == nullptr)
  {
    itkGenericExceptionMacro("ComputeSMSMSegmentationMetrics: the "
                             << (reference == nullptr ? "reference" : "segmentation") << " image is missing (null).");
  }
  CheckSameGrid(reference, segmentation);
  if (reference->GetBufferedRegion() != reference->GetLargestPossibleRegion() ||
      segmentation->GetBufferedRegion() != segmentation->GetLargestPossibleRegion())
  {
    itkGenericExceptionMacro("ComputeSMSMSegmentationMetrics: the images must be fully buffered (call Update() on "
                             "the filters that produce them).");
  }

  SMSMSegmentationMetrics result;
  const std::size_t       n = reference->GetBufferedRegion().GetNumberOfPixels();
  const unsigned char *   r = reference->GetBufferPointer();
  const unsigned char *   s = segmentation->GetBufferPointer();
  for (std::size_t i = 0; i < n; ++i)
  {
    const bool inR = r[i] != 0;
    const bool inS = s[i] != 0;
    result.referenceVoxels += inR;
    result.segmentationVoxels += inS;
    result.intersectionVoxels += (inR && inS);
  }
  const double infinity = std::numeric_limits<double>::infinity();
  if (result.referenceVoxels == 0 && result.segmentationVoxels == 0)
  {
    // Two empty sets agree: a perfect score, no distance between them.
    result.dice = 1.0;
    result.jaccard = 1.0;
    return result;
  }
  if (result.referenceVoxels == 0 || result.segmentationVoxels == 0)
  {
    result.hausdorff = infinity;
    result.hausdorff95 = infinity;
    result.meanSurfaceDistance = infinity;
    return result;
  }
  const double unionVoxels =
    static_cast<double>(result.referenceVoxels + result.segmentationVoxels - result.intersectionVoxels);
  result.dice = 2.0 * static_cast<double>(result.intersectionVoxels) /
                static_cast<double>(result.referenceVoxels + result.segmentationVoxels);
  result.jaccard = static_cast<double>(result.intersectionVoxels) / unionVoxels;

  const std::vector<std::size_t> refBoundary = BoundaryVoxels(reference);
  const std::vector<std::size_t> segBoundary = BoundaryVoxels(segmentation);
  const auto                     toRef = DistanceToVoxels(reference, refBoundary);
  const auto                     toSeg = DistanceToVoxels(reference, segBoundary);
  std::vector<double>            pooled;
  pooled.reserve(refBoundary.size() + segBoundary.size());
  const float * dRef = toRef->GetBufferPointer();
  const float * dSeg = toSeg->GetBufferPointer();
  // Voxels of the marked set itself have a signed distance <= 0: their distance to the set is 0.
  for (const std::size_t i : refBoundary)
  {
    pooled.push_back(std::max(0.0, static_cast<double>(dSeg[i])));
  }
  for (const std::size_t i : segBoundary)
  {
    pooled.push_back(std::max(0.0, static_cast<double>(dRef[i])));
  }
  std::sort(pooled.begin(), pooled.end());
  double sum = 0.0;
  for (const double d : pooled)
  {
    sum += d;
  }
  result.hausdorff = pooled.back();
  result.meanSurfaceDistance = sum / static_cast<double>(pooled.size());
  const double      rank = 0.95 * static_cast<double>(pooled.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, pooled.size() - 1);
  result.hausdorff95 = pooled[lo] + (rank - static_cast<double>(lo)) * (pooled[hi] - pooled[lo]);
  return result;
}

Image<unsigned char, 3>::Pointer
SMSMNonZeroMask(const Image<float, 3> * image)
{
  if (image == nullptr)
  {
    itkGenericExceptionMacro("SMSMNonZeroMask: the image is null.");
  }
  // Inside [0, 0] is background; everything else (NaN too, which no interval holds) is object.
  auto threshold = BinaryThresholdImageFilter<Image<float, 3>, Image<unsigned char, 3>>::New();
  threshold->SetInput(image);
  threshold->SetLowerThreshold(0.0f);
  threshold->SetUpperThreshold(0.0f);
  threshold->SetInsideValue(0);
  threshold->SetOutsideValue(1);
  threshold->Update();
  Image<unsigned char, 3>::Pointer mask = threshold->GetOutput();
  mask->DisconnectPipeline();
  return mask;
}

} // end namespace itk
