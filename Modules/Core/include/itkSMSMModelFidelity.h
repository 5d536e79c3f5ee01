/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMModelFidelity_h
#define itkSMSMModelFidelity_h

#include "detail/itkSMSMImageBlock.h"
#include "itkStableMassSpringModel.h"

namespace itk
{

/** The fidelity of a model's rest shape to the segmentation it was made from: the Dice coefficient between the
 * voxelised surface (its faces in their current positions, after refinementLevels rounds of curved subdivision,
 * as SMSMRegistrationFilter voxelises a result) and the voxels of regions whose value is label. A model cannot
 * segment better than its rest shape allows, so this is the ceiling of its segmentations. regions must hold the
 * whole object (cut with a margin around the model). Throws for a model without faces or an empty block.
 * \ingroup StableMassSpringModels */
double
SMSMModelFidelity(const StableMassSpringModel & model,
                  const SMSMImageBlock &        regions,
                  int                           label,
                  unsigned int                  refinementLevels = 2);

/** The thickness of an object (mm): 3 V / A with V the volume of the voxels of regions whose value is label and A
 * the area of their faces that border other voxels (or the block's edge). Voxel faces overestimate a smooth
 * surface's area by 3/2 on average over orientations, so this is about 2 V / A for the true area: the thickness
 * of an oblique plate, two thirds of the radius of a ball (an axis-aligned plate, whose voxel faces are its true
 * area, gives 1.5 times its thickness). 0 for an empty object.
 * \ingroup StableMassSpringModels */
double
SMSMObjectThickness(const SMSMImageBlock & regions, int label);

} // end namespace itk

#endif
