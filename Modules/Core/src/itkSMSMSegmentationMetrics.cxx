/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMSegmentationMetrics.h"

#include "itkBinaryThresholdImageFilter.h"
#include "itkImageRegionConstIterator.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkImageRegionIterator.h"
#include "itkMacro.h"
#include "itkSignedMaurerDistanceMapImageFilter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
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

std::string
SMSMLabelContent::Describe() const
{
  std::ostringstream out;
  if (more)
  {
    out << "more than " << labels.size() << " distinct values, from " << lowest << " to " << highest;
  }
  else if (!integer)
  {
    out << labels.size() << " distinct values, not all integers, from " << lowest << " to " << highest;
  }
  else if (labels.size() > 24)
  {
    out << labels.size() << " labels, from " << lowest << " to " << highest;
  }
  else
  {
    out << labels.size() << (labels.size() == 1 ? " label (" : " labels (");
    for (std::size_t i = 0; i < labels.size(); ++i)
    {
      out << (i ? ", " : "") << labels[i];
    }
    out << ")";
  }
  return out.str();
}

SMSMLabelContent
SMSMLabelsOf(const Image<float, 3> * image)
{
  if (image == nullptr)
  {
    itkGenericExceptionMacro("SMSMLabelsOf: the image is null.");
  }
  constexpr std::size_t maxLabels = 4096;
  SMSMLabelContent      content;
  std::set<double>      labels;
  double                lowest = std::numeric_limits<double>::infinity();
  double                highest = -std::numeric_limits<double>::infinity();
  const float *         voxels = image->GetBufferPointer();
  const std::size_t     n = image->GetBufferedRegion().GetNumberOfPixels();
  float                 last = 0.0f;
  for (std::size_t i = 0; i < n; ++i)
  {
    const float v = voxels[i];
    if (v == 0.0f || v == last)
    {
      continue;
    }
    last = v;
    lowest = std::min(lowest, static_cast<double>(v));
    highest = std::max(highest, static_cast<double>(v));
    content.integer = content.integer && std::floor(v) == v;
    if (labels.size() < maxLabels)
    {
      labels.insert(v);
    }
    else if (labels.count(v) == 0)
    {
      content.more = true;
    }
  }
  content.labels.assign(labels.begin(), labels.end());
  content.lowest = labels.empty() ? 0.0 : lowest;
  content.highest = labels.empty() ? 0.0 : highest;
  return content;
}

namespace
{
/** The mask of the voxels equal to `label` (every non-zero voxel when it is NaN) in `region` of the image, as an
 * image of its own that covers that region (in the same place in the world). */
Image<unsigned char, 3>::Pointer
MaskOf(const Image<float, 3> * image, double label, const Image<float, 3>::RegionType & region)
{
  auto                               mask = Image<unsigned char, 3>::New();
  Image<unsigned char, 3>::PointType origin;
  image->TransformIndexToPhysicalPoint(region.GetIndex(), origin);
  mask->SetRegions(Image<unsigned char, 3>::RegionType(region.GetSize()));
  mask->SetSpacing(image->GetSpacing());
  mask->SetDirection(image->GetDirection());
  mask->SetOrigin(origin);
  mask->Allocate();
  const bool                                   all = std::isnan(label);
  ImageRegionConstIterator<Image<float, 3>>    in(image, region);
  ImageRegionIterator<Image<unsigned char, 3>> out(mask, mask->GetLargestPossibleRegion());
  for (; !in.IsAtEnd(); ++in, ++out)
  {
    const float v = in.Get();
    out.Set((all ? v != 0.0f : static_cast<double>(v) == label) ? 1 : 0);
  }
  return mask;
}

/** The bounding box of the voxels equal to `label` in either image, padded by one voxel (within the image). */
Image<float, 3>::RegionType
BoxOf(const Image<float, 3> * a, const Image<float, 3> * b, double label)
{
  const auto                 largest = a->GetLargestPossibleRegion();
  Image<float, 3>::IndexType lower = largest.GetUpperIndex();
  Image<float, 3>::IndexType upper = largest.GetIndex();
  bool                       found = false;
  for (const Image<float, 3> * image : { a, b })
  {
    for (ImageRegionConstIteratorWithIndex<Image<float, 3>> it(image, largest); !it.IsAtEnd(); ++it)
    {
      if (static_cast<double>(it.Get()) == label)
      {
        found = true;
        for (unsigned int d = 0; d < 3; ++d)
        {
          lower[d] = std::min(lower[d], it.GetIndex()[d]);
          upper[d] = std::max(upper[d], it.GetIndex()[d]);
        }
      }
    }
  }
  if (!found)
  {
    return largest;
  }
  Image<float, 3>::RegionType box;
  for (unsigned int d = 0; d < 3; ++d)
  {
    lower[d] = std::max(lower[d] - 1, largest.GetIndex()[d]);
    upper[d] = std::min(upper[d] + 1, largest.GetUpperIndex()[d]);
    box.SetIndex(d, lower[d]);
    box.SetSize(d, static_cast<SizeValueType>(upper[d] - lower[d] + 1));
  }
  return box;
}
} // namespace

SMSMLabelEvaluation
SMSMEvaluateSegmentation(const Image<float, 3> * reference, const Image<float, 3> * segmentation, double label)
{
  if (reference == nullptr || segmentation == nullptr)
  {
    itkGenericExceptionMacro("SMSMEvaluateSegmentation: the reference or the segmentation is null.");
  }
  // The grids first, so that a wrong pair is told as such before its labels are compared.
  CheckSameGrid(SMSMNonZeroMask(reference), SMSMNonZeroMask(segmentation));
  SMSMLabelEvaluation    result;
  const SMSMLabelContent ref = SMSMLabelsOf(reference);
  const SMSMLabelContent seg = SMSMLabelsOf(segmentation);
  const auto             whole = reference->GetLargestPossibleRegion();
  if (!std::isnan(label))
  {
    if (!std::isfinite(label))
    {
      itkGenericExceptionMacro("The label " << label << " is not a number; give the integer label to compare.");
    }
    if (!std::binary_search(ref.labels.begin(), ref.labels.end(), label))
    {
      itkGenericExceptionMacro("Label " << label << " is not in the reference, which has " << ref.Describe()
                                        << "; give one of its labels with --label / label=.");
    }
    const bool segmentationHasLabel = std::binary_search(seg.labels.begin(), seg.labels.end(), label);
    if (!segmentationHasLabel && !seg.IsBinary())
    {
      itkGenericExceptionMacro("Label " << label << " is not in the segmentation, which has " << seg.Describe()
                                        << " (not a binary mask either); give the segmentation of label " << label
                                        << ", or a binary mask of it.");
    }
    result.label = label;
    result.metrics = ComputeSMSMSegmentationMetrics(MaskOf(reference, label, whole),
                                                    MaskOf(segmentation, segmentationHasLabel ? label : NAN, whole));
    return result;
  }
  result.metrics = ComputeSMSMSegmentationMetrics(SMSMNonZeroMask(reference), SMSMNonZeroMask(segmentation));
  for (const auto & entry : { std::make_pair("reference", &ref), std::make_pair("segmentation", &seg) })
  {
    if (entry.second->more || !entry.second->integer)
    {
      result.warnings.push_back(std::string("The ") + entry.first + " holds " + entry.second->Describe() +
                                ": it looks like an intensity image (a CT or MRI), not a segmentation, and all its "
                                "non-zero voxels were compared; give a binary mask or a label map (and --label / "
                                "label= for one structure).");
    }
  }
  if (ref.IsLabelMap() && seg.IsLabelMap())
  {
    std::set<double> labels(ref.labels.begin(), ref.labels.end());
    labels.insert(seg.labels.begin(), seg.labels.end());
    for (const double l : labels)
    {
      const auto box = BoxOf(reference, segmentation, l);
      result.perLabel.emplace_back(
        l, ComputeSMSMSegmentationMetrics(MaskOf(reference, l, box), MaskOf(segmentation, l, box)));
    }
  }
  else if (ref.IsLabelMap() != seg.IsLabelMap() && (ref.IsBinary() || seg.IsBinary()))
  {
    const bool        referenceIsMap = ref.IsLabelMap();
    const std::string map = referenceIsMap ? "reference" : "segmentation";
    const std::string binary = referenceIsMap ? "segmentation" : "reference";
    result.warnings.push_back("The " + map + " has " + (referenceIsMap ? ref : seg).Describe() + " but the " + binary +
                              " is a binary mask: all non-zero voxels were compared, not one structure; give "
                              "--label / label= with the " +
                              map + "'s label of the structure.");
  }
  return result;
}

} // end namespace itk
