/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The dynamics engine's searches that hold: a sensor whose mass has not moved since its last search uses what that
// search found instead of sampling the image again, and the model settles where it settles when every sensor
// searches in every step.
#include "detail/itkSMSMDynamicsEngine.h"
#include "detail/itkSMSMImageBlock.h"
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
using Engine = itk::SMSMDynamicsEngine;

ModelType::Pointer
Generate()
{
  auto generator = GeneratorType::New();
  generator->SetSegmentation(smsmTest::SampleBall().mask);
  generator->SetIntensityImage(smsmTest::SampleBall().image);
  generator->Update();
  ModelType::Pointer model = generator->GetOutput();
  model->DisconnectPipeline();
  return model;
}

const ModelType &
Model()
{
  static const ModelType::Pointer model = Generate();
  return *model;
}

/** The target: the sample's ball and intensities moved by 1.5 mm along x and 0.5 mm along z. */
const smsmTest::MixedPolarityBall &
Target()
{
  static const smsmTest::MixedPolarityBall target = [] {
    PointType centre = smsmTest::SampleBallCentre();
    centre[0] += 1.5;
    centre[2] += 0.5;
    return smsmTest::MakeMixedPolarityBall(smsmTest::SampleBall().mask, centre, smsmTest::SampleBallRadius);
  }();
  return target;
}

/** What a run of the engine gave. */
struct EngineRun
{
  std::vector<itk::SMSMVector3> positions;
  std::vector<std::size_t>      searches; // per step
  std::size_t                   sensors{ 0 };
};

/** steps of the engine on the target at profile level `level` (or the edge search without profiles), every sensor
 * searching in every step when reuse is 0. */
EngineRun
Adapt(double reuse, unsigned int steps, bool profiles, unsigned int reuseSteps = 8)
{
  const ModelType &             model = Model();
  std::vector<itk::SMSMVector3> start(model.GetNumberOfMasses());
  std::vector<double>           weights(model.GetNumberOfMasses());
  EngineRun                     run;
  for (std::size_t i = 0; i < start.size(); ++i)
  {
    const auto & m = model.GetMasses()[i];
    start[i] = { m.position[0], m.position[1], m.position[2] };
    const bool contour = m.sensorKind == itk::StableMassSpringModelEnums::SensorKind::Contour;
    weights[i] = contour ? 6.0 : 2.0;
  }
  run.sensors = start.size();
  const auto & profileSettings = model.GetProfileSettings();
  const auto   block = itk::SMSMExtractImageBlock(Target().image.GetPointer(), start.front(), start.front(), 40.0);
  itk::SMSMImageFeatures features;
  features.Compute(block, profileSettings.sigma);
  Engine::Parameters parameters;
  parameters.timeStep = 0.05;
  parameters.maximumStepLength = 0.25;
  parameters.contourSearchDistance = 4.0;
  parameters.contourSampleStep = 0.25;
  parameters.contourThreshold = 0.2 * features.GetGradientMagnitudePercentile99();
  parameters.sensorReuseFraction = reuse;
  parameters.sensorReuseSteps = reuseSteps;
  if (profiles)
  {
    parameters.profileLevel = 0;
    parameters.profileStep = profileSettings.step;
    parameters.profileSearchSteps = 16;
  }
  Engine engine;
  engine.Initialize(model, start, weights, parameters, &features);
  for (unsigned int s = 0; s < steps; ++s)
  {
    run.searches.push_back(engine.Step(nullptr).sensorSearches);
  }
  run.positions = engine.GetPositions();
  return run;
}

double
MaximumDistance(const std::vector<itk::SMSMVector3> & a, const std::vector<itk::SMSMVector3> & b)
{
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    d = std::max(d, std::hypot(a[i][0] - b[i][0], a[i][1] - b[i][1], a[i][2] - b[i][2]));
  }
  return d;
}

double
MeanShift(const std::vector<itk::SMSMVector3> & a, unsigned int axis)
{
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    sum += a[i][axis] - Model().GetMasses()[i].position[axis];
  }
  return sum / static_cast<double>(a.size());
}

void
CheckSearchesHold(bool profiles)
{
  ASSERT_TRUE(Model().GetProfileSettings().IsEnabled());
  constexpr unsigned int steps = 300;
  const EngineRun        every = Adapt(0.0, steps, profiles);
  const EngineRun        reused = Adapt(0.25, steps, profiles);
  std::size_t            everyTotal = 0;
  std::size_t            reusedTotal = 0;
  for (unsigned int s = 0; s < steps; ++s)
  {
    // Without reuse every sensor searches in every step.
    EXPECT_EQ(every.searches[s], every.sensors) << "step " << s;
    everyTotal += every.searches[s];
    reusedTotal += reused.searches[s];
  }
  // Every sensor searches in the first step; a settled model hardly searches at all.
  EXPECT_EQ(reused.searches.front(), reused.sensors);
  EXPECT_LT(reused.searches.back(), reused.sensors / 10);
  EXPECT_LT(reusedTotal, everyTotal / 2);
  // Both found the moved ball, and they settled at the same place.
  const double shift = MeanShift(every.positions, 0);
  const double distance = MaximumDistance(every.positions, reused.positions);
  std::cout << (profiles ? "profiles" : "edge search") << ": searches " << reusedTotal << " of " << everyTotal
            << ", last step " << reused.searches.back() << " of " << reused.sensors << "; mean x shift " << shift
            << " / " << MeanShift(reused.positions, 0) << " mm, largest distance " << distance << " mm" << std::endl;
  // With profiles the ball's shift of 1.5 mm is found; the edge search of one polarity follows half of the ball.
  EXPECT_NEAR(shift, profiles ? 1.5 : 1.0, 0.2);
  EXPECT_NEAR(MeanShift(reused.positions, 0), shift, 0.02);
  EXPECT_NEAR(MeanShift(reused.positions, 2), MeanShift(every.positions, 2), 0.02);
  EXPECT_LT(distance, 0.15);
}
} // namespace

TEST(SMSMDynamicsEngine, SettledProfileSensorsStopSearching) { CheckSearchesHold(true); }

TEST(SMSMDynamicsEngine, SettledEdgeSensorsStopSearching) { CheckSearchesHold(false); }

TEST(SMSMDynamicsEngine, MovingSensorsSearchAgain)
{
  // While the model moves towards its image, its sensors search again as they move: a search that held for ever
  // (sensorReuseSteps huge) still ends where searching in every step ends, and searches more often in the steps of
  // fast motion than in the steps of a settled model.
  const EngineRun every = Adapt(0.0, 300, true);
  const EngineRun moved = Adapt(0.25, 300, true, 1000000);
  std::size_t     early = 0;
  std::size_t     late = 0;
  for (std::size_t s = 0; s < 50; ++s)
  {
    early += moved.searches[10 + s];
    late += moved.searches[250 + s];
  }
  std::cout << "searches in steps 10-59: " << early << ", in steps 250-299: " << late << " (of " << 50 * moved.sensors
            << ")" << std::endl;
  EXPECT_GT(early, 4 * late);
  EXPECT_GT(early, 50 * moved.sensors / 10);
  EXPECT_NEAR(MeanShift(moved.positions, 0), MeanShift(every.positions, 0), 0.1);
  EXPECT_LT(MaximumDistance(every.positions, moved.positions), 0.25);
}
