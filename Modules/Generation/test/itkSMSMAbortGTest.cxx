/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Abort support of the generation filters (ITK's AbortGenerateData): an observer that asks for an abort at the
// first progress event after some progress makes Update() throw itk::ProcessAborted at once, with no output
// left; after AbortGenerateDataOff() a second Update() gives the normal result. And `smsm generate` leaves no
// output file when the generation fails or is interrupted.

#include "itkDelaunaySpringFilter.h"
#include "itkModelAssemblyFilter.h"
#include "itkRegionMarkingFilter.h"
#include "itkSMSMImageIO.h"
#include "itkSMSMPhantom.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkSensorCentroidThinningFilter.h"
#include "itkStableMassSpringModelGenerator.h"
#include "itkSurfaceSensorMeshFilter.h"

#include "itkSMSMTestUtilities.h"
#include "itksys/Directory.hxx"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <string>

namespace
{
using ModelType = itk::StableMassSpringModel;
using LabelImageType = itk::SMSMPhantomLabelImageType;
using ImageType = itk::SMSMPhantomImageType;

/** The phantom all tests use: a ventricle (hull inner region, two volumetric groups and a surface). */
const itk::SMSMPhantom &
Phantom()
{
  static const itk::SMSMPhantom phantom = [] {
    itk::SMSMPhantomParameters parameters;
    parameters.kind = itk::SMSMPhantomKind::Ventricle;
    parameters.size = { { 64, 64, 64 } };
    parameters.spacing = { { 1.6, 1.6, 1.6 } };
    return itk::MakeSMSMPhantom(parameters);
  }();
  return phantom;
}

/** Asks for an abort at the first progress event with progress > 0; records where. */
struct AbortAtFirstProgress
{
  itk::ProcessObject * filter{ nullptr };
  bool                 armed{ true };
  float                requestedAt{ -1.0f };
  unsigned int         eventsAfterRequest{ 0 };
  unsigned long        tag{ 0 };

  explicit AbortAtFirstProgress(itk::ProcessObject * f)
      : filter(f)
  {
    tag = filter->AddObserver(itk::ProgressEvent(), [this](const itk::EventObject &) {
      if (!armed)
      {
        ++eventsAfterRequest;
        return;
      }
      if (filter->GetProgress() > 0.0f)
      {
        requestedAt = filter->GetProgress();
        armed = false;
        filter->AbortGenerateDataOn();
      }
    });
  }
  ~AbortAtFirstProgress() { filter->RemoveObserver(tag); }
  AbortAtFirstProgress(const AbortAtFirstProgress &) = delete;
  AbortAtFirstProgress &
  operator=(const AbortAtFirstProgress &) = delete;
};

/** Update() with an abort at the first progress: must throw ProcessAborted promptly, well before the end. */
void
ExpectAbortedUpdate(itk::ProcessObject * filter)
{
  bool        aborted = false;
  std::string message;
  {
    AbortAtFirstProgress observer(filter);
    try
    {
      filter->Update();
    }
    catch (const itk::ProcessAborted & e)
    {
      aborted = true;
      message = e.GetDescription();
    }
    const float stoppedAt = filter->GetProgress();
    std::cout << filter->GetNameOfClass() << ": abort requested at progress " << observer.requestedAt << ", stopped at "
              << stoppedAt << " after " << observer.eventsAfterRequest << " more progress events: " << message
              << std::endl;
    ASSERT_TRUE(aborted) << filter->GetNameOfClass() << " did not throw itk::ProcessAborted";
    EXPECT_GT(observer.requestedAt, 0.0f);
    EXPECT_LT(stoppedAt, 1.0f);
    // Promptly: at the check that follows the progress event (the abort is checked right after each update).
    EXPECT_LE(stoppedAt - observer.requestedAt, 0.1f);
    EXPECT_LE(observer.eventsAfterRequest, 2u);
  }
  filter->AbortGenerateDataOff();
}

void
ExpectSameModel(const ModelType * a, const ModelType * b)
{
  ASSERT_EQ(a->GetNumberOfMasses(), b->GetNumberOfMasses());
  ASSERT_EQ(a->GetNumberOfSprings(), b->GetNumberOfSprings());
  ASSERT_EQ(a->GetNumberOfFaces(), b->GetNumberOfFaces());
  for (std::size_t i = 0; i < a->GetNumberOfMasses(); ++i)
  {
    const auto index = static_cast<ModelType::MassIndexType>(i);
    ASSERT_EQ(a->GetMass(index).position, b->GetMass(index).position) << "mass " << i;
    ASSERT_EQ(a->GetMass(index).targetIntensity, b->GetMass(index).targetIntensity) << "mass " << i;
  }
  for (std::size_t i = 0; i < a->GetNumberOfSprings(); ++i)
  {
    ASSERT_EQ(a->GetSprings()[i].first, b->GetSprings()[i].first);
    ASSERT_EQ(a->GetSprings()[i].second, b->GetSprings()[i].second);
  }
}

using MarkingType = itk::RegionMarkingFilter<LabelImageType, LabelImageType>;
using ThinningType = itk::SensorCentroidThinningFilter<LabelImageType, ImageType>;
using DelaunayType = itk::DelaunaySpringFilter<LabelImageType>;
using SurfaceType = itk::SurfaceSensorMeshFilter<LabelImageType, ImageType>;
using GeneratorType = itk::StableMassSpringModelGenerator<LabelImageType, ImageType>;

MarkingType::Pointer
MakeMarking()
{
  auto marking = MarkingType::New();
  marking->SetInput(Phantom().segmentation);
  marking->SetInnerRegionMethod(itk::RegionMarkingFilterEnums::InnerRegion::Hull);
  return marking;
}

ThinningType::Pointer
MakeThinning()
{
  auto thinning = ThinningType::New();
  thinning->SetRegionImage(Phantom().regions);
  thinning->SetRegionLabel(1);
  thinning->SetNeighbourhoodRadius(6.0);
  thinning->SetIntensityImage(Phantom().image);
  return thinning;
}

SurfaceType::Pointer
MakeSurface()
{
  auto surface = SurfaceType::New();
  surface->SetInput(Phantom().regions);
  surface->SetRegionLabel(1);
  surface->SetIntensityImage(Phantom().image);
  surface->SetTargetNumberOfFaces(300);
  return surface;
}
} // namespace

TEST(SMSMAbort, RegionMarkingFilter)
{
  auto reference = MakeMarking();
  reference->Update();
  auto marking = MakeMarking();
  ExpectAbortedUpdate(marking);
  // No half-made output: the output holds no voxels.
  EXPECT_EQ(marking->GetOutput()->GetBufferPointer(), nullptr);
  ASSERT_NO_THROW(marking->Update());
  const LabelImageType * a = reference->GetOutput();
  const LabelImageType * b = marking->GetOutput();
  ASSERT_EQ(a->GetBufferedRegion(), b->GetBufferedRegion());
  std::size_t different = 0;
  for (std::size_t i = 0; i < a->GetBufferedRegion().GetNumberOfPixels(); ++i)
  {
    different += a->GetBufferPointer()[i] != b->GetBufferPointer()[i];
  }
  std::cout << "object voxels " << marking->GetNumberOfObjectVoxels() << ", inner voxels "
            << marking->GetNumberOfInnerVoxels() << ", voxels differing from the reference " << different << std::endl;
  EXPECT_EQ(different, 0u);
  EXPECT_GT(marking->GetNumberOfInnerVoxels(), 0u);
  EXPECT_EQ(marking->GetNumberOfObjectVoxels(), reference->GetNumberOfObjectVoxels());
}

TEST(SMSMAbort, SensorCentroidThinningFilter)
{
  auto reference = MakeThinning();
  reference->Update();
  auto thinning = MakeThinning();
  ExpectAbortedUpdate(thinning);
  EXPECT_EQ(thinning->GetOutput()->GetNumberOfMasses(), 0u);
  ASSERT_NO_THROW(thinning->Update());
  std::cout << "sensors " << thinning->GetOutput()->GetNumberOfMasses() << std::endl;
  EXPECT_GT(thinning->GetOutput()->GetNumberOfMasses(), 10u);
  ExpectSameModel(reference->GetOutput(), thinning->GetOutput());
}

TEST(SMSMAbort, DelaunaySpringFilter)
{
  auto thinning = MakeThinning();
  thinning->Update();
  ModelType::Pointer sensors = thinning->GetOutput();
  sensors->DisconnectPipeline();
  const auto make = [&] {
    auto delaunay = DelaunayType::New();
    delaunay->SetInput(sensors);
    delaunay->SetRegionImage(Phantom().regions);
    delaunay->SetRegionLabel(1);
    return delaunay;
  };
  auto reference = make();
  reference->Update();
  auto delaunay = make();
  ExpectAbortedUpdate(delaunay);
  EXPECT_EQ(delaunay->GetOutput()->GetNumberOfSprings(), 0u);
  ASSERT_NO_THROW(delaunay->Update());
  std::cout << "springs " << delaunay->GetOutput()->GetNumberOfSprings() << std::endl;
  EXPECT_GT(delaunay->GetOutput()->GetNumberOfSprings(), delaunay->GetOutput()->GetNumberOfMasses());
  ExpectSameModel(reference->GetOutput(), delaunay->GetOutput());
}

TEST(SMSMAbort, SurfaceSensorMeshFilter)
{
  auto reference = MakeSurface();
  reference->Update();
  auto surface = MakeSurface();
  ExpectAbortedUpdate(surface);
  EXPECT_EQ(surface->GetOutput()->GetNumberOfMasses(), 0u);
  ASSERT_NO_THROW(surface->Update());
  std::cout << "surface sensors " << surface->GetOutput()->GetNumberOfMasses() << ", faces "
            << surface->GetOutput()->GetNumberOfFaces() << std::endl;
  EXPECT_GT(surface->GetOutput()->GetNumberOfFaces(), 100u);
  ExpectSameModel(reference->GetOutput(), surface->GetOutput());
}

TEST(SMSMAbort, ModelAssemblyFilter)
{
  auto thinning = MakeThinning();
  auto delaunay = DelaunayType::New();
  delaunay->SetInput(thinning->GetOutput());
  delaunay->SetRegionImage(Phantom().regions);
  delaunay->SetRegionLabel(1);
  delaunay->Update();
  auto surface = MakeSurface();
  surface->Update();
  const auto make = [&] {
    auto assembly = itk::ModelAssemblyFilter::New();
    assembly->AddInput(delaunay->GetOutput());
    assembly->AddInput(surface->GetOutput());
    return assembly;
  };
  auto reference = make();
  reference->Update();
  auto assembly = make();
  ExpectAbortedUpdate(assembly);
  EXPECT_EQ(assembly->GetOutput()->GetNumberOfMasses(), 0u);
  ASSERT_NO_THROW(assembly->Update());
  std::cout << "assembled: " << assembly->GetOutput()->GetNumberOfMasses() << " masses, "
            << assembly->GetOutput()->GetNumberOfSprings() << " springs, " << assembly->GetNumberOfSurfaceLinks()
            << " surface links" << std::endl;
  EXPECT_GT(assembly->GetNumberOfSurfaceLinks(), 0u);
  ExpectSameModel(reference->GetOutput(), assembly->GetOutput());
}

TEST(SMSMAbort, StableMassSpringModelGenerator)
{
  const auto make = [] {
    auto generator = GeneratorType::New();
    generator->ApplyPreset("ventricle");
    generator->SetSegmentation(Phantom().segmentation);
    generator->SetIntensityImage(Phantom().image);
    return generator;
  };
  auto reference = make();
  reference->Update();
  // The abort is asked of the generator; the step running (region marking) stops at its next check.
  auto generator = make();
  ExpectAbortedUpdate(generator);
  EXPECT_EQ(generator->GetOutput()->GetNumberOfMasses(), 0u);
  EXPECT_EQ(generator->GetRegions(), nullptr);
  EXPECT_TRUE(generator->GetStepTimes().empty()) << "no step finished";

  // Abort in a later step: at the first progress event after 40% (sensor thinning or later).
  {
    float requestedAt = -1.0f;
    bool  aborted = false;
    auto  tag = generator->AddObserver(itk::ProgressEvent(), [&](const itk::EventObject &) {
      if (requestedAt < 0.0f && generator->GetProgress() > 0.4f)
      {
        requestedAt = generator->GetProgress();
        generator->AbortGenerateDataOn();
      }
    });
    try
    {
      generator->Update();
    }
    catch (const itk::ProcessAborted & e)
    {
      aborted = true;
      std::cout << "later abort: requested at " << requestedAt << ", stopped at " << generator->GetProgress()
                << " after steps:";
      for (const auto & step : generator->GetStepTimes())
      {
        std::cout << " " << step.first;
      }
      std::cout << " (" << e.GetDescription() << ")" << std::endl;
    }
    generator->RemoveObserver(tag);
    ASSERT_TRUE(aborted);
    EXPECT_LT(generator->GetProgress(), 1.0f);
    EXPECT_LE(generator->GetProgress() - requestedAt, 0.1f);
    EXPECT_FALSE(generator->GetStepTimes().empty()) << "region marking finished before the abort";
    EXPECT_EQ(generator->GetOutput()->GetNumberOfMasses(), 0u);
    generator->AbortGenerateDataOff();
  }

  ASSERT_NO_THROW(generator->Update());
  std::cout << "generated after the aborts: " << generator->GetOutput()->GetNumberOfMasses() << " masses" << std::endl;
  EXPECT_GT(generator->GetOutput()->GetNumberOfMasses(), 100u);
  ExpectSameModel(reference->GetOutput(), generator->GetOutput());
}

// `smsm generate` writes nothing when the generation fails: no model file, no regions file, no temporary file.
TEST(SMSMAbort, GenerateCommandLeavesNoFileWhenGenerationFails)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-abort");
  ASSERT_FALSE(folder.Path().empty());
  // Two labels and no --label: the generator refuses the input.
  auto labels = LabelImageType::New();
  labels->Graft(Phantom().segmentation);
  auto twoLabels = LabelImageType::New();
  twoLabels->CopyInformation(labels);
  twoLabels->SetRegions(labels->GetLargestPossibleRegion());
  twoLabels->Allocate(true);
  const std::size_t n = labels->GetBufferedRegion().GetNumberOfPixels();
  for (std::size_t i = 0; i < n; ++i)
  {
    twoLabels->GetBufferPointer()[i] = labels->GetBufferPointer()[i];
  }
  twoLabels->GetBufferPointer()[0] = 2;
  const std::string input = folder.File("two-labels.nrrd");
  itk::SMSMWriteImage(twoLabels.GetPointer(), input);
  const std::string model = folder.File("model.vtp");
  const std::string regions = folder.File("regions.nrrd");
  const auto        result = itk::SMSMTest::RunCommand(std::string(SMSM_EXECUTABLE) + " generate '" + input + "' -o '" +
                                                  model + "' --regions '" + regions + "'",
                                                folder.Path());
  std::cout << "exit " << result.exitCode << ": " << result.output;
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_NE(result.output.find("labels"), std::string::npos);
  EXPECT_FALSE(itksys::SystemTools::FileExists(model));
  EXPECT_FALSE(itksys::SystemTools::FileExists(regions));
  itksys::Directory directory;
  directory.Load(folder.Path());
  for (unsigned long i = 0; i < directory.GetNumberOfFiles(); ++i)
  {
    const std::string name = directory.GetFile(i);
    EXPECT_EQ(name.find(".writing-"), std::string::npos) << "temporary file left: " << name;
  }
}

// An interrupt (SIGINT) during `smsm generate`, sent once --verbose says the generation has begun: the command
// stops (exit 1, "interrupted") and leaves neither the model nor a temporary or partial file.
TEST(SMSMAbort, GenerateCommandInterruptedLeavesNoPartialFile)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-abort");
  ASSERT_FALSE(folder.Path().empty());
  const std::string input = folder.File("ventricle.nrrd");
  itk::SMSMWriteImage(Phantom().segmentation.GetPointer(), input);
  const std::string model = folder.File("model.vtp");
  // A 2 mm sensor spacing: the generation takes far longer than the signal takes to arrive.
  const auto result =
    itk::SMSMTest::RunCommandAndSignal(std::string(SMSM_EXECUTABLE) + " generate '" + input + "' -o '" + model +
                                         "' --preset ventricle --sensor-spacing 2 --verbose",
                                       folder.Path(),
                                       "generating the model",
                                       SIGINT,
                                       folder.File("output.txt"));
  std::cout << "exit " << result.exitCode << ": " << result.output;
  ASSERT_TRUE(result.signalled) << "the generation never started";
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_NE(result.output.find("interrupted"), std::string::npos);
  EXPECT_FALSE(itksys::SystemTools::FileExists(model));
  itksys::Directory directory;
  directory.Load(folder.Path());
  for (unsigned long i = 0; i < directory.GetNumberOfFiles(); ++i)
  {
    const std::string name = directory.GetFile(i);
    EXPECT_EQ(name.find(".writing-"), std::string::npos) << "temporary file left: " << name;
  }
}
