/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMAutomaticPlacement_h
#define itkSMSMAutomaticPlacement_h

#include "itkBinShrinkImageFilter.h"
#include "itkOrientImageFilter.h"
#include "itkImage.h"
#include "itkStableMassSpringModel.h"
#include "itkTransform.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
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
  /** Limits of the search: a pose whose isotropic scale or rotation angle lies outside them is never chosen. */
  double minimumScale{ 0.7 };
  double maximumScale{ 1.45 };
  double maximumRotationDegrees{ 60.0 };
  /** Poses whose metric is within this fraction of the best one match equally well; of those, the one that moves
   * the object least is chosen. */
  double metricTolerance{ 0.02 };
  /** Asked often while the placement runs, on the thread that called it (at every position of the global search
   * that thread scores, between its steps and at every iteration of the optimizer): once it returns true, the
   * placement stops and throws itk::ProcessAborted. Empty: never asked. SMSMRegistrationFilter sets it so that an
   * observer of its ProgressEvent can abort the placement with AbortGenerateDataOn(). */
  std::function<bool()> abortRequested;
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
  /** The metric of the final transform on the wide copy (the object in its anatomy; 0 without one). */
  double contextMetric{ 0.0 };
  /** False when the placement is not to be trusted: no pose within the search's limits matched (the model then
   * starts at rest: fallback is "rest"), the metric is weak, or the object lands partly outside the image. */
  bool trusted{ true };
  /** "rest" when no pose matched and the model starts at its rest position; empty otherwise. */
  std::string fallback;
  /** True when the rest position itself was the best start (no candidate matched better). */
  bool atRest{ false };
  /** Seconds spent (the downsampling of the image included, when SMSMFindAutomaticPlacement did it). */
  double seconds{ 0.0 };
  /** Why the placement may be unreliable, one sentence each (empty: nothing found). */
  std::vector<std::string> warnings;
};

/** Finds where a model lies in a new image from the model's placement copies (StableMassSpringModel::
 * PlacementImage and PlacementContext: coarse copies of the sample around the object, in the model's frame).
 *
 * The copies are the fixed images, so the transform maps model points to image points (ITK registration
 * transforms map fixed to moving points), the convention of SMSMRegistrationFilter's initial transform. The wide
 * copy (context: the object with a margin of its own size, at least 20 mm) is what tells a small structure from
 * its look-alikes; the tight copy (the object with a quarter of its size) fits it. A model without a context uses
 * the tight copy for both. Steps:
 * 1. a global search: the normalised mutual information (16 bins) between the wide copy and the image, both
 *    smoothed, over up to 400 of the copy's voxels, for the object's centre on a lattice over the whole image (step
 *    two coarse voxels, at most 4096 positions) and for 15 rotations about the object's centre (none, and
 *    +-candidateRotationDegrees about the axes and the diagonals); a position counts only when 70% of the points
 *    land inside the image;
 * 2. the refinedCandidates best distinct starts, and the rest position when the object lies in the image there,
 *    are refined on the wide copy by ImageRegistrationMethodv4 with a Similarity3DTransform centred on the object,
 *    Mattes mutual information (24 bins, a random 40% of the copy's voxels) and RegularStepGradientDescentOptimizerv4
 *    with scales from physical shifts (shrink 2, smoothing one coarse voxel);
 * 3. the choice: poses whose scale or rotation lies outside [minimumScale, maximumScale] and
 *    maximumRotationDegrees are out; of the rest, those whose final metric is within metricTolerance of the best
 *    match equally well, and the one that moves the object least (centre shift plus the arc of the rotation and
 *    the change of size at the object's radius) wins;
 * 4. the winner is refined on the tight copy (the object's mask dilated by 3 voxels as the metric's region) on two
 *    levels; a refinement that leaves the limits is not kept;
 * 5. optionally an affine refinement of the winner on the finest level.
 * Cost grows with the copies (about 40^3 voxels each) and the number of search positions, not with the image:
 * pass a copy downsampled to about the copy's spacing (SMSMDownsampleForPlacement).
 *
 * When no pose lies within the limits, the model starts at its rest position, with trusted false and fallback
 * "rest"; when the rest position lies outside the image too, an itk::ExceptionObject names the remedies. A weak
 * final metric (mutual information below 0.1) or a mask overlap below 90% also make the result untrusted, with a
 * warning. Throws when the model has no placement image, or when the copy cannot overlap the image by 70% anywhere.
 * \ingroup StableMassSpringModels */
SMSMAutomaticPlacementResult
SMSMPlaceAutomatically(const StableMassSpringModel::PlacementImage & placement,
                       const Image<float, 3> *                       image,
                       const SMSMAutomaticPlacementOptions &         options = {},
                       const StableMassSpringModel::PlacementImage & context = {});

/** How well a placement copy matches the image under a transform (model points to image points): the Mattes
 * mutual information (nats, positive, higher is better; 0 when too little of the copy lands in the image), over
 * the copy's object dilated by 3 voxels, or over all of it with wholeRegion (the wide copy). The image should be
 * downsampled to about the copy's spacing (SMSMDownsampleForPlacement). \ingroup StableMassSpringModels */
double
SMSMPlacementCopyMatch(const StableMassSpringModel::PlacementImage & copy,
                       bool                                          wholeRegion,
                       const Image<float, 3> *                       image,
                       const Transform<double, 3, 3> *               transform);

/** A float copy of an image averaged over bins of whole voxels, so that its spacing is about the given spacing
 * (never finer than the image's). \ingroup StableMassSpringModels */
template <typename TImage>
typename Image<float, 3>::Pointer
SMSMDownsampleForPlacement(const TImage * image, double spacing)
{
  using FloatImageType = Image<float, 3>;
  // The voxels in one storage order first (index axes along the world axes, OrientImageFilter's RAI), so that the
  // bins, and with them the placement, do not depend on how the image stores its axes.
  auto orient = OrientImageFilter<TImage, TImage>::New();
  orient->SetInput(image);
  orient->UseImageDirectionOn();
  orient->SetDesiredCoordinateOrientation(SpatialOrientation::ITK_COORDINATE_ORIENTATION_RAI);
  orient->Update();
  const TImage * oriented = orient->GetOutput();
  auto           shrink = BinShrinkImageFilter<TImage, FloatImageType>::New();
  shrink->SetInput(oriented);
  for (unsigned int d = 0; d < 3; ++d)
  {
    const double factor = std::floor(spacing / oriented->GetSpacing()[d] + 0.25);
    const auto   size = static_cast<double>(oriented->GetLargestPossibleRegion().GetSize(d));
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
                             "generated without one, have none), so it cannot place itself; place it at rest, "
                             "give an initial transform or landmarks, or generate the model again.");
  }
  if (image == nullptr)
  {
    itkGenericExceptionMacro("No image to place the model in.");
  }
  const auto                   start = std::chrono::steady_clock::now();
  const auto                   coarse = SMSMDownsampleForPlacement(image, model.GetPlacementImage().spacing[0]);
  SMSMAutomaticPlacementResult result =
    SMSMPlaceAutomatically(model.GetPlacementImage(), coarse, options, model.GetPlacementContext());
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

} // end namespace itk

#endif
