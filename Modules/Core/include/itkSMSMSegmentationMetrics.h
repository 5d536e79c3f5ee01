/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMSegmentationMetrics_h
#define itkSMSMSegmentationMetrics_h

#include "itkImage.h"

#include <cstddef>
#include <limits>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace itk
{

/** \brief Overlap and surface-distance measures of a segmentation against a reference.
 *
 * - dice = 2 |R n S| / (|R| + |S|), jaccard = |R n S| / |R u S| (voxel counts; non-zero voxels are object);
 * - the distances (mm) are measured between the two object \em boundaries: the object voxels with a face
 *   neighbour (6-neighbourhood) outside the object or outside the image. For every boundary voxel of one
 *   image the Euclidean distance (physical spacing and direction honoured) to the closest boundary voxel
 *   centre of the other image is taken, in both directions, and the two sets are pooled:
 *   hausdorff is the maximum, hausdorff95 the 95th percentile (linear interpolation between the sorted
 *   distances) and meanSurfaceDistance the mean of the pooled distances.
 *
 * Empty masks: when both the reference and the segmentation are empty they agree perfectly, so dice and jaccard
 * are 1 and the three distances are 0. When only one of them is empty, dice and jaccard are 0 and the three
 * distances are +infinity (there is no surface to measure against; `smsm evaluate --json` writes null).
 *
 * \ingroup StableMassSpringModels
 */
struct SMSMSegmentationMetrics
{
  double      dice{ 0.0 };
  double      jaccard{ 0.0 };
  double      hausdorff{ 0.0 };
  double      hausdorff95{ 0.0 };
  double      meanSurfaceDistance{ 0.0 };
  std::size_t referenceVoxels{ 0 };
  std::size_t segmentationVoxels{ 0 };
  /** Voxels that are object in both images. */
  std::size_t intersectionVoxels{ 0 };
};

std::ostream &
operator<<(std::ostream & os, const SMSMSegmentationMetrics & metrics);

/** Computes the SMSMSegmentationMetrics of a segmentation against a reference. Both images must lie on
 * the same grid (size, spacing, origin and direction within a relative tolerance of 1e-5 of the spacing);
 * otherwise an itk::ExceptionObject names the property that differs (resample one image onto the
 * other's grid first, e.g. with nearest-neighbour interpolation). Null images throw as well.
 *
 * The result does not depend on the number of threads.
 *
 * \par References
 * Dice L.R.: "Measures of the Amount of Ecologic Association Between Species", Ecology 26(3), 1945.
 * Huttenlocher D.P. et al.: "Comparing images using the Hausdorff distance", IEEE PAMI 15(9), 1993.
 *
 * \ingroup StableMassSpringModels
 */
SMSMSegmentationMetrics
ComputeSMSMSegmentationMetrics(const Image<unsigned char, 3> * reference, const Image<unsigned char, 3> * segmentation);

/** The binary mask (1 where the image is not 0, NaN included; 0 elsewhere) of any label or binary image read as
 * float, on its grid: what ComputeSMSMSegmentationMetrics compares.
 * \ingroup StableMassSpringModels */
Image<unsigned char, 3>::Pointer
SMSMNonZeroMask(const Image<float, 3> * image);

/** What an image given as a segmentation holds: its distinct non-zero values (sorted; at most 4096, then `more`),
 * whether they are all integers, and the lowest and highest of them (over every voxel, also past 4096 values).
 * \ingroup StableMassSpringModels */
struct SMSMLabelContent
{
  std::vector<double> labels;
  bool                more{ false };
  bool                integer{ true };
  double              lowest{ 0.0 };
  double              highest{ 0.0 };
  /** At most one non-zero value, an integer: a binary mask. */
  bool
  IsBinary() const
  {
    return !more && integer && labels.size() <= 1;
  }
  /** Several integer labels, not too many to list: a label map (an atlas). */
  bool
  IsLabelMap() const
  {
    return !more && integer && labels.size() > 1;
  }
  /** "3 labels (1, 2, 7)", "725 labels, from 1 to 1725", "more than 4096 distinct values, from -1024 to 3071". */
  std::string
  Describe() const;
};

SMSMLabelContent
SMSMLabelsOf(const Image<float, 3> * image);

/** The result of SMSMEvaluateSegmentation(). */
struct SMSMLabelEvaluation
{
  /** Of the object: label `label` (when given), else every non-zero voxel. */
  SMSMSegmentationMetrics metrics;
  /** The label compared (NaN when none was given). */
  double label{ std::numeric_limits<double>::quiet_NaN() };
  /** When both images are label maps and no label was given: the metrics of every label of either, in order. */
  std::vector<std::pair<double, SMSMSegmentationMetrics>> perLabel;
  /** What the numbers do not say by themselves, one line each: a label map compared with a binary mask as a
   * whole, an image that looks like intensities rather than a segmentation. */
  std::vector<std::string> warnings;
};

/** Compares a segmentation with a reference on the same grid, either of which may be a binary mask or a label
 * map (an atlas), with the measures of ComputeSMSMSegmentationMetrics().
 *
 * - `label` given (finite): the reference's object is its voxels equal to `label`; the segmentation's are its
 *   voxels equal to `label` when it holds that label, else its non-zero voxels when it is a binary mask (the
 *   output of a segmentation). The label missing from the reference, or a segmentation with several labels but
 *   not this one, throws an itk::ExceptionObject that lists the labels (or their count and range).
 * - no label (NaN): every non-zero voxel is object. When both are label maps, perLabel holds the measures of each
 *   label (computed on the label's bounding box, padded by one voxel). When one is a label map and the other a
 *   binary mask, or an image holds non-integer values or more than 4096 of them (an intensity image such as a
 *   CT given as a segmentation), a warning says so and what to give instead.
 * \ingroup StableMassSpringModels */
SMSMLabelEvaluation
SMSMEvaluateSegmentation(const Image<float, 3> * reference,
                         const Image<float, 3> * segmentation,
                         double                  label = std::numeric_limits<double>::quiet_NaN());

} // end namespace itk

#endif
