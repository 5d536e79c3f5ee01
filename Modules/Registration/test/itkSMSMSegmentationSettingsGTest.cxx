/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The segmentation settings: their defaults are the registration filter's, values are checked against the table,
// the placement policy and the checks of the placement's inputs.
#include "itkSMSMTestUtilities.h"
#include "itkSMSMRegistrationFilter.h"
#include "itkSMSMSegmentationSettings.h"
#include "itkSMSMTestModels.h"

#include "itkAffineTransform.h"
#include "itkTranslationTransform.h"

#include "itkSMSMMessage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace
{
using ImageType = itk::Image<float, 3>;
using MaskType = itk::Image<unsigned char, 3>;
using FilterType = itk::SMSMRegistrationFilter<ImageType, MaskType>;
using Settings = itk::SMSMSegmentationSettings;

using itk::SMSMTest::ExceptionMessage;

itk::StableMassSpringModel::Pointer
CubeModel()
{
  auto model = itk::StableMassSpringModel::New();
  itk::SMSMTest::AddOctahedron(*model, itk::SMSMTest::Point3(10.0, 10.0, 10.0), 5.0);
  return model;
}

ImageType::Pointer
Image(unsigned int size)
{
  auto                image = ImageType::New();
  ImageType::SizeType extent;
  extent.Fill(size);
  image->SetRegions(ImageType::RegionType(extent));
  image->Allocate(true);
  return image;
}
} // namespace

TEST(SMSMSegmentationSettings, DefaultsAreTheFiltersOwn)
{
  const Settings settings;
  auto           filter = FilterType::New();
  EXPECT_EQ(settings.GetNumber("iterations"), filter->GetMaximumNumberOfIterations());
  EXPECT_EQ(settings.GetNumber("spring_weight"), filter->GetSpringWeight());
  EXPECT_EQ(settings.GetNumber("torsion_weight"), filter->GetTorsionWeight());
  EXPECT_EQ(settings.GetNumber("intensity_weight"), filter->GetIntensitySensorWeight());
  EXPECT_EQ(settings.GetNumber("contour_weight"), filter->GetContourSensorWeight());
  EXPECT_EQ(settings.GetNumber("damping"), filter->GetDamping());
  EXPECT_EQ(settings.GetNumber("time_step"), filter->GetTimeStep());
  EXPECT_EQ(settings.GetNumber("max_scale_change"), filter->GetMaximumScaleChange());
  EXPECT_EQ(settings.GetNumber("profile_correlation"), filter->GetProfileMinimumCorrelation());
  EXPECT_EQ(settings.GetNumber("convergence_tolerance"), filter->GetConvergenceTolerance());
  EXPECT_EQ(settings.GetFlag("size_invariant"), filter->GetSizeInvariant());
  EXPECT_EQ(!settings.GetFlag("absolute_size"), filter->GetSizeInvariant());
  EXPECT_EQ(!settings.GetFlag("no_profiles"), filter->GetUseProfiles());
  // Applying the defaults changes nothing.
  auto applied = FilterType::New();
  settings.ApplyTo(applied.GetPointer(), "none");
  EXPECT_EQ(applied->GetMaximumNumberOfIterations(), filter->GetMaximumNumberOfIterations());
  EXPECT_EQ(applied->GetTimeStep(), filter->GetTimeStep());
  EXPECT_EQ(applied->GetAutomaticPlacement(), filter->GetAutomaticPlacement());
  EXPECT_EQ(applied->GetTorsionFrame(), filter->GetTorsionFrame());
}

TEST(SMSMSegmentationSettings, ApplyToSetsEveryGivenValue)
{
  Settings settings;
  settings.SetNumber("iterations", 7);
  settings.SetNumber("damping", 2.5);
  settings.SetNumber("convergence_tolerance", 0.25);
  settings.SetFlag("absolute_size", true);
  settings.SetFlag("no_profiles", true);
  settings.SetChoice("frame", "WORLD");
  settings.SetFlag("placement_affine", true);
  auto filter = FilterType::New();
  settings.ApplyTo(filter.GetPointer(), "auto");
  EXPECT_EQ(filter->GetMaximumNumberOfIterations(), 7u);
  EXPECT_EQ(filter->GetDamping(), 2.5);
  EXPECT_EQ(filter->GetConvergenceTolerance(), 0.25);
  EXPECT_FALSE(filter->GetSizeInvariant());
  EXPECT_FALSE(filter->GetUseProfiles());
  EXPECT_EQ(filter->GetTorsionFrame(), itk::TorsionFrameFromString("world"));
  EXPECT_TRUE(filter->GetAutomaticPlacement());
  EXPECT_TRUE(filter->GetAutomaticPlacementOptions().affine);
  Settings off;
  off.SetFlag("size_invariant", false);
  off.ApplyTo(filter.GetPointer(), "none");
  EXPECT_FALSE(filter->GetSizeInvariant());
  EXPECT_FALSE(filter->GetAutomaticPlacement());
}

// Every number: both ends of its range are accepted, a value beyond either end is refused with one message that
// names the setting, the value and the range.
TEST(SMSMSegmentationSettings, EveryNumberIsCheckedAgainstItsRange)
{
  for (const itk::SMSMSetting & entry : Settings::Table())
  {
    if (entry.kind != itk::SMSMSetting::Kind::Number)
    {
      continue;
    }
    const double low = entry.range.minimumOpen ? entry.range.minimum + 1e-6 : entry.range.minimum;
    for (const double accepted : { low, entry.range.maximum })
    {
      Settings settings;
      settings.SetNumber(entry.name, accepted);
      EXPECT_NO_THROW(settings.Validate()) << entry.name << " = " << accepted;
    }
    // Beyond each end by at least 1 and by the bound's magnitude.
    const double below = entry.range.minimum - std::max(1.0, std::fabs(entry.range.minimum));
    const double above = entry.range.maximum + std::max(1.0, std::fabs(entry.range.maximum));
    for (const double refused : { below, above })
    {
      Settings settings;
      settings.SetNumber(entry.name, refused);
      const std::string message = ExceptionMessage([&] { settings.Validate(); });
      EXPECT_EQ(message.find(entry.name + " = " + itk::SMSMSettingNumber(refused) + " is out of range; give " +
                             itk::SMSMRangeText(entry.range)),
                0u)
        << message;
      EXPECT_THROW(settings.Validate(), itk::InvalidArgumentError);
    }
  }
}

TEST(SMSMSegmentationSettings, ChoicesAndExclusionsAreChecked)
{
  Settings settings;
  settings.SetChoice("placement", "sideways");
  EXPECT_NE(
    ExceptionMessage([&] { settings.Validate(); }).find("placement = 'sideways' is not allowed; give one of auto"),
    std::string::npos);
  settings.SetChoice("placement", "REST");
  EXPECT_NO_THROW(settings.Validate());
  EXPECT_EQ(settings.GetChoice("placement"), "rest");
  settings.SetFlag("absolute_size", true);
  settings.SetFlag("size_invariant", true);
  EXPECT_THROW(settings.Validate(), itk::InvalidArgumentError);
  EXPECT_THROW(settings.SetNumber("no_such_setting", 1.0), itk::InvalidArgumentError);
  EXPECT_THROW(settings.SetNumber("placement", 1.0), itk::InvalidArgumentError);
}

// Which placement runs for which inputs, and the contradictions (named as settings, never as program options).
TEST(SMSMSegmentationSettings, PlacementPolicy)
{
  const Settings automatic;
  EXPECT_EQ(automatic.ResolvePlacement(false, true).placement, "auto");
  EXPECT_EQ(automatic.ResolvePlacement(true, true).placement, "none");
  EXPECT_EQ(automatic.ResolvePlacement(true, false).placement, "none");
  const auto withoutImage = automatic.ResolvePlacement(false, false);
  EXPECT_EQ(withoutImage.placement, "none");
  EXPECT_NE(withoutImage.note.find("rest position"), std::string::npos);

  Settings rest;
  rest.SetChoice("placement", "rest");
  EXPECT_EQ(rest.ResolvePlacement(false, true).placement, "rest");
  EXPECT_TRUE(rest.ResolvePlacement(false, false).note.empty());
  const std::string combined = ExceptionMessage([&] { rest.ResolvePlacement(true, true); });
  EXPECT_EQ(combined.find("placement = rest cannot be combined with initial_transform or landmarks"), 0u) << combined;
  EXPECT_THROW(rest.CheckPlacementSettings(true), itk::InvalidArgumentError);

  Settings none;
  none.SetChoice("placement", "none");
  EXPECT_EQ(none.ResolvePlacement(true, true).placement, "none");

  Settings autoOnly;
  autoOnly.SetChoice("placement", "auto");
  const std::string noImage = ExceptionMessage([&] { autoOnly.ResolvePlacement(false, false); });
  EXPECT_EQ(noImage.find("placement = auto: the model has no placement image"), 0u) << noImage;
  EXPECT_EQ(noImage.find("--"), std::string::npos) << noImage;

  Settings affine;
  affine.SetFlag("placement_affine", true);
  EXPECT_NO_THROW(affine.CheckPlacementSettings(false));
  EXPECT_THROW(affine.CheckPlacementSettings(true), itk::InvalidArgumentError);
  affine.SetChoice("placement", "rest");
  EXPECT_NE(ExceptionMessage([&] { affine.CheckPlacementSettings(false); }).find("placement_affine = on refines"),
            std::string::npos);
}

TEST(SMSMSegmentationSettings, InitialTransformsThatCannotPlaceTheModelAreRefused)
{
  const auto model = CubeModel();
  const auto image = Image(20);
  auto       identity = itk::AffineTransform<double, 3>::New();
  EXPECT_NO_THROW(Settings::CheckInitialTransform(identity, *model, image, "Initial transform 'id.tfm'"));
  auto tiny = itk::AffineTransform<double, 3>::New();
  tiny->Scale(0.001);
  const std::string scaled =
    ExceptionMessage([&] { Settings::CheckInitialTransform(tiny, *model, image, "Initial 'a'"); });
  EXPECT_EQ(scaled.find("Initial 'a' scales the model by 0.001"), 0u) << scaled;
  auto                                                   far = itk::TranslationTransform<double, 3>::New();
  itk::TranslationTransform<double, 3>::OutputVectorType offset;
  offset.Fill(1000.0);
  far->Translate(offset);
  EXPECT_NE(
    ExceptionMessage([&] { Settings::CheckInitialTransform(far, *model, image, "T"); }).find("entirely outside"),
    std::string::npos);
  EXPECT_NO_THROW(Settings::CheckInitialTransform(far, *model, nullptr, "T"));
  auto nonFinite = itk::TranslationTransform<double, 3>::New();
  offset.Fill(std::numeric_limits<double>::quiet_NaN());
  nonFinite->Translate(offset);
  EXPECT_NE(
    ExceptionMessage([&] { Settings::CheckInitialTransform(nonFinite, *model, image, "T"); }).find("non-finite"),
    std::string::npos);
}

TEST(SMSMSegmentationSettings, LandmarksThatCannotPlaceTheModelAreRefused)
{
  using Points = std::vector<itk::Point<double, 3>>;
  Points spread;
  Points line;
  Points same;
  for (int i = 0; i < 5; ++i)
  {
    itk::Point<double, 3> p;
    p[0] = 10.0 * i;
    p[1] = (i % 2) * 7.0;
    p[2] = (i % 3) * 5.0;
    spread.push_back(p);
    p[1] = p[2] = 0.0;
    line.push_back(p);
    p.Fill(3.0);
    same.push_back(p);
  }
  EXPECT_NO_THROW(Settings::CheckLandmarks(spread, spread, "model", "image"));
  EXPECT_EQ(ExceptionMessage([&] {
              Settings::CheckLandmarks(spread, line, "M", "Landmark file 'i.csv'");
            }).find("Landmark file 'i.csv': its 5 points are collinear"),
            0u);
  EXPECT_NE(ExceptionMessage([&] { Settings::CheckLandmarks(same, spread, "M", "I"); }).find("all the same point"),
            std::string::npos);
  Points fewer(spread.begin(), spread.begin() + 4);
  EXPECT_NE(
    ExceptionMessage([&] { Settings::CheckLandmarks(spread, fewer, "M", "I"); }).find("different numbers of points"),
    std::string::npos);
}

TEST(SMSMSegmentationSettings, AnEmptySegmentationIsRefused)
{
  auto               mask = MaskType::New();
  MaskType::SizeType size;
  size.Fill(4);
  mask->SetRegions(MaskType::RegionType(size));
  mask->Allocate(true);
  EXPECT_NE(ExceptionMessage([&] {
              Settings::CheckSegmentationNotEmpty(mask.GetPointer(), "The segmentation");
            }).find("The segmentation is empty"),
            std::string::npos);
  MaskType::IndexType index;
  index.Fill(1);
  mask->SetPixel(index, 1);
  EXPECT_EQ(Settings::CheckSegmentationNotEmpty(mask.GetPointer(), "S"), 1u);
}
