/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMSegmentationQuality_h
#define itkSMSMSegmentationQuality_h

#include "detail/itkSMSMRigidFit.h"
#include "itkSMSMAutomaticPlacement.h"
#include "itkStableMassSpringModel.h"

#include <string>
#include <vector>

namespace itk
{

/** \class SMSMSegmentationQuality
 * \brief How far a segmentation by a Stable Mass-Spring Model can be trusted: a score in [0, 1] from what the run
 * knows, its parts, and a per-mass quality.
 *
 * The parts, each mapped to a factor in [0, 1] by a linear ramp between a good and a bad value:
 * - support: the share of contour sensors whose match has a confidence of at least 0.5 at the end (factor 1 at
 *   0.5 and more, 0 at 0.1 and less): a result the image does not show is a guess of the shape prior;
 * - strain: the RMS deviation of the spring lengths from their rest lengths after the best uniform scale, relative
 *   to the RMS rest length (1 at 0.1, 0 at 0.4): a model torn apart by its sensors has left its shape;
 * - scale: |ln| of the final size (RMS radius) relative to the sample's (1 at 0.2, 0 at 0.6);
 * - drift: the motion of the centroid during the adaptation relative to the RMS radius (1 at 0.25, 0 at 0.75): the
 *   adaptation should refine the placement, not move the model somewhere else;
 * - anatomy: how well the model's placement copies (the sample around the object) match the image at the
 *   result's pose (the similarity from the rest shape to the final masses), as mutual information, the better of
 *   the tight and the wide copy (1 at 0.25 nats, 0 at 0.1; 1 for models without a placement image): a model that
 *   adapted to the wrong place, or to an image that does not show the structure, finds other anatomy there;
 *   halved when automatic placement was not trusted;
 * - fidelity: the Dice of the model's own voxelised rest shape with its sample (recorded at generation as
 *   generator.fidelity_dice; 1 at 0.9, 0 at 0.7; 1 when not recorded): a model that cannot reproduce its sample
 *   cannot segment a new image better, which happens when the sample is a few voxels across.
 * The score is the product of the factors, so one failing part is enough to lower it, and a result is marked for
 * review when the score is below ReviewThreshold (0.5). The thresholds were calibrated on the INIA19 benchmark
 * (Documentation/benchmarks/real-mri-broad.md), failures included.
 *
 * The per-mass quality is the mean confidence of the contour sensors among the mass and its spring neighbours
 * (the support share for masses without contour neighbours): where the model is colored low, the image did not
 * show its boundary.
 * \ingroup StableMassSpringModels */
struct SMSMSegmentationQuality
{
  static constexpr double ReviewThreshold = 0.5;

  double score{ 0.0 };
  bool   review{ true };
  double confidentContourShare{ 0.0 };
  double strain{ 0.0 };
  double scaleChange{ 0.0 };
  double drift{ 0.0 };
  /** Mutual information (nats) of the wide placement copy and the image at the result's pose; -1: not known. */
  double anatomyMatch{ -1.0 };
  /** The model's fidelity Dice (generator.fidelity_dice); -1: the model does not record it. */
  double modelFidelity{ -1.0 };
  /** The factors of the score: support, strain, scale, drift, anatomy, fidelity. */
  double factors[6]{ 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
  /** The parts that lowered the score most, one phrase each (empty when the score is 1). */
  std::vector<std::string> reasons;
  std::vector<float>       massQuality;
};

/** Assesses a segmentation: model is the input model (rest shape, springs), initial and final the mass positions
 * after placement and after adaptation, confidences the contour sensors' last confidences (one per mass, see
 * SMSMDynamicsEngine::GetContourConfidences), placement the automatic placement's result or null when none ran,
 * anatomyMatch the wide copy's match at the result's pose (SMSMPlacementCopyMatch) or -1 when not known.
 * \ingroup StableMassSpringModels */
SMSMSegmentationQuality
SMSMAssessSegmentation(const StableMassSpringModel &        model,
                       const std::vector<SMSMVector3> &     initial,
                       const std::vector<SMSMVector3> &     final,
                       const std::vector<double> &          confidences,
                       const SMSMAutomaticPlacementResult * placement,
                       double                               anatomyMatch = -1.0);

/** The match of the model's placement copies (the better of the tight and the wide one) with the image at the
 * pose of a result: the similarity that maps the model's rest shape onto the final mass positions (Umeyama). image is
 * the image downsampled for placement (SMSMDownsampleForPlacement); -1 when the model has no placement image or the
 * pose cannot be fitted. \ingroup StableMassSpringModels */
double
SMSMResultAnatomyMatch(const StableMassSpringModel &    model,
                       const std::vector<SMSMVector3> & final,
                       const Image<float, 3> *          image);

} // end namespace itk

#endif
