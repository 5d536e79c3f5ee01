/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMPlacementImage_h
#define itkSMSMPlacementImage_h

#include "itkImage.h"
#include "detail/itkSMSMVectorMath.h"
#include "itkStableMassSpringModel.h"

namespace itk
{

/** The compact sample copy a model carries for automatic placement (StableMassSpringModel::PlacementImage).
 *
 * The box is the object's axis-aligned physical box [objectLower, objectUpper] grown on every side by a margin of
 * marginFactor times its largest extent (at least minimumMargin mm), intersected with the sample image: the
 * defaults (a quarter, 5 mm) make the tight copy that placement refines on; the generator also stores a wide copy
 * (its own extent, at least 20 mm: StableMassSpringModel::GetPlacementContext) for the global search. The grid is
 * isotropic and world-aligned, with the spacing that puts targetVoxels voxels across the box's largest extent, but
 * never finer than the sample's finest spacing. The intensities are the sample image smoothed with a Gaussian of sigma
 * half the coarse spacing (against aliasing) and resampled linearly; the mask is the sample's object (regions > 0:
 * object and inner region), resampled by nearest neighbour, together with every coarse voxel that holds an object
 * voxel (so that a rod, shell or plate thinner than the coarse grid keeps its mask). Without an intensity image (null),
 * the intensities are the object mask smoothed the same way (fromMask is then set), so a model of a binary sample
 * places itself on images whose object is brighter than its surroundings.
 *
 * Throws an itk::ExceptionObject when the object box is empty or does not meet the sample.
 * \ingroup StableMassSpringModels */
StableMassSpringModel::PlacementImage
SMSMMakePlacementImage(const Image<float, 3> *         intensity,
                       const Image<unsigned char, 3> * regions,
                       const SMSMVector3 &             objectLower,
                       const SMSMVector3 &             objectUpper,
                       unsigned int                    targetVoxels = 40,
                       double                          marginFactor = 0.25,
                       double                          minimumMargin = 5.0);

} // end namespace itk

#endif
