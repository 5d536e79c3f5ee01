/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMSensorAppearance_h
#define itkSMSMSensorAppearance_h

#include "detail/itkSMSMImageBlock.h"
#include "itkMultiThreaderBase.h"
#include "itkStableMassSpringModel.h"

namespace itk
{

/** How SMSMLearnSensorAppearance samples the sample image. */
struct SMSMAppearanceParameters
{
  /** Gaussian sigma of profile level 0 (mm); <= 0: one voxel of the sample (the geometric mean spacing). */
  double sigma{ 0.0 };
  /** Sample step of profile level 0 (mm); <= 0: one voxel of the sample. */
  double step{ 0.0 };
  /** Derivative samples each side of the mass: a profile has 2 halfLength + 1 of them. */
  unsigned int halfLength{ 3 };
  /** Profile levels (coarse to fine, each twice the sigma and step of the one below). */
  unsigned int levels{ 2 };
  /** An edge weaker than this fraction of the image's interquartile range is no edge: the sensor keeps an empty
   * (all-zero) profile and pulls nowhere. */
  double minimumEdgeFraction{ 0.05 };
};

/** \brief Learns what each sensor of a model saw in the sample image, so that it can look for the same in a new
 * image (DESIGN: sensors learn from the sample).
 *
 * - Contour sensors: a boundary profile per level l (see StableMassSpringModel::ProfileSettings): the sample
 *   image smoothed with sigma 2^l sigma, sampled along the sensor's rest normal (the area-weighted normal of its
 *   faces) at (k + 1/2) 2^l step, k = -m - 1 .. m, and differenced; the derivatives are normalised to a sum of
 *   absolute values of 1 and followed by that sum, the edge strength. The profile carries the sensor's own
 *   polarity and contrast, which differ around a real structure. A sensor whose profile leaves the image gets
 *   none (it falls back to a polarity search); one with no edge in the sample gets an all-zero profile (no force).
 * - Intensity sensors: a local target and tolerance: the median and 1.4826 x the median absolute deviation of
 *   the smoothed sample voxels of the sensor's own region (the group's source label in regions) within half
 *   the mean rest length of its springs (at least two voxels) of its position. The tolerance keeps at least half
 *   of the group's. Fewer than 8 voxels: the group's values stay.
 *
 * image is the sample intensity image and regions the region label image (RegionMarkingFilter) on the same
 * grid, both cut around the model (SMSMExtractImageBlock with the same box). threader (may be null: serial)
 * parallelises the smoothing; the result does not depend on it. Throws for blocks on different grids or an empty
 * image block.
 * \ingroup StableMassSpringModels */
void
SMSMLearnSensorAppearance(StableMassSpringModel &          model,
                          const SMSMImageBlock &           image,
                          const SMSMImageBlock &           regions,
                          const SMSMAppearanceParameters & parameters = SMSMAppearanceParameters{},
                          MultiThreaderBase *              threader = nullptr);

/** The physical margin (mm) around the model's bounding box that SMSMLearnSensorAppearance reads. */
double
SMSMAppearanceMargin(const SMSMAppearanceParameters & parameters, double voxelSize);

} // end namespace itk

#endif
