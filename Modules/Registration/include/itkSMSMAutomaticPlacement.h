/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMAutomaticPlacement_h
#define itkSMSMAutomaticPlacement_h

#include "itkBinShrinkImageFilter.h"
#include "itkImage.h"
#include "itkStableMassSpringModel.h"
#include "itkTransform.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

namespace itk
{

/** Settings of the automatic placement (SMSMPlaceAutomatically). */
struct SMSMAutomaticPlacementOptions
{
  /** After the similarity, refine an affine transform (12 parameters) from it. */
  bool affine{ false };
  /** Rotation (degrees) of the candidate starts tried by the global search about the three axes and the four
   * diagonals (both senses), besides no rotation. 0: no rotated starts. */
  double candidateRotationDegrees{ 22.0 };
  /** Starts refined by the multi-resolution registration (the best of the global search, distinct). */
  unsigned int refinedCandidates{ 4 };
  /** Seed of the metric's random sampling (placement is deterministic for a given seed). */
  unsigned int seed{ 1 };
};

/** What SMSMPlaceAutomatically found. */
struct SMSMAutomaticPlacementResult
{
  /** Maps model points to image (world) points, as SMSMRegistrationFilter's initial transform: a
   * Similarity3DTransform, or an AffineTransform with options.affine. */
  Transform<double, 3, 3>::Pointer transform;
  /** Mattes mutual information of the final transform (ITK's sign: negative, lower is better). */
  double metric{ 0.0 };
  /** The same metric at the identity (the model at its rest position), when the rest position overlaps the image
   * (0 otherwise). */
  double restMetric{ 0.0 };
  /** Isotropic scale of the similarity (for an affine: cube root of the determinant). */
  double scale{ 1.0 };
  /** Rotation angle of the similarity (degrees) and length of the motion of the object's centre (mm). */
  double rotationDegrees{ 0.0 };
  double centreShift{ 0.0 };
  /** Fraction of the model's object mask that lands inside the image. */
  double overlap{ 0.0 };
  /** Seconds spent (the downsampling of the image included, when SMSMFindAutomaticPlacement did it). */
  double seconds{ 0.0 };
  /** Why the placement may be unreliable, one sentence each (empty: nothing found). */
  std::vector<std::string> warnings;
};

/** Finds where a model lies in a new image from the model's placement image (StableMassSpringModel::
 * PlacementImage, a coarse copy of the sample around the object, in the model's frame).
 *
 * The placement image is the fixed image, so the transform maps model points to image points (ITK registration
 * transforms map fixed to moving points), the convention of SMSMRegistrationFilter's initial transform. Steps:
 * 1. a global search: the normalised mutual information (16 bins) between the placement image and the image,
 *    both smoothed, over the voxels of the object mask dilated by 3 voxels, for the object's centre on a lattice
 *    over the whole image (step two coarse voxels, at most 4096 positions) and for 15 rotations about the object's
 *    centre (none, and +-candidateRotationDegrees about the axes and the diagonals); a position counts only when
 *    70% of the mask lands inside the image;
 * 2. the refinedCandidates best distinct starts are refined by ImageRegistrationMethodv4 with a
 *    Similarity3DTransform centred on the object, Mattes mutual information (24 bins, the dilated mask as the
 *    fixed mask, a random 40% of its voxels) and RegularStepGradientDescentOptimizerv4 with scales from physical
 *    shifts, on two levels (shrink 2 and 1, smoothing 1 and 0 coarse voxels); the best final metric wins;
 * 3. optionally an affine refinement of the winner on the finest level.
 * Cost grows with the placement image (about 40^3 voxels) and the number of search positions, not with the image:
 * pass a copy downsampled to about the placement image's spacing (SMSMDownsampleForPlacement).
 *
 * Warnings: a weak final metric (mutual information below 0.1 or not better than at rest), a mask overlap below
 * 90%, a scale outside [0.7, 1.45]. Throws an itk::ExceptionObject when the model has no placement image, or
 * when the placement image (the object with its margin) cannot overlap the image by 70% anywhere: the message
 * suggests --placement rest or --initial-transform.
 * \ingroup StableMassSpringModels */
SMSMAutomaticPlacementResult
SMSMPlaceAutomatically(const StableMassSpringModel::PlacementImage & placement,
                       const Image<float, 3> *                       image,
                       const SMSMAutomaticPlacementOptions &         options = {});

/** A float copy of an image averaged over bins of whole voxels, so that its spacing is about the given spacing
 * (never finer than the image's). \ingroup StableMassSpringModels */
template <typename TImage>
typename Image<float, 3>::Pointer
SMSMDownsampleForPlacement(const TImage * image, double spacing)
{
  using FloatImageType = Image<float, 3>;
  auto shrink = BinShrinkImageFilter<TImage, FloatImageType>::New();
  shrink->SetInput(image);
  for (unsigned int d = 0; d < 3; ++d)
  {
    const double factor = std::floor(spacing / image->GetSpacing()[d] + 0.25);
    const auto   size = static_cast<double>(image->GetLargestPossibleRegion().GetSize(d));
    shrink->SetShrinkFactor(d, static_cast<unsigned int>(std::clamp(factor, 1.0, std::max(1.0, size / 4.0))));
  }
  shrink->Update();
  typename FloatImageType::Pointer result = shrink->GetOutput();
  result->DisconnectPipeline();
  return result;
}

/** SMSMPlaceAutomatically on a copy of the image downsampled to the model's placement image's spacing, timed
 * as a whole. \ingroup StableMassSpringModels */
template <typename TImage>
SMSMAutomaticPlacementResult
SMSMFindAutomaticPlacement(const StableMassSpringModel &         model,
                           const TImage *                        image,
                           const SMSMAutomaticPlacementOptions & options = {})
{
  if (!model.HasPlacementImage())
  {
    itkGenericExceptionMacro("The model has no placement image (models of format version 1 and 2, and models "
                             "generated with --no-placement-image, have none), so it cannot place itself; "
                             "use --placement rest, --initial-transform or --landmarks, or generate the model "
                             "again.");
  }
  if (image == nullptr)
  {
    itkGenericExceptionMacro("No image to place the model in.");
  }
  const auto                   start = std::chrono::steady_clock::now();
  const auto                   coarse = SMSMDownsampleForPlacement(image, model.GetPlacementImage().spacing[0]);
  SMSMAutomaticPlacementResult result = SMSMPlaceAutomatically(model.GetPlacementImage(), coarse, options);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

} // end namespace itk

#endif
