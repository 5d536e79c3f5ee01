/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// What the sensors learn from the sample image (SMSMLearnSensorAppearance, through the generator and on its
// own): a ball of intensity 100 whose outside is 200 for x < centre and 0 for x > centre, so the contour
// profiles must carry each sensor's own polarity.
#include "itkSMSMSensorAppearance.h"
#include "itkStableMassSpringModelGenerator.h"

#include "smsmProfileTestImages.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <vector>

namespace
{
using ModelType = itk::StableMassSpringModel;
using smsmTest::FloatImageType;
using smsmTest::LabelImageType;
using GeneratorType = itk::StableMassSpringModelGenerator<LabelImageType, FloatImageType>;

constexpr double Radius = smsmTest::SampleBallRadius;
constexpr double Spacing = smsmTest::SampleBallSpacing;
using smsmTest::SampleBall;
using smsmTest::SampleBallCentre;

ModelType::Pointer
Generate(bool learn, bool withImage = true)
{
  auto generator = GeneratorType::New();
  generator->SetSegmentation(SampleBall().mask);
  if (withImage)
  {
    generator->SetIntensityImage(SampleBall().image);
  }
  generator->SetLearnAppearance(learn);
  generator->Update();
  ModelType::Pointer model = generator->GetOutput();
  model->DisconnectPipeline();
  std::cout << "model: " << model->GetNumberOfMasses() << " masses, " << model->GetNumberOfFaces()
            << " faces; sensor spacing " << generator->GetEffectiveSensorSpacing() << " mm, surface edge "
            << generator->GetEffectiveSurfaceEdgeLength() << " mm, fidelity " << generator->GetFidelity() << std::endl;
  return model;
}

/** Index of the largest |value| among the derivatives of one level of a profile. */
unsigned int
PeakIndex(const std::vector<float> & profile, unsigned int level, const ModelType::ProfileSettings & s)
{
  const unsigned int first = level * s.Width();
  unsigned int       best = 0;
  for (unsigned int k = 1; k < 2 * s.halfLength + 1; ++k)
  {
    if (std::abs(profile[first + k]) > std::abs(profile[first + best]))
    {
      best = k;
    }
  }
  return best;
}
} // namespace

TEST(SMSMSensorAppearance, ContourProfilesCarryTheirOwnPolarity)
{
  const auto model = Generate(true);
  ASSERT_NO_THROW(model->Validate());
  const ModelType::ProfileSettings & s = model->GetProfileSettings();
  ASSERT_TRUE(s.IsEnabled());
  // Defaults: one voxel of sigma and step, half length 3, two levels; the scale is the IQR of the block.
  EXPECT_NEAR(s.step, Spacing, 1e-12);
  EXPECT_NEAR(s.sigma, Spacing, 1e-12);
  EXPECT_EQ(s.halfLength, 3u);
  EXPECT_EQ(s.levels, 2u);
  EXPECT_GT(s.intensityScale, 0.0);
  EXPECT_LE(s.intensityScale, 200.0);
  const unsigned int width = s.Width();
  const unsigned int centre = s.halfLength; // the derivative across the mass itself

  std::size_t contour = 0;
  std::size_t withProfile = 0;
  std::size_t sided[2] = { 0, 0 };  // x < centre (n_x < -0.7), x > centre (n_x > 0.7)
  std::size_t rightSign[2][2] = {}; // [side][level]
  std::size_t peaked = 0;
  std::size_t strong = 0;
  for (const ModelType::Mass & m : model->GetMasses())
  {
    if (m.sensorKind != ModelType::SensorKind::Contour)
    {
      EXPECT_TRUE(m.profile.empty());
      continue;
    }
    ++contour;
    if (m.profile.empty())
    {
      continue;
    }
    ++withProfile;
    ASSERT_EQ(m.profile.size(), std::size_t{ width } * s.levels);
    for (unsigned int level = 0; level < s.levels; ++level)
    {
      // Normalised: the derivatives sum to 1 in absolute value (or are all zero for no edge).
      double sum = 0.0;
      for (unsigned int k = 0; k + 1 < width; ++k)
      {
        sum += std::abs(m.profile[level * width + k]);
      }
      EXPECT_TRUE(std::abs(sum - 1.0) < 1e-4 || sum == 0.0) << "sum " << sum;
    }
    const double nx = m.normal[0];
    if (std::abs(nx) <= 0.7)
    {
      continue;
    }
    // Derivative along the outward normal of the intensity: 100 -> 200 (positive) where x < centre, 100 -> 0
    // (negative) where x > centre.
    const int side = nx > 0.0 ? 1 : 0;
    ++sided[side];
    for (unsigned int level = 0; level < s.levels; ++level)
    {
      const float d = m.profile[level * width + centre];
      rightSign[side][level] += side == 0 ? d > 0.0f : d < 0.0f;
    }
    const unsigned int peak = PeakIndex(m.profile, 0, s);
    peaked += peak + 1 >= centre && peak <= centre + 1;
    // Both edges have a contrast of 100: nearly all of it within the +-3.5 samples of sigma one sample.
    const float strength = m.profile[width - 1];
    strong += strength > 70.0f && strength < 105.0f;
  }
  std::cout << contour << " contour sensors, " << withProfile << " with a profile; |n_x| > 0.7: " << sided[0]
            << " at x < centre (right sign " << rightSign[0][0] << ", " << rightSign[0][1] << "), " << sided[1]
            << " at x > centre (right sign " << rightSign[1][0] << ", " << rightSign[1][1] << "); peak at the mass "
            << peaked << ", strength 70-105: " << strong << std::endl;
  ASSERT_GT(contour, 20u);
  // The ball is 8 mm from every side of a 16 mm half-extent grid: every profile stays inside.
  EXPECT_EQ(withProfile, contour);
  ASSERT_GE(sided[0], 3u);
  ASSERT_GE(sided[1], 3u);
  for (unsigned int side = 0; side < 2; ++side)
  {
    for (unsigned int level = 0; level < s.levels; ++level)
    {
      EXPECT_GT(static_cast<double>(rightSign[side][level]), 0.9 * static_cast<double>(sided[side]))
        << "side " << side << ", level " << level;
    }
  }
  EXPECT_GT(static_cast<double>(peaked), 0.9 * static_cast<double>(sided[0] + sided[1]));
  EXPECT_GT(static_cast<double>(strong), 0.9 * static_cast<double>(sided[0] + sided[1]));
}

TEST(SMSMSensorAppearance, IntensitySensorsLearnLocalTargets)
{
  const auto  model = Generate(true);
  std::size_t intensity = 0;
  std::size_t near = 0;
  double      worst = 0.0;
  for (const ModelType::Mass & m : model->GetMasses())
  {
    if (m.sensorKind != ModelType::SensorKind::Intensity)
    {
      continue;
    }
    ++intensity;
    worst = std::max(worst, std::abs(m.targetIntensity - 100.0));
    near += std::abs(m.targetIntensity - 100.0) <= 5.0;
    EXPECT_GT(m.intensityTolerance, 0.0);
    EXPECT_TRUE(std::isfinite(m.intensityTolerance));
  }
  std::cout << intensity << " intensity sensors, " << near << " with a target within 5 of 100; worst " << worst
            << std::endl;
  ASSERT_GT(intensity, 0u);
  EXPECT_EQ(near, intensity);
}

TEST(SMSMSensorAppearance, LearnAppearanceOffGivesNoProfiles)
{
  for (const bool withImage : { true, false })
  {
    const auto model = Generate(false, withImage);
    EXPECT_FALSE(model->GetProfileSettings().IsEnabled()) << "image " << withImage;
    std::size_t contour = 0;
    for (const ModelType::Mass & m : model->GetMasses())
    {
      EXPECT_TRUE(m.profile.empty());
      contour += m.sensorKind == ModelType::SensorKind::Contour;
    }
    EXPECT_GT(contour, 0u);
    EXPECT_EQ(model->GetGenerationParameters().at("generator.learn_appearance"), "off");
  }
  // Learning on, but no image: nothing to learn from.
  const auto model = Generate(true, false);
  EXPECT_FALSE(model->GetProfileSettings().IsEnabled());
  for (const ModelType::Mass & m : model->GetMasses())
  {
    EXPECT_TRUE(m.profile.empty());
  }
}

TEST(SMSMSensorAppearance, DirectCallsAndEdgeCases)
{
  auto                      model = Generate(false);
  const auto                box = model->ComputeBoundingBox();
  const itk::SMSMVector3    lower{ box.first[0], box.first[1], box.first[2] };
  const itk::SMSMVector3    upper{ box.second[0], box.second[1], box.second[2] };
  const itk::SMSMImageBlock regions = itk::SMSMExtractImageBlock(SampleBall().mask.GetPointer(), lower, upper, 10.0);

  // A constant image: no edge anywhere, so every contour sensor gets an all-zero profile (no force), and every
  // intensity sensor the constant as its target.
  auto constant = smsmTest::MakeImage<FloatImageType>(
    { static_cast<unsigned int>(SampleBall().image->GetLargestPossibleRegion().GetSize(0)),
      static_cast<unsigned int>(SampleBall().image->GetLargestPossibleRegion().GetSize(1)),
      static_cast<unsigned int>(SampleBall().image->GetLargestPossibleRegion().GetSize(2)) },
    { Spacing, Spacing, Spacing },
    SampleBall().image->GetOrigin(),
    SampleBall().image->GetDirection());
  constant->FillBuffer(37.5f);
  const itk::SMSMImageBlock flat = itk::SMSMExtractImageBlock(constant.GetPointer(), lower, upper, 10.0);
  EXPECT_EQ(itk::SMSMInterquartileRange(flat), 0.0);
  {
    auto copy = ModelType::New();
    copy->DeepCopy(model);
    itk::SMSMLearnSensorAppearance(*copy, flat, regions);
    ASSERT_TRUE(copy->GetProfileSettings().IsEnabled());
    EXPECT_EQ(copy->GetProfileSettings().intensityScale, 0.0);
    for (const ModelType::Mass & m : copy->GetMasses())
    {
      if (m.sensorKind == ModelType::SensorKind::Contour)
      {
        ASSERT_EQ(m.profile.size(), 16u);
        for (const float v : m.profile)
        {
          EXPECT_EQ(v, 0.0f);
        }
      }
      else
      {
        EXPECT_NEAR(m.targetIntensity, 37.5, 1e-3);
      }
    }
    EXPECT_NO_THROW(copy->Validate());
  }

  // A block cut without a margin (one voxel around the masses' box): the profiles of the sensors at the box's
  // faces leave it, so they get none (and fall back to their polarity); the settings are still recorded.
  {
    auto copy = ModelType::New();
    copy->DeepCopy(model);
    const itk::SMSMImageBlock tight = itk::SMSMExtractImageBlock(SampleBall().image.GetPointer(), lower, upper, 0.0);
    const itk::SMSMImageBlock tightRegions =
      itk::SMSMExtractImageBlock(SampleBall().mask.GetPointer(), lower, upper, 0.0);
    itk::SMSMLearnSensorAppearance(*copy, tight, tightRegions);
    std::size_t with = 0;
    std::size_t contour = 0;
    std::size_t extreme = 0;
    for (const ModelType::Mass & m : copy->GetMasses())
    {
      if (m.sensorKind != ModelType::SensorKind::Contour)
      {
        continue;
      }
      ++contour;
      with += !m.profile.empty();
      if (std::max({ std::abs(m.normal[0]), std::abs(m.normal[1]), std::abs(m.normal[2]) }) > 0.95)
      {
        ++extreme;
        EXPECT_TRUE(m.profile.empty()) << "a sensor at the box's face kept a profile";
      }
    }
    std::cout << "tight block: " << with << " of " << contour << " contour sensors with a profile; " << extreme
              << " at the box's faces" << std::endl;
    EXPECT_GT(extreme, 0u);
    EXPECT_LT(with, contour);
    EXPECT_TRUE(copy->GetProfileSettings().IsEnabled());
    EXPECT_NO_THROW(copy->Validate());
  }

  // Invalid inputs.
  const itk::SMSMImageBlock image = itk::SMSMExtractImageBlock(SampleBall().image.GetPointer(), lower, upper, 10.0);
  EXPECT_THROW(itk::SMSMLearnSensorAppearance(*model, itk::SMSMImageBlock{}, regions), itk::ExceptionObject);
  const itk::SMSMImageBlock other = itk::SMSMExtractImageBlock(SampleBall().mask.GetPointer(), lower, upper, 2.0);
  EXPECT_THROW(itk::SMSMLearnSensorAppearance(*model, image, other), itk::ExceptionObject);
  for (const auto & change : std::vector<std::function<void(itk::SMSMAppearanceParameters &)>>{
         [](itk::SMSMAppearanceParameters & p) { p.levels = 0; },
         [](itk::SMSMAppearanceParameters & p) { p.levels = 5; },
         [](itk::SMSMAppearanceParameters & p) { p.halfLength = 0; },
         [](itk::SMSMAppearanceParameters & p) { p.halfLength = 33; },
         [](itk::SMSMAppearanceParameters & p) { p.sigma = std::nan(""); },
         [](itk::SMSMAppearanceParameters & p) { p.step = HUGE_VAL; },
         [](itk::SMSMAppearanceParameters & p) { p.minimumEdgeFraction = -0.1; } })
  {
    itk::SMSMAppearanceParameters p;
    change(p);
    EXPECT_THROW(itk::SMSMLearnSensorAppearance(*model, image, regions, p), itk::ExceptionObject);
  }
  // A refused call leaves the model as it was.
  EXPECT_FALSE(model->GetProfileSettings().IsEnabled());

  // Explicit parameters are recorded as given.
  itk::SMSMAppearanceParameters p;
  p.sigma = 0.75;
  p.step = 0.25;
  p.halfLength = 5;
  p.levels = 3;
  itk::SMSMLearnSensorAppearance(*model, image, regions, p);
  EXPECT_EQ(model->GetProfileSettings().sigma, 0.75);
  EXPECT_EQ(model->GetProfileSettings().step, 0.25);
  EXPECT_EQ(model->GetProfileSettings().halfLength, 5u);
  EXPECT_EQ(model->GetProfileSettings().levels, 3u);
  EXPECT_EQ(model->GetProfileSettings().intensityScale, itk::SMSMInterquartileRange(image));
  for (const ModelType::Mass & m : model->GetMasses())
  {
    if (m.sensorKind == ModelType::SensorKind::Contour)
    {
      EXPECT_EQ(m.profile.size(), 12u * 3u);
    }
  }
  EXPECT_NO_THROW(model->Validate());
}

TEST(SMSMSensorAppearance, Margin)
{
  // max(10, 2^(levels - 1) ((halfLength + 2) step + 4 sigma)); step and sigma default to the voxel size.
  itk::SMSMAppearanceParameters p;
  EXPECT_DOUBLE_EQ(itk::SMSMAppearanceMargin(p, 0.5), 10.0); // 2 (5 x 0.5 + 2) = 9
  EXPECT_DOUBLE_EQ(itk::SMSMAppearanceMargin(p, 1.0), 18.0); // 2 (5 + 4)
  p.levels = 3;
  p.halfLength = 6;
  p.step = 0.5;
  p.sigma = 1.5;
  EXPECT_DOUBLE_EQ(itk::SMSMAppearanceMargin(p, 7.0), 4.0 * (8 * 0.5 + 6.0));
  p.levels = 0; // treated as one level
  EXPECT_DOUBLE_EQ(itk::SMSMAppearanceMargin(p, 7.0), 10.0);
}
