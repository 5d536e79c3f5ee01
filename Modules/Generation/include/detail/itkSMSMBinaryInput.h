/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMBinaryInput_h
#define itkSMSMBinaryInput_h

#include "itkImage.h"
#include "itkImageRegionConstIterator.h"
#include "itkImageRegionIterator.h"
#include "itkMacro.h"
#include "itkMultiThreaderBase.h"
#include "itkNumericTraits.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace itk
{

namespace SMSMBinaryInputDetail
{
/** The labels of a segmentation for a message: all of them when there are few ("3 labels (1, 2, 3)"), else
 * their count and range ("725 labels, from 1 to 1725"); `more` when the scan stopped counting at the first value
 * past its limit (values then holds the limit plus that one; lowest and highest still span every label). */
inline std::string
DescribeLabels(const std::vector<double> & values, bool more, double lowest, double highest)
{
  constexpr std::size_t listed = 24;
  std::ostringstream    out;
  if (more)
  {
    out << "more than " << (values.size() - 1) << " distinct values, from " << lowest << " to " << highest;
  }
  else if (values.size() > listed)
  {
    out << values.size() << " labels, from " << values.front() << " to " << values.back();
  }
  else
  {
    out << values.size() << (values.size() == 1 ? " label (" : " labels (");
    for (std::size_t i = 0; i < values.size(); ++i)
    {
      out << (i ? ", " : "") << values[i];
    }
    out << ")";
  }
  return out.str();
}

/** Returns the region of the image that holds its pixels; throws when the image is missing, has no voxels or
 * its pixels are not in memory. */
template <typename TImage>
typename TImage::RegionType
CheckedRegion(const TImage * image, const std::string & who)
{
  if (image == nullptr)
  {
    itkGenericExceptionMacro(<< who << ": no input image given.");
  }
  const typename TImage::RegionType largest = image->GetLargestPossibleRegion();
  if (largest.GetNumberOfPixels() == 0)
  {
    itkGenericExceptionMacro(<< who << ": the input image is empty (it has no voxels; size " << largest.GetSize()
                             << "). Give a segmentation with at least one voxel.");
  }
  if (!image->GetBufferedRegion().IsInside(largest))
  {
    itkGenericExceptionMacro(<< who << ": only part of the input image is in memory (buffered region "
                             << image->GetBufferedRegion().GetSize() << " of " << largest.GetSize()
                             << "); update the whole image first.");
  }
  return largest;
}
} // namespace SMSMBinaryInputDetail

/** Distinct pixel values of a scalar image (its whole largest possible region), in increasing order. NaN
 * values are skipped. Collecting stops once more than maxCount distinct values were seen, so a result with
 * more than maxCount entries means "more than maxCount values" (the entries are then the first values met in
 * memory order, sorted), and a noisy intensity image costs no more than a label image. Linear in voxels.
 *
 * \ingroup StableMassSpringModels */
template <typename TImage>
std::vector<double>
SMSMDistinctValues(const TImage * image, std::size_t maxCount)
{
  const typename TImage::RegionType region = SMSMBinaryInputDetail::CheckedRegion(image, "SMSMDistinctValues");
  std::set<double>                  values;
  bool                              haveLast = false;
  double                            last = 0.0;
  for (ImageRegionConstIterator<TImage> it(image, region); !it.IsAtEnd(); ++it)
  {
    const double v = static_cast<double>(it.Get());
    if (haveLast && v == last)
    {
      continue;
    }
    if (std::isnan(v))
    {
      continue;
    }
    haveLast = true;
    last = v;
    values.insert(v);
    if (values.size() > maxCount)
    {
      break;
    }
  }
  return std::vector<double>(values.begin(), values.end());
}

/** What SMSMScanSegmentation() found: the object's label and its bounding box.
 *
 * \ingroup StableMassSpringModels */
struct SMSMSegmentationScan
{
  /** The object's value in the input (the one non-zero value of a binary input, or the given label). */
  double label{ 0.0 };
  /** Object voxels. */
  std::size_t objectVoxels{ 0 };
  /** Bounding box of the object voxels: first and last grid position per axis, relative to the start of the
   * image's largest possible region. */
  std::size_t lower[3]{ 0, 0, 0 };
  std::size_t upper[3]{ 0, 0, 0 };
};

/** Validates a binary or label segmentation (see SMSMExtractObjectMask(), whose checks and messages it makes)
 * and returns the object's label and bounding box. One pass over the image; slices are scanned in parallel with
 * `threader` (a default one when null) and merged in order, so the result and the messages do not depend on the number
 * of threads. `progress` (may be empty) is called on the calling thread after every chunk of slices (at most 10 chunks,
 * each of at least about 4 M voxels) with the fraction done; it may throw (an abort) to stop the scan.
 *
 * \ingroup StableMassSpringModels */
template <typename TImage>
SMSMSegmentationScan
SMSMScanSegmentation(const TImage *                      input,
                     double                              objectLabel,
                     const std::string &                 who,
                     const std::function<void(double)> & progress = {},
                     MultiThreaderBase *                 threader = nullptr)
{
  static_assert(TImage::ImageDimension == 3, "SMSMScanSegmentation works on 3D images");
  using PixelType = typename TImage::PixelType;
  const typename TImage::RegionType region = SMSMBinaryInputDetail::CheckedRegion(input, who);
  if (std::isnan(objectLabel) || std::isinf(objectLabel))
  {
    itkGenericExceptionMacro(<< who << ": the object label " << objectLabel
                             << " is not a number; give the integer label of the object (0: binary input).");
  }
  const std::size_t nx = region.GetSize(0);
  const std::size_t ny = region.GetSize(1);
  const std::size_t nz = region.GetSize(2);
  const auto        indexOf = [&](std::size_t x, std::size_t y, std::size_t z) {
    typename TImage::IndexType index = region.GetIndex();
    index[0] += static_cast<IndexValueType>(x);
    index[1] += static_cast<IndexValueType>(y);
    index[2] += static_cast<IndexValueType>(z);
    return index;
  };

  // Each slice on its own (in parallel), then the slices in order: the result is that of one pass in memory
  // order. A slice keeps its first invalid voxel (NaN, infinite or non-integer), the first maxLabels + 1
  // distinct non-zero values in the order they appear (enough: merging slice after slice needs at most
  // maxLabels + 1 values not seen before, and at most that many of a slice's first values were seen before),
  // its counts and its bounding boxes. A voxel equal to the previous one needs no check.
  constexpr std::size_t maxLabels = 4096;
  struct Slice
  {
    bool             invalid{ false };
    double           invalidValue{ 0.0 };
    std::size_t      invalidAt[2]{ 0, 0 }; // x, y
    std::set<double> values;
    double           lowest{ std::numeric_limits<double>::infinity() };
    double           highest{ -std::numeric_limits<double>::infinity() };
    std::size_t      nonZero{ 0 };
    std::size_t      object{ 0 };
    std::size_t      nonZeroLower[2]{ 0, 0 }, nonZeroUpper[2]{ 0, 0 }; // x, y
    std::size_t      labelLower[2]{ 0, 0 }, labelUpper[2]{ 0, 0 };
  };
  std::vector<Slice> slices(nz);
  const auto         scanSlice = [&](std::size_t z) {
    Slice &     out = slices[z];
    bool        haveLast = false;
    double      last = 0.0;
    std::size_t nzLower[2]{ nx, ny }, nzUpper[2]{ 0, 0 }, lLower[2]{ nx, ny }, lUpper[2]{ 0, 0 };
    const auto  extend = [](std::size_t * lower, std::size_t * upper, std::size_t x0, std::size_t x1, std::size_t y) {
      lower[0] = std::min(lower[0], x0);
      upper[0] = std::max(upper[0], x1);
      lower[1] = std::min(lower[1], y);
      upper[1] = std::max(upper[1], y);
    };
    // Returns false at the slice's first invalid voxel.
    const auto check = [&](double v, std::size_t x, std::size_t y) {
      if (std::isnan(v) || std::isinf(v) || v != std::floor(v))
      {
        out.invalid = true;
        out.invalidValue = v;
        out.invalidAt[0] = x;
        out.invalidAt[1] = y;
        return false;
      }
      haveLast = true;
      last = v;
      if (v != 0.0)
      {
        out.lowest = std::min(out.lowest, v);
        out.highest = std::max(out.highest, v);
        if (out.values.size() <= maxLabels)
        {
          out.values.insert(v);
        }
      }
      return true;
    };
    for (std::size_t y = 0; y < ny && !out.invalid; ++y)
    {
      const PixelType * row = input->GetBufferPointer() + input->ComputeOffset(indexOf(0, y, z));
      std::size_t       nonZeroFirst = nx, nonZeroLast = 0, labelFirst = nx, labelLast = 0;
      for (std::size_t x = 0; x < nx; ++x)
      {
        const double v = static_cast<double>(row[x]);
        if (!(haveLast && v == last) && !check(v, x, y))
        {
          break;
        }
        if (v != 0.0)
        {
          ++out.nonZero;
          nonZeroFirst = std::min(nonZeroFirst, x);
          nonZeroLast = x;
        }
        if (objectLabel != 0.0 && v == objectLabel)
        {
          ++out.object;
          labelFirst = std::min(labelFirst, x);
          labelLast = x;
        }
      }
      if (nonZeroFirst < nx)
      {
        extend(nzLower, nzUpper, nonZeroFirst, nonZeroLast, y);
      }
      if (labelFirst < nx)
      {
        extend(lLower, lUpper, labelFirst, labelLast, y);
      }
    }
    std::copy(nzLower, nzLower + 2, out.nonZeroLower);
    std::copy(nzUpper, nzUpper + 2, out.nonZeroUpper);
    std::copy(lLower, lLower + 2, out.labelLower);
    std::copy(lUpper, lUpper + 2, out.labelUpper);
  };

  // Chunks of slices in parallel; the progress callback (which may throw) runs on this thread between chunks.
  MultiThreaderBase::Pointer localThreader;
  if (threader == nullptr)
  {
    localThreader = MultiThreaderBase::New();
    threader = localThreader;
  }
  // At most 10 chunks, each of at least about 4 M voxels (a hand-off to the threads costs more than scanning a
  // small chunk).
  const std::size_t minimumSlices =
    std::max<std::size_t>(1, (std::size_t{ 1 } << 22) / std::max<std::size_t>(1, nx * ny));
  const std::size_t chunk = std::max<std::size_t>(minimumSlices, (nz + 9) / 10);
  for (std::size_t z0 = 0; z0 < nz; z0 += chunk)
  {
    const std::size_t z1 = std::min(nz, z0 + chunk);
    threader->ParallelizeArray(
      z0, z1, [&](SizeValueType z) { scanSlice(z); }, nullptr);
    if (progress)
    {
      progress(static_cast<double>(z1) / static_cast<double>(nz));
    }
  }

  std::set<double> labels;
  bool             moreLabels = false;
  double           lowest = std::numeric_limits<double>::infinity();
  double           highest = -std::numeric_limits<double>::infinity();
  std::size_t      numberOfObjectVoxels = 0;
  std::size_t      numberOfNonZero = 0;
  std::size_t      nonZeroLower[3]{ nx, ny, nz }, nonZeroUpper[3]{ 0, 0, 0 };
  std::size_t      labelLower[3]{ nx, ny, nz }, labelUpper[3]{ 0, 0, 0 };
  const auto       merge = [](std::size_t *       lower,
                        std::size_t *       upper,
                        const std::size_t * sliceLower,
                        const std::size_t * sliceUpper,
                        std::size_t         z) {
    lower[0] = std::min(lower[0], sliceLower[0]);
    upper[0] = std::max(upper[0], sliceUpper[0]);
    lower[1] = std::min(lower[1], sliceLower[1]);
    upper[1] = std::max(upper[1], sliceUpper[1]);
    lower[2] = std::min(lower[2], z);
    upper[2] = std::max(upper[2], z);
  };
  for (std::size_t z = 0; z < nz; ++z)
  {
    const Slice & slice = slices[z];
    if (slice.invalid)
    {
      const double v = slice.invalidValue;
      const auto   index = indexOf(slice.invalidAt[0], slice.invalidAt[1], z);
      if (std::isnan(v))
      {
        itkGenericExceptionMacro(<< who << ": the segmentation holds NaN voxels (first at index " << index
                                 << "), so it is not a binary or label image. Give a segmentation with integer "
                                    "labels (0 = background).");
      }
      itkGenericExceptionMacro(<< who << ": the segmentation holds the value " << v << " at index " << index
                               << ", so it is not a binary or label image (labels are integers, 0 = background)."
                                  " Threshold it into a mask first.");
    }
    lowest = std::min(lowest, slice.lowest);
    highest = std::max(highest, slice.highest);
    for (auto value = slice.values.begin(); value != slice.values.end() && !moreLabels; ++value)
    {
      labels.insert(*value);
      moreLabels = labels.size() > maxLabels;
    }
    numberOfNonZero += slice.nonZero;
    numberOfObjectVoxels += slice.object;
    if (slice.nonZero > 0)
    {
      merge(nonZeroLower, nonZeroUpper, slice.nonZeroLower, slice.nonZeroUpper, z);
    }
    if (slice.object > 0)
    {
      merge(labelLower, labelUpper, slice.labelLower, slice.labelUpper, z);
    }
  }
  const std::vector<double> labelList(labels.begin(), labels.end());
  if (numberOfNonZero == 0)
  {
    itkGenericExceptionMacro(<< who << ": the segmentation is empty (all " << region.GetNumberOfPixels()
                             << " voxels are 0); give a segmentation that contains the object.");
  }
  SMSMSegmentationScan scan;
  scan.label = objectLabel;
  if (objectLabel == 0.0)
  {
    if (labelList.size() > 1)
    {
      itkGenericExceptionMacro(<< who << ": the segmentation has "
                               << SMSMBinaryInputDetail::DescribeLabels(labelList, moreLabels, lowest, highest)
                               << "; choose one with the label setting (SetInputObjectLabel).");
    }
    scan.label = labelList.front();
    scan.objectVoxels = numberOfNonZero;
    std::copy(nonZeroLower, nonZeroLower + 3, scan.lower);
    std::copy(nonZeroUpper, nonZeroUpper + 3, scan.upper);
  }
  else if (numberOfObjectVoxels == 0)
  {
    itkGenericExceptionMacro(<< who << ": label " << objectLabel << " is not in the segmentation, which has "
                             << SMSMBinaryInputDetail::DescribeLabels(labelList, moreLabels, lowest, highest)
                             << "; choose one of them with the label setting (SetInputObjectLabel).");
  }
  else
  {
    scan.objectVoxels = numberOfObjectVoxels;
    std::copy(labelLower, labelLower + 3, scan.lower);
    std::copy(labelUpper, labelUpper + 3, scan.upper);
  }
  return scan;
}

/** Validates a binary or label segmentation and returns the mask of its object: an image of type TMask with
 * the input's geometry (region, spacing, origin, direction), 1 on the object's voxels and 0 elsewhere.
 *
 * The object is the voxels equal to objectLabel; objectLabel 0 means "the input is binary": it must hold
 * exactly one non-zero value, and that value is the object. Any pixel type works, including float images
 * holding 0 and 1.
 *
 * Throws an itk::ExceptionObject whose message starts with `who` and says what is wrong and what to do:
 * the image has no voxels; the segmentation is empty (no non-zero voxel); the label is not in the
 * segmentation (the message lists the labels that are); objectLabel 0 but several labels (listed); NaN
 * voxels; non-integer values ("not a binary or label image"). Linear in voxels (two passes; the checks are
 * those of SMSMScanSegmentation()).
 *
 * \ingroup StableMassSpringModels */
template <typename TImage, typename TMask>
typename TMask::Pointer
SMSMExtractObjectMask(const TImage * input, double objectLabel, const std::string & who)
{
  static_assert(TImage::ImageDimension == TMask::ImageDimension,
                "SMSMExtractObjectMask: the mask must have the input's dimension");
  using MaskPixelType = typename TMask::PixelType;
  const SMSMSegmentationScan        scan = SMSMScanSegmentation(input, objectLabel, who);
  const double                      label = scan.label;
  const typename TImage::RegionType region = input->GetLargestPossibleRegion();

  typename TMask::Pointer mask = TMask::New();
  mask->CopyInformation(input);
  mask->SetRegions(region);
  mask->Allocate();
  ImageRegionConstIterator<TImage> in(input, region);
  ImageRegionIterator<TMask>       out(mask, region);
  for (; !in.IsAtEnd(); ++in, ++out)
  {
    out.Set(static_cast<double>(in.Get()) == label ? NumericTraits<MaskPixelType>::OneValue()
                                                   : NumericTraits<MaskPixelType>::ZeroValue());
  }
  return mask;
}

} // end namespace itk

#endif
