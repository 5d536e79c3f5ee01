/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMSegmentationSettings_h
#define itkSMSMSegmentationSettings_h

#include "itkImageBase.h"
#include "itkImageRegionConstIterator.h"
#include "itkSMSMAutomaticPlacement.h"
#include "itkSMSMSettings.h"
#include "itkStableMassSpringModel.h"
#include "itkTransform.h"

#include <string>
#include <vector>

namespace itk
{

/** \class SMSMSegmentationSettings
 * \brief The settings of a segmentation (SMSMRegistrationFilter) in one table, for C++, the smsm program
 * (`smsm segment --damping 4`) and the Python package (`smsm.segment(damping=4)`), with the placement policy and
 * the checks of the placement's inputs.
 *
 * Table() lists every setting with its default, range, unit and documentation; the program's options, Python's
 * keywords, their help and Documentation/Parameters.md are made from it. The defaults are the filter's own.
 *
 * The placement policy: placement = auto places the model from its placement image, rest leaves it where it lay
 * in the sample, none uses the initial transform or landmarks when given, else the rest position. Not given, it is
 * auto when the model has a placement image and neither an initial transform nor landmarks are given, else none.
 * CheckPlacementSettings() refuses contradictions (placement = auto or rest with an initial transform or
 * landmarks; placement_affine = on without the automatic placement) with itk::InvalidArgumentError;
 * ResolvePlacement() decides the placement for a model and throws itk::ExceptionObject for placement = auto on a
 * model without a placement image.
 *
 * The checks (CheckInitialTransform(), CheckLandmarks(), CheckSegmentationNotEmpty()) throw itk::ExceptionObject
 * with one line that names the input and what to do.
 * \ingroup StableMassSpringModels */
class SMSMSegmentationSettings : public SMSMSettings
{
public:
  SMSMSegmentationSettings()
      : SMSMSettings(Table())
  {}

  static const std::vector<SMSMSetting> &
  Table();

  /** Validate() and the placement contradictions (itk::InvalidArgumentError). */
  void
  CheckPlacementSettings(bool transformOrLandmarksGiven) const;

  /** What ResolvePlacement() decided: "auto", "rest" or "none", and a note when a model that cannot place itself
   * starts at its rest position (empty otherwise). */
  struct Placement
  {
    std::string placement;
    std::string note;
  };
  Placement
  ResolvePlacement(bool transformOrLandmarksGiven, bool modelHasPlacementImage) const;

  /** Validates and sets the filter's parameters and the resolved placement. */
  template <typename TFilter>
  void
  ApplyTo(TFilter * filter, const std::string & placement) const;

  /** The initial transform must map the model to a finite, non-degenerate shape (local scale, the cube root of
   * the determinant of its Jacobian at the model's centre, in [MinimumPlacementScale, MaximumPlacementScale]) and
   * put at least one mass inside the image (when given). `source` names it in messages ("Initial transform
   * 'a.tfm'"). */
  static void
  CheckInitialTransform(const Transform<double, 3, 3> * transform,
                        const StableMassSpringModel &   model,
                        const ImageBase<3> *            image,
                        const std::string &             source);

  /** Model and image landmarks: on each side not coincident nor collinear, and as many on either side (else
   * itk::InvalidArgumentError).
   * `modelSource` and `imageSource` name them ("Landmark file 'model.csv'"). */
  static void
  CheckLandmarks(const std::vector<Point<double, 3>> & modelPoints,
                 const std::vector<Point<double, 3>> & imagePoints,
                 const std::string &                   modelSource,
                 const std::string &                   imageSource);

  /** Throws for a segmentation with no voxel (the model placed outside the image, or collapsed); `output` names
   * it ("the segmentation for 'out.nii.gz'"). Returns the number of voxels. */
  template <typename TSegmentation>
  static SizeValueType
  CheckSegmentationNotEmpty(const TSegmentation * segmentation, const std::string & output);

  static constexpr double MinimumPlacementScale = 0.05;
  static constexpr double MaximumPlacementScale = 20.0;

private:
  static void
  ThrowEmptySegmentation(const std::string & output);
};

template <typename TFilter>
void
SMSMSegmentationSettings::ApplyTo(TFilter * filter, const std::string & placement) const
{
  this->Validate();
  filter->SetAutomaticPlacement(placement == "auto");
  if (placement == "auto")
  {
    SMSMAutomaticPlacementOptions options;
    options.affine = this->GetFlag("placement_affine");
    filter->SetAutomaticPlacementOptions(options);
  }
  if (this->IsSet("frame"))
  {
    filter->SetTorsionFrame(TorsionFrameFromString(this->GetChoice("frame")));
  }
  filter->SetMaximumNumberOfIterations(static_cast<unsigned int>(this->GetNumber("iterations")));
  filter->SetSpringWeight(this->GetNumber("spring_weight"));
  filter->SetTorsionWeight(this->GetNumber("torsion_weight"));
  filter->SetIntensitySensorWeight(this->GetNumber("intensity_weight"));
  filter->SetContourSensorWeight(this->GetNumber("contour_weight"));
  filter->SetDamping(this->GetNumber("damping"));
  filter->SetTimeStep(this->GetNumber("time_step"));
  // size_invariant is the default; given off (Python's size_invariant=False) it means absolute_size.
  filter->SetSizeInvariant(this->GetFlag("size_invariant") && !this->GetFlag("absolute_size"));
  filter->SetMaximumScaleChange(this->GetNumber("max_scale_change"));
  filter->SetProfileMinimumCorrelation(this->GetNumber("profile_correlation"));
  filter->SetUseProfiles(!this->GetFlag("no_profiles"));
  filter->SetConvergenceTolerance(this->GetNumber("convergence_tolerance"));
}

template <typename TSegmentation>
SizeValueType
SMSMSegmentationSettings::CheckSegmentationNotEmpty(const TSegmentation * segmentation, const std::string & output)
{
  SizeValueType voxels = 0;
  for (ImageRegionConstIterator<TSegmentation> it(segmentation, segmentation->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    voxels += it.Get() ? 1 : 0;
  }
  if (voxels == 0)
  {
    ThrowEmptySegmentation(output);
  }
  return voxels;
}

} // end namespace itk

#endif
