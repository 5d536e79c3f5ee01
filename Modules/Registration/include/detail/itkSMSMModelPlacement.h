/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMModelPlacement_h
#define itkSMSMModelPlacement_h

#include "detail/itkSMSMRigidFit.h"
#include "itkStableMassSpringModel.h"
#include "itkTransform.h"

#include <vector>

namespace itk
{

/** Places a model's masses in an image: each mass position X_i (model coordinates) goes to T(X_i)
 * (transform may be null: identity); then, when landmark pairs are given (modelLandmarks in model
 * coordinates, imageLandmarks in image world coordinates, >= 4 pairs, not collinear), a similarity fitted
 * from T(modelLandmarks) to imageLandmarks (Umeyama, no reflection) is applied, followed by a thin-plate
 * spline correction interpolating the remaining landmark residuals, so each model landmark lands on its
 * image landmark. Throws an itk::ExceptionObject naming the problem (different counts, fewer than 4
 * pairs, collinear or coincident landmarks, non-finite results).
 * \ingroup StableMassSpringModels */
std::vector<SMSMVector3>
SMSMPlaceModel(const StableMassSpringModel &         model,
               const Transform<double, 3, 3> *       transform,
               const std::vector<Point<double, 3>> & modelLandmarks,
               const std::vector<Point<double, 3>> & imageLandmarks,
               SMSMSimilarityTransform *             fittedSimilarity = nullptr);

} // end namespace itk

#endif
