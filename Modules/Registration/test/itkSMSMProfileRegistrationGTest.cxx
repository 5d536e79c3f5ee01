/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Segmentation with learned contour profiles (coarse to fine) and the bounded size factor: a ball of intensity
// 100 whose outside is 200 for x < centre and 0 for x > centre, so no single polarity fits its whole surface.
#include "itkSMSMRegistrationFilter.h"
#include "itkStableMassSpringModelGenerator.h"

#include "smsmProfileTestImages.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace
{
using ModelType = itk::StableMassSpringModel;
using smsmTest::FloatImageType;
using smsmTest::LabelImageType;
using smsmTest::PointType;
using GeneratorType = itk::StableMassSpringModelGenerator<LabelImageType, FloatImageType>;
using FilterType = itk::SMSMRegistrationFilter<FloatImageType, LabelImageType>;

constexpr double Radius = smsmTest::SampleBallRadius;
constexpr double Spacing = smsmTest::SampleBallSpacing;
using smsmTest::SampleBall;
using smsmTest::SampleBallCentre;

ModelType::Pointer
Generate()
{
  auto generator = GeneratorType::New();
  generator->SetSegmentation(SampleBall().mask);
  generator->SetIntensityImage(SampleBall().image);
  generator->Update();
  ModelType::Pointer model = generator->GetOutput();
  model->DisconnectPipeline();
  return model;
}

const ModelType *
Model()
{
  static const ModelType::Pointer model = Generate();
  return model.GetPointer();
}

double
Dice(const LabelImageType * a, const LabelImageType * b)
{
  std::size_t both = 0;
  std::size_t na = 0;
  std::size_t nb = 0;
  const auto  n = a->GetBufferedRegion().GetNumberOfPixels();
  EXPECT_EQ(n, b->GetBufferedRegion().GetNumberOfPixels());
  for (std::size_t v = 0; v < n; ++v)
  {
    const bool x = a->GetBufferPointer()[v] != 0;
    const bool y = b->GetBufferPointer()[v] != 0;
    both += x && y;
    na += x;
    nb += y;
  }
  return na + nb > 0 ? 2.0 * static_cast<double>(both) / static_cast<double>(na + nb) : 1.0;
}

/** Mass-weighted RMS distance of the masses from their mass-weighted centroid (the engine's measure of size). */
double
RmsRadius(const std::vector<ModelType::Mass> & masses)
{
  double    total = 0.0;
  PointType c = smsmTest::MakePoint(0, 0, 0);
  for (const auto & m : masses)
  {
    total += m.mass;
    for (unsigned int a = 0; a < 3; ++a)
    {
      c[a] += m.mass * m.position[a];
    }
  }
  for (unsigned int a = 0; a < 3; ++a)
  {
    c[a] /= total;
  }
  double r2 = 0.0;
  for (const auto & m : masses)
  {
    r2 += m.mass * m.position.SquaredEuclideanDistanceTo(c);
  }
  return std::sqrt(r2 / total);
}

FilterType::Pointer
Segment(const FloatImageType * image, unsigned int iterations, bool profiles = true)
{
  auto filter = FilterType::New();
  filter->SetModel(Model());
  filter->SetImage(image);
  filter->SetMaximumNumberOfIterations(iterations);
  filter->SetUseProfiles(profiles);
  filter->Update();
  return filter;
}

void
Report(const std::string & name, const FilterType * filter, double dice)
{
  std::cout << name << ": Dice " << dice << ", iterations " << filter->GetNumberOfIterationsRun() << ", converged "
            << filter->GetConverged() << ", active contour sensors " << filter->GetActiveContourSensors() << ", "
            << filter->GetElapsedSeconds() << " s" << std::endl;
  if (!filter->GetWarnings().empty())
  {
    std::cout << "  warnings: " << filter->GetWarnings() << std::endl;
  }
}
} // namespace

TEST(SMSMProfileRegistration, ModelHasProfiles)
{
  ASSERT_TRUE(Model()->GetProfileSettings().IsEnabled());
  EXPECT_EQ(Model()->GetProfileSettings().levels, 2u);
  std::size_t with = 0;
  for (const auto & m : Model()->GetMasses())
  {
    with += !m.profile.empty();
  }
  EXPECT_GT(with, 10u);
  // Defaults of the new settings.
  auto filter = FilterType::New();
  EXPECT_TRUE(filter->GetUseProfiles());
  EXPECT_EQ(filter->GetProfileMinimumCorrelation(), 0.5);
  EXPECT_EQ(filter->GetMaximumScaleChange(), 0.25);
  // Clamped setters.
  filter->SetProfileMinimumCorrelation(2.0);
  EXPECT_EQ(filter->GetProfileMinimumCorrelation(), 0.99);
  filter->SetProfileMinimumCorrelation(-3.0);
  EXPECT_EQ(filter->GetProfileMinimumCorrelation(), -1.0);
  filter->SetMaximumScaleChange(-1.0);
  EXPECT_EQ(filter->GetMaximumScaleChange(), 0.0);
  filter->SetMaximumScaleChange(20.0);
  EXPECT_EQ(filter->GetMaximumScaleChange(), 10.0);
  filter->UseProfilesOff();
  EXPECT_FALSE(filter->GetUseProfiles());
}

TEST(SMSMProfileRegistration, ShiftedMixedPolarityBall)
{
  // The same ball and the same intensities, 2 mm along x.
  PointType shifted = SampleBallCentre();
  shifted[0] += 2.0;
  const smsmTest::MixedPolarityBall target = smsmTest::MakeMixedPolarityBall(SampleBall().mask, shifted, Radius);

  const auto   placed = Segment(target.image, 0);
  const double placedDice = Dice(placed->GetSegmentation(), target.mask);
  Report("placed", placed, placedDice);
  const auto   adapted = Segment(target.image, 1000);
  const double dice = Dice(adapted->GetSegmentation(), target.mask);
  Report("adapted with profiles", adapted, dice);
  EXPECT_GT(dice, 0.93);
  EXPECT_GT(dice, placedDice + 0.05);
  EXPECT_TRUE(adapted->GetConverged());
  EXPECT_LT(adapted->GetNumberOfIterationsRun(), 1000u);

  // Without profiles: contour sensors of one polarity, which fits only one side of the ball (reported only).
  const auto   plain = Segment(target.image, 1000, false);
  const double plainDice = Dice(plain->GetSegmentation(), target.mask);
  Report("adapted without profiles", plain, plainDice);
}

TEST(SMSMProfileRegistration, BoundedScaleChange)
{
  // A ball twice the sample's radius, whose edge the sensors reach (a 12 mm search): the model grows, but its size
  // (RMS radius about the centroid) stays within 1 + b of its rest size; with a large bound it grows further. With
  // the default search the far edge is out of reach and the model stays near its rest size.
  const PointType                   centre = SampleBallCentre();
  const auto                        grid = smsmTest::MakeCubeGrid(centre, 24.0, Spacing);
  const smsmTest::MixedPolarityBall big = smsmTest::MakeMixedPolarityBall(grid, centre, 2.0 * Radius);
  const double                      restRadius = RmsRadius(Model()->GetMasses());
  const auto                        grow = [&](double bound, double search) {
    auto filter = FilterType::New();
    filter->SetModel(Model());
    filter->SetImage(big.image);
    filter->SetMaximumScaleChange(bound);
    if (search > 0.0)
    {
      filter->SetContourSearchDistance(search);
    }
    filter->Update();
    const double size = RmsRadius(filter->GetOutputModel()->GetMasses()) / restRadius;
    Report("search " + std::to_string(filter->GetContourSearchDistance()) + " mm, bound " + std::to_string(bound),
           filter,
           Dice(filter->GetSegmentation(), big.mask));
    std::cout << "  RMS radius / rest RMS radius " << size << std::endl;
    return size;
  };
  const double tight = grow(0.25, 12.0);
  const double loose = grow(1.5, 12.0);
  const double unreached = grow(0.25, 0.0);
  EXPECT_GT(tight, 1.15);                    // the sensors do pull it outward
  EXPECT_LE(tight, 1.25 + 1e-6);             // the bound holds
  EXPECT_GT(loose, tight + 0.15);            // without it the model grows further
  EXPECT_LT(std::abs(unreached - 1.0), 0.1); // out of reach: it keeps its size
}
