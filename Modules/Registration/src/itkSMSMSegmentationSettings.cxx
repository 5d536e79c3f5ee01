/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMSegmentationSettings.h"

#include "itkContinuousIndex.h"

#include <cmath>
#include <sstream>

namespace itk
{

const std::vector<SMSMSetting> &
SMSMSegmentationSettings::Table()
{
  // One row per setting (SMSMSetting::ParseTable): name | kind | default | default text | unit | setter | excludes |
  // documentation.
  static const std::vector<SMSMSetting> table = SMSMSetting::ParseTable(R"(
placement | choice auto rest none | | auto when the model has a placement image and neither an initial transform nor
  landmarks are given, else none | | SetAutomaticPlacement | | Where the model starts: auto (it places itself from its
  placement image), rest (where it lay in the sample), none (the initial transform or landmarks, else rest)
placement_affine | flag | off | | | SMSMAutomaticPlacementOptions::affine | | Automatic placement: refine an affine
  transform after the similarity
frame | choice world model mass | | the model's | | SetTorsionFrame | | Torsion reference frame: world resists
  rotation, model follows the whole model, mass each neighbourhood
iterations | number [0, 100000000] whole | 1000 | | steps | SetMaximumNumberOfIterations | | Maximum number of
  iterations (0: place and voxelise only)
spring_weight | number [0, 1e6] | 20 | | | SetSpringWeight | | Spring weight: resistance to changes of size
torsion_weight | number [0, 1e6] | 25 | | | SetTorsionWeight | | Torsion weight: resistance to changes of shape
intensity_weight | number [0, 1e6] | 6 | | | SetIntensitySensorWeight | | Intensity sensor weight: pull of the
  volumetric sensors towards their targets
contour_weight | number [0, 1e6] | 30 | | | SetContourSensorWeight | | Contour sensor weight: pull of the surface
  sensors towards edges
damping | number [0, 1e6] | 4 | | 1/time | SetDamping | | Damping (implicit: any value is stable)
time_step | number [1e-9, 1e6] | 0.05 | | | SetTimeStep | | Integration time step (any value is stable)
size_invariant | flag | on | | | SizeInvariantOn | absolute_size | Rest lengths relative to the current model size
  (the default)
absolute_size | flag | off | | | SizeInvariantOff | size_invariant | Rest lengths as in the model (it keeps the
  sample's size; the original SMSM)
max_scale_change | number [0, 10] | 0.25 | | | SetMaximumScaleChange | | Size-invariant mode: the model's size stays
  within 1/(1+B) and 1+B of the sample's
profile_correlation | number [-1, 0.99] | 0.5 | | | SetProfileMinimumCorrelation | | Learned contour profiles: the
  correlation a candidate edge needs
no_profiles | flag | off | | | UseProfilesOff | | Ignore the model's learned contour profiles: contour sensors look
  for edges of their polarity
convergence_tolerance | number [0, 1e6] | 0.005 | | mm | SetConvergenceTolerance | | Converged when no mass moved more
  than this during 5 consecutive steps
)");
  return table;
}

void
SMSMSegmentationSettings::CheckPlacementSettings(bool transformOrLandmarksGiven) const
{
  this->Validate();
  const std::string placement = this->GetChoice("placement");
  if (!placement.empty() && placement != "none" && transformOrLandmarksGiven)
  {
    throw InvalidArgumentError(__FILE__,
                               __LINE__,
                               "placement = " + placement +
                                 " cannot be combined with initial_transform or landmarks (they give the placement; "
                                 "use placement = none or leave it out)",
                               ITK_LOCATION);
  }
  if (this->GetFlag("placement_affine") && placement != "auto" && !(placement.empty() && !transformOrLandmarksGiven))
  {
    throw InvalidArgumentError(__FILE__,
                               __LINE__,
                               "placement_affine = on refines the automatic placement only (placement = auto)",
                               ITK_LOCATION);
  }
}

SMSMSegmentationSettings::Placement
SMSMSegmentationSettings::ResolvePlacement(bool transformOrLandmarksGiven, bool modelHasPlacementImage) const
{
  this->CheckPlacementSettings(transformOrLandmarksGiven);
  Placement result;
  result.placement = this->GetChoice("placement");
  if (result.placement.empty())
  {
    result.placement = transformOrLandmarksGiven ? "none" : (modelHasPlacementImage ? "auto" : "none");
    if (!transformOrLandmarksGiven && !modelHasPlacementImage)
    {
      result.note = "the model has no placement image (a model file of format version 1 or 2, or made with "
                    "no_placement_image = on), so it cannot place itself: it starts at its rest position; generate "
                    "it again for automatic placement, or give initial_transform or landmarks.";
    }
  }
  if (result.placement == "auto" && !modelHasPlacementImage)
  {
    itkGenericExceptionMacro("placement = auto: the model has no placement image (a model file of format version 1 "
                             "or 2, or made with no_placement_image = on); generate it again, or use placement = "
                             "rest, initial_transform or landmarks.");
  }
  return result;
}

void
SMSMSegmentationSettings::CheckInitialTransform(const Transform<double, 3, 3> * transform,
                                                const StableMassSpringModel &   model,
                                                const ImageBase<3> *            image,
                                                const std::string &             source)
{
  const auto & masses = model.GetMasses();
  if (transform == nullptr || masses.empty())
  {
    return;
  }
  Point<double, 3> centre;
  centre.Fill(0.0);
  double extent = 0.0;
  for (const auto & mass : masses)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      centre[d] += mass.position[d] / static_cast<double>(masses.size());
    }
  }
  for (const auto & mass : masses)
  {
    extent = std::max(extent, mass.position.EuclideanDistanceTo(centre));
  }
  // The Jacobian by central differences over a tenth of the model's size: any transform type, its local scale.
  const double h = std::max(1e-3, 0.1 * extent);
  double       J[3][3];
  const auto   mappedCentre = transform->TransformPoint(centre);
  bool         finite = true;
  for (unsigned int j = 0; j < 3; ++j)
  {
    auto plus = centre;
    auto minus = centre;
    plus[j] += h;
    minus[j] -= h;
    const auto a = transform->TransformPoint(plus);
    const auto b = transform->TransformPoint(minus);
    for (unsigned int i = 0; i < 3; ++i)
    {
      J[i][j] = (a[i] - b[i]) / (2.0 * h);
      finite = finite && std::isfinite(J[i][j]) && std::isfinite(mappedCentre[i]);
    }
  }
  const double determinant = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                             J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                             J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
  if (!finite || !std::isfinite(determinant))
  {
    itkGenericExceptionMacro(<< source << " maps the model to non-finite points: check its parameters");
  }
  const double scale = std::cbrt(std::fabs(determinant));
  if (!(scale >= MinimumPlacementScale) || !(scale <= MaximumPlacementScale))
  {
    itkGenericExceptionMacro(<< source << " scales the model by " << SMSMSettingNumber(scale)
                             << " (Jacobian determinant " << SMSMSettingNumber(determinant) << ")"
                             << (scale < 1e-6 ? ", it is singular" : "") << "; give a transform whose scale is in ["
                             << SMSMSettingNumber(MinimumPlacementScale) << ", "
                             << SMSMSettingNumber(MaximumPlacementScale)
                             << "] (it maps model points, in mm, to image points)");
  }
  if (image == nullptr)
  {
    return;
  }
  const auto region = image->GetLargestPossibleRegion();
  for (const auto & mass : masses)
  {
    ContinuousIndex<double, 3> index;
    image->TransformPhysicalPointToContinuousIndex(transform->TransformPoint(mass.position), index);
    bool inside = true;
    for (unsigned int d = 0; d < 3; ++d)
    {
      inside = inside && index[d] >= static_cast<double>(region.GetIndex(d)) - 0.5 &&
               index[d] <= static_cast<double>(region.GetIndex(d) + region.GetSize(d)) - 0.5;
    }
    if (inside)
    {
      return;
    }
  }
  itkGenericExceptionMacro(<< source << " places the model entirely outside the image (the model's centre lands at "
                           << SMSMSettingNumber(mappedCentre[0]) << ", " << SMSMSettingNumber(mappedCentre[1]) << ", "
                           << SMSMSettingNumber(mappedCentre[2])
                           << " mm): give a transform from model points to image points (mm, world coordinates)");
}

namespace
{
void
CheckLandmarksSpread(const std::vector<Point<double, 3>> & points, const std::string & source)
{
  if (points.size() < 3)
  {
    return; // the registration filter asks for at least 4 pairs
  }
  // Collinear (or coincident) points: the largest cross product of two spans is ~0 against the spread.
  double      longest = 0.0;
  std::size_t far = 0;
  for (std::size_t i = 1; i < points.size(); ++i)
  {
    const double d = points[i].EuclideanDistanceTo(points[0]);
    if (d > longest)
    {
      longest = d;
      far = i;
    }
  }
  double area = 0.0;
  if (longest > 0.0)
  {
    const auto u = points[far] - points[0];
    for (const auto & p : points)
    {
      area = std::max(area, CrossProduct(u, p - points[0]).GetNorm());
    }
  }
  if (!(longest > 0.0) || area < 1e-6 * longest * longest)
  {
    itkGenericExceptionMacro(<< source << ": its " << points.size() << " points are "
                             << (longest > 0.0 ? "collinear" : "all the same point")
                             << ", so they do not determine a placement; give points that span a plane or, better, "
                                "a volume");
  }
}
} // namespace

void
SMSMSegmentationSettings::CheckLandmarks(const std::vector<Point<double, 3>> & modelPoints,
                                         const std::vector<Point<double, 3>> & imagePoints,
                                         const std::string &                   modelSource,
                                         const std::string &                   imageSource)
{
  CheckLandmarksSpread(modelPoints, modelSource);
  CheckLandmarksSpread(imagePoints, imageSource);
  if (modelPoints.size() != imagePoints.size())
  {
    // Not pairs: an argument error (Python's ValueError).
    std::ostringstream message;
    message << "The landmarks hold different numbers of points: " << modelPoints.size() << " in " << modelSource << ", "
            << imagePoints.size() << " in " << imageSource << "; give pairs.";
    throw InvalidArgumentError(__FILE__, __LINE__, message.str(), ITK_LOCATION);
  }
}

void
SMSMSegmentationSettings::ThrowEmptySegmentation(const std::string & output)
{
  itkGenericExceptionMacro(<< output
                           << " is empty: the placed model covers no voxel of the image (placed outside it, or "
                              "collapsed); check initial_transform or landmarks");
}

} // end namespace itk
