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
#include <ostream>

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

} // end namespace itk

#endif
