/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// An abort during the automatic placement takes effect at once (issue 31, item 2): the placement polls its abort
// request at every search position and optimizer iteration, and the registration filter turns an observer's
// AbortGenerateDataOn() during the placement into that request. Independent of the machine's speed: the abort is
// raised from the first poll, or from a poll in the middle of the run, and what is checked is that the placement
// stops there (it throws, and it asks no more).
#include "itkSMSMAutomaticPlacement.h"
#include "itkSMSMPhantom.h"
#include "itkSMSMRegistrationFilter.h"
#include "itkStableMassSpringModelGenerator.h"

#include <gtest/gtest.h>

#include <iostream>

namespace
{
using ImageType = itk::SMSMPhantomImageType;
using MaskType = itk::SMSMPhantomLabelImageType;
using ModelType = itk::StableMassSpringModel;
using RegistrationType = itk::SMSMRegistrationFilter<ImageType, MaskType>;

struct Inputs
{
  ModelType::Pointer model;
  ImageType::Pointer patient;
};

const Inputs &
MakeInputs()
{
  static const Inputs inputs = [] {
    itk::SMSMPhantomParameters p;
    p.kind = itk::SMSMPhantomKind::Ventricle;
    p.size = { { 48, 48, 48 } };
    p.spacing = { { 2.5, 2.5, 2.5 } };
    p.seed = 1;
    const auto sample = itk::MakeSMSMPhantom(p);
    auto       generator = itk::StableMassSpringModelGenerator<MaskType, ImageType>::New();
    generator->ApplyPreset("ventricle");
    generator->SetSegmentation(sample.segmentation);
    generator->SetIntensityImage(sample.image);
    generator->Update();
    Inputs result;
    result.model = generator->GetOutput();
    result.model->DisconnectPipeline();
    p.size = { { 60, 60, 60 } };
    p.seed = 3;
    p.translation = itk::SMSMPhantomVector(12.0, -6.0, 4.0);
    result.patient = itk::MakeSMSMPhantom(p).image;
    return result;
  }();
  return inputs;
}
} // namespace

TEST(SMSMPlacementAbort, StopsAtTheFirstPollAndAtAnyLaterOne)
{
  const Inputs & in = MakeInputs();
  ASSERT_TRUE(in.model->HasPlacementImage());
  // A full run: how often the placement asks.
  std::size_t                        polls = 0;
  itk::SMSMAutomaticPlacementOptions options;
  options.abortRequested = [&polls]() {
    ++polls;
    return false;
  };
  const auto full = itk::SMSMFindAutomaticPlacement(*in.model, in.patient.GetPointer(), options);
  ASSERT_TRUE(full.transform);
  std::cout << "a full placement polls " << polls << " times" << std::endl;
  // Every search position the calling thread scores and every optimizer iteration: far more than its steps.
  EXPECT_GE(polls, 100u);

  for (const std::size_t abortAt : { std::size_t{ 1 }, polls / 3, polls / 2, polls - 1 })
  {
    SCOPED_TRACE(abortAt);
    std::size_t asked = 0;
    options.abortRequested = [&asked, abortAt]() { return ++asked >= abortAt; };
    try
    {
      itk::SMSMFindAutomaticPlacement(*in.model, in.patient.GetPointer(), options);
      ADD_FAILURE() << "the placement did not stop";
    }
    catch (const itk::ProcessAborted & e)
    {
      EXPECT_NE(std::string(e.GetDescription()).find("aborted"), std::string::npos) << e.GetDescription();
    }
    // Once it was told to stop, the placement asked no more and stopped.
    EXPECT_EQ(asked, abortAt);
  }
}

TEST(SMSMPlacementAbort, FilterObserverAbortsDuringThePlacement)
{
  const Inputs & in = MakeInputs();
  auto           filter = RegistrationType::New();
  filter->SetModel(in.model);
  filter->SetImage(in.patient);
  filter->AutomaticPlacementOn();
  filter->SetMaximumNumberOfIterations(50);
  std::size_t progressEvents = 0;
  std::size_t iterations = 0;
  // Abort at the first progress event that comes from within the placement (progress below 0.1, after the one ITK
  // fires before GenerateData).
  filter->AddObserver(itk::ProgressEvent(), [&](const itk::EventObject &) {
    if (++progressEvents == 2)
    {
      filter->AbortGenerateDataOn();
    }
  });
  filter->AddObserver(itk::IterationEvent(), [&](const itk::EventObject &) { ++iterations; });
  EXPECT_THROW(filter->Update(), itk::ProcessAborted);
  std::cout << progressEvents << " progress events, " << iterations << " iterations" << std::endl;
  // The placement did not finish (no transform found), and the adaptation never started.
  EXPECT_FALSE(filter->GetAutomaticPlacementResult().transform);
  EXPECT_EQ(iterations, 0u);
  EXPECT_LE(progressEvents, 4u);
  // Without the abort, the same filter places the model and adapts.
  auto again = RegistrationType::New();
  again->SetModel(in.model);
  again->SetImage(in.patient);
  again->AutomaticPlacementOn();
  again->SetMaximumNumberOfIterations(5);
  again->Update();
  EXPECT_TRUE(again->GetAutomaticPlacementResult().transform);
}
