/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "detail/itkSMSMModelPlacement.h"

#include "itkMacro.h"
#include "itkThinPlateSplineKernelTransform.h"

#include <cmath>

namespace itk
{

std::vector<SMSMVector3>
SMSMPlaceModel(const StableMassSpringModel &         model,
               const Transform<double, 3, 3> *       transform,
               const std::vector<Point<double, 3>> & modelLandmarks,
               const std::vector<Point<double, 3>> & imageLandmarks,
               SMSMSimilarityTransform *             fittedSimilarity)
{
  auto apply = [transform](const Point<double, 3> & p) -> SMSMVector3 {
    const Point<double, 3> q = transform != nullptr ? transform->TransformPoint(p) : p;
    return { q[0], q[1], q[2] };
  };
  std::vector<SMSMVector3> positions(model.GetNumberOfMasses());
  for (std::size_t i = 0; i < positions.size(); ++i)
  {
    positions[i] = apply(model.GetMasses()[i].position);
  }
  if (modelLandmarks.size() != imageLandmarks.size())
  {
    itkGenericExceptionMacro("Cannot place the model: " << modelLandmarks.size() << " model landmarks but "
                                                        << imageLandmarks.size()
                                                        << " image landmarks; give them in corresponding pairs.");
  }
  if (!modelLandmarks.empty())
  {
    if (modelLandmarks.size() < 4)
    {
      itkGenericExceptionMacro("Cannot place the model from " << modelLandmarks.size()
                                                              << " landmark pairs: at least 4 pairs are needed "
                                                                 "(a similarity plus an elastic correction).");
    }
    std::vector<SMSMVector3> source(modelLandmarks.size());
    std::vector<SMSMVector3> target(imageLandmarks.size());
    for (std::size_t i = 0; i < source.size(); ++i)
    {
      source[i] = apply(modelLandmarks[i]);
      target[i] = { imageLandmarks[i][0], imageLandmarks[i][1], imageLandmarks[i][2] };
    }
    SMSMSimilarityTransform similarity;
    try
    {
      similarity = SMSMFitSimilarity(source, target, true);
    }
    catch (const ExceptionObject & e)
    {
      itkGenericExceptionMacro("Cannot place the model from the landmarks: " << e.GetDescription());
    }
    if (fittedSimilarity != nullptr)
    {
      *fittedSimilarity = similarity;
    }
    std::vector<SMSMVector3> centres(source.size());
    double                   largest = 0.0;
    for (std::size_t i = 0; i < source.size(); ++i)
    {
      centres[i] = similarity.Apply(source[i]);
      for (unsigned int c = 0; c < 3; ++c)
      {
        largest = std::max(largest, std::abs(target[i][c] - centres[i][c]));
      }
    }
    // The elastic correction: ITK's 3D thin-plate spline (kernel |r|, with an affine part) from the fitted landmarks
    // to the image landmarks.
    using SplineType = ThinPlateSplineKernelTransform<double, 3>;
    auto       spline = SplineType::New();
    const bool elastic = largest > 1e-9;
    if (elastic)
    {
      auto fitted = SplineType::PointSetType::New();
      auto wanted = SplineType::PointSetType::New();
      for (std::size_t i = 0; i < centres.size(); ++i)
      {
        for (std::size_t j = 0; j < i; ++j)
        {
          if (!(std::hypot(
                  centres[i][0] - centres[j][0], centres[i][1] - centres[j][1], centres[i][2] - centres[j][2]) > 1e-9))
          {
            itkGenericExceptionMacro("Cannot place the model from the landmarks: landmarks "
                                     << j << " and " << i << " coincide; landmarks must be distinct points.");
          }
        }
        fitted->SetPoint(i, SplineType::InputPointType(centres[i].data()));
        wanted->SetPoint(i, SplineType::InputPointType(target[i].data()));
      }
      spline->SetSourceLandmarks(fitted);
      spline->SetTargetLandmarks(wanted);
      spline->ComputeWMatrix();
    }
    for (SMSMVector3 & p : positions)
    {
      p = similarity.Apply(p);
      if (elastic)
      {
        const SplineType::OutputPointType q = spline->TransformPoint(SplineType::InputPointType(p.data()));
        p = { q[0], q[1], q[2] };
      }
    }
  }
  for (std::size_t i = 0; i < positions.size(); ++i)
  {
    if (!std::isfinite(positions[i][0]) || !std::isfinite(positions[i][1]) || !std::isfinite(positions[i][2]))
    {
      itkGenericExceptionMacro("Cannot place the model: mass " << i
                                                               << " maps to a non-finite position; check the "
                                                                  "initial transform and the landmarks.");
    }
  }
  return positions;
}

} // end namespace itk
