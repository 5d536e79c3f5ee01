/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMOtsuBaseline_h
#define itkSMSMOtsuBaseline_h

#include "itkImage.h"

namespace itk
{

/** The simple method an SMSM segmentation is compared with: Otsu's threshold of the image, then the largest
 * face-connected component of the bright (brightObject true) or dark class. Returns a 0/1 image on the
 * image's grid; `threshold` (if given) receives Otsu's threshold. Throws for an empty or constant image.
 * \ingroup StableMassSpringModels */
Image<unsigned char, 3>::Pointer
SMSMOtsuLargestComponent(const Image<float, 3> * image, bool brightObject = true, double * threshold = nullptr);

} // end namespace itk

#endif
