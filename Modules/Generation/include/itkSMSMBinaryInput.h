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
#include "itkNumericTraits.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace itk
{

namespace SMSMBinaryInputDetail
{
/** "1, 2, 3" for the first values of a list, with ", ..." when the list was cut. */
inline std::string
JoinValues(const std::vector<double> & values, std::size_t maxShown, bool more)
{
  std::ostringstream out;
  for (std::size_t i = 0; i < values.size() && i < maxShown; ++i)
  {
    out << (i ? ", " : "") << values[i];
  }
  if (more || values.size() > maxShown)
  {
    out << ", ...";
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
 * voxels; non-integer values ("not a binary or label image"). Linear in voxels (two passes).
 *
 * \ingroup StableMassSpringModels */
template <typename TImage, typename TMask>
typename TMask::Pointer
SMSMExtractObjectMask(const TImage * input, double objectLabel, const std::string & who)
{
  static_assert(TImage::ImageDimension == TMask::ImageDimension,
                "SMSMExtractObjectMask: the mask must have the input's dimension");
  using MaskPixelType = typename TMask::PixelType;
  const typename TImage::RegionType region = SMSMBinaryInputDetail::CheckedRegion(input, who);
  if (std::isnan(objectLabel) || std::isinf(objectLabel))
  {
    itkGenericExceptionMacro(<< who << ": the object label " << objectLabel
                             << " is not a number; give the integer label of the object (0: binary input).");
  }

  // First pass: NaN, non-integer values and the distinct labels (a few suffice for the messages).
  constexpr std::size_t maxLabels = 64;
  std::set<double>      labels;
  bool                  moreLabels = false;
  bool                  haveLast = false;
  double                last = 0.0;
  std::size_t           numberOfObjectVoxels = 0;
  std::size_t           numberOfNonZero = 0;
  for (ImageRegionConstIterator<TImage> it(input, region); !it.IsAtEnd(); ++it)
  {
    const double v = static_cast<double>(it.Get());
    if (v != 0.0)
    {
      ++numberOfNonZero;
    }
    if (objectLabel != 0.0 && v == objectLabel)
    {
      ++numberOfObjectVoxels;
    }
    if (haveLast && v == last)
    {
      continue;
    }
    if (std::isnan(v))
    {
      itkGenericExceptionMacro(<< who << ": the segmentation holds NaN voxels (first at index " << it.GetIndex()
                               << "), so it is not a binary or label image. Give a segmentation with integer "
                                  "labels (0 = background).");
    }
    if (std::isinf(v) || v != std::floor(v))
    {
      itkGenericExceptionMacro(<< who << ": the segmentation holds the value " << v << " at index " << it.GetIndex()
                               << ", so it is not a binary or label image (labels are integers, 0 = background)."
                                  " Threshold it into a mask first.");
    }
    haveLast = true;
    last = v;
    if (v != 0.0 && !moreLabels)
    {
      labels.insert(v);
      if (labels.size() > maxLabels)
      {
        moreLabels = true;
      }
    }
  }
  const std::vector<double> labelList(labels.begin(), labels.end());
  if (numberOfNonZero == 0)
  {
    itkGenericExceptionMacro(<< who << ": the segmentation is empty (all " << region.GetNumberOfPixels()
                             << " voxels are 0); give a segmentation that contains the object.");
  }
  double label = objectLabel;
  if (objectLabel == 0.0)
  {
    if (labelList.size() > 1)
    {
      itkGenericExceptionMacro(<< who << ": the segmentation has " << (moreLabels ? "more than " : "")
                               << (moreLabels ? maxLabels : labelList.size()) << " labels ("
                               << SMSMBinaryInputDetail::JoinValues(labelList, 12, moreLabels)
                               << "); choose one with SetInputObjectLabel / --label.");
    }
    label = labelList.front();
    numberOfObjectVoxels = numberOfNonZero;
  }
  else if (numberOfObjectVoxels == 0)
  {
    itkGenericExceptionMacro(<< who << ": label " << objectLabel << " is not in the segmentation; its labels are "
                             << SMSMBinaryInputDetail::JoinValues(labelList, 12, moreLabels) << ".");
  }

  // Second pass: the mask.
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
