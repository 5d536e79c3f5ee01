/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The bad-input matrix of the whole pipeline: each case has its exact expected outcome, a clear exception
// naming the problem or a correct result. (Model files from a newer format version and springs that reference
// missing masses are in itkStableMassSpringModelFileIOGTest; collinear landmarks and a model placed outside the
// image in itkSMSMRegistrationFilterGTest.) Also: the whole pipeline is deterministic.
#include "../../Application/test/itkSMSMBadImageFiles.h"
#include "itkSMSMImageIO.h"
#include "itkSMSMPhantom.h"
#include "itkSMSMRegistrationFilter.h"
#include "itkSensorCentroidThinningFilter.h"
#include "itkStableMassSpringModelFileWriter.h"
#include "itkStableMassSpringModelGenerator.h"

#include "itkImageFileWriter.h"
#include "itkImageRegionIterator.h"
#include "itkMultiThreaderBase.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

namespace
{
using FloatImageType = itk::Image<float, 3>;
using MaskType = itk::Image<unsigned char, 3>;
using GeneratorType = itk::StableMassSpringModelGenerator<FloatImageType, FloatImageType>;
using ModelType = itk::StableMassSpringModel;

FloatImageType::Pointer
MakeImage(unsigned int n, double spacing = 1.0)
{
  auto image = FloatImageType::New();
  image->SetRegions(FloatImageType::SizeType{ { n, n, n } });
  FloatImageType::SpacingType s;
  s.Fill(spacing);
  image->SetSpacing(s);
  image->Allocate(true);
  return image;
}

/** A ball of radius r (mm) around the grid centre, with value `inside`. */
void
AddBall(FloatImageType * image, double r, float inside, double shift = 0.0)
{
  const auto n = image->GetLargestPossibleRegion().GetSize();
  for (itk::ImageRegionIterator<FloatImageType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    FloatImageType::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    double d2 = 0.0;
    for (unsigned int k = 0; k < 3; ++k)
    {
      const double c = 0.5 * (n[k] - 1) * image->GetSpacing()[k] + (k == 0 ? shift : 0.0);
      d2 += (p[k] - c) * (p[k] - c);
    }
    if (d2 <= r * r)
    {
      it.Set(inside);
    }
  }
}

/** The message of the exception `run` throws (fails the test when it throws none). */
template <typename F>
std::string
MessageOf(F && run)
{
  try
  {
    run();
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  ADD_FAILURE() << "no exception";
  return std::string();
}

ModelType::Pointer
Generate(const FloatImageType * segmentation, double spacing = 6.0, double objectLabel = 0.0)
{
  auto generator = GeneratorType::New();
  generator->SetSegmentation(segmentation);
  generator->SetSensorSpacing(spacing);
  generator->SetInputObjectLabel(objectLabel);
  generator->SetObjectIntensity(100.0);
  generator->Update();
  ModelType::Pointer model = generator->GetOutput();
  model->DisconnectPipeline();
  return model;
}

std::string
FileBytes(const std::string & file)
{
  std::ifstream      in(file, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}
} // namespace

TEST(SMSMBadInput, EmptySegmentation)
{
  const auto message = MessageOf([&]() { Generate(MakeImage(24)); });
  std::cout << "empty: " << message << std::endl;
  EXPECT_NE(message.find("empty"), std::string::npos);
}

TEST(SMSMBadInput, OneVoxel)
{
  // One voxel (1 mm^3) is below the default minimum component volume (10 mm^3): refused with a message.
  auto image = MakeImage(24);
  image->SetPixel({ { 12, 12, 12 } }, 1.0f);
  const auto message = MessageOf([&]() { Generate(image); });
  std::cout << "one voxel: " << message << std::endl;
  EXPECT_FALSE(message.empty());
}

TEST(SMSMBadInput, StructureTouchingTheBorder)
{
  // A ball cut by the image border still gives a closed surface and a valid model.
  auto image = MakeImage(32);
  AddBall(image, 11.0, 1.0f, 10.0);
  const auto model = Generate(image);
  EXPECT_NO_THROW(model->Validate());
  EXPECT_TRUE(model->CheckSurface().closed);
  std::cout << "border: " << model->GetNumberOfMasses() << " masses, " << model->GetNumberOfFaces() << " faces"
            << std::endl;
}

TEST(SMSMBadInput, LabelNotPresentAndNonBinary)
{
  auto image = MakeImage(32);
  AddBall(image, 10.0, 2.0f);
  AddBall(image, 5.0, 3.0f);
  auto message = MessageOf([&]() { Generate(image, 6.0, 7.0); });
  std::cout << "label 7: " << message << std::endl;
  EXPECT_NE(message.find("7"), std::string::npos);
  message = MessageOf([&]() { Generate(image); });
  std::cout << "two labels, none chosen: " << message << std::endl;
  EXPECT_NE(message.find("label"), std::string::npos);
  // Choosing one of the labels works.
  EXPECT_NO_THROW(Generate(image, 6.0, 2.0)->Validate());
}

TEST(SMSMBadInput, FloatSegmentations)
{
  auto binary = MakeImage(32);
  AddBall(binary, 10.0, 1.0f);
  EXPECT_NO_THROW(Generate(binary)->Validate());
  auto fractional = MakeImage(32);
  AddBall(fractional, 10.0, 0.5f);
  const auto message = MessageOf([&]() { Generate(fractional); });
  std::cout << "0/0.5 float: " << message << std::endl;
  EXPECT_FALSE(message.empty());
}

TEST(SMSMBadInput, WrongDimension)
{
  const std::string file2D = ::testing::TempDir() + "/smsm-bad-2d.nii.gz";
  const std::string file4D = ::testing::TempDir() + "/smsm-bad-4d.nii.gz";
  {
    auto image = itk::Image<float, 2>::New();
    image->SetRegions(itk::Image<float, 2>::SizeType{ { 8, 8 } });
    image->Allocate(true);
    itk::WriteImage(image, file2D);
    auto volume = itk::Image<float, 4>::New();
    volume->SetRegions(itk::Image<float, 4>::SizeType{ { 4, 4, 4, 3 } });
    volume->Allocate(true);
    itk::WriteImage(volume, file4D);
  }
  for (const std::string & file : { file2D, file4D })
  {
    const auto message = MessageOf([&]() { itk::SMSMReadImage<FloatImageType>(file); });
    std::cout << file << ": " << message << std::endl;
    EXPECT_NE(message.find("dimensions"), std::string::npos);
    std::remove(file.c_str());
  }
}

TEST(SMSMBadInput, ImageFilesThatWouldReadWrongOrAbort)
{
  // Issue 17, classes 1 and 2: each of these read silently wrong (or aborted the process) before the checked
  // read path; now each is refused with the file's name and a key phrase. All variants are in
  // itkSMSMImageInputGTest; here two of each class.
  itk::SMSMTest::TemporaryFolder      folder("smsm-bad-image");
  std::vector<smsmimagetest::BadFile> files = smsmimagetest::BadImageFiles(folder);
  const std::vector<std::string>      chosen = { "cut-half.nii",  "cut-trailer.nii.gz", "vox-offset-past-end.nii",
                                                 "dim3-zero.nii", "dim0-eight.nii",     "complex64.nii",
                                                 "rgb24.nii",     "spacing-nan.nii.gz", "spacing-negative.nii",
                                                 "sform-nan.nii", "sform-sheared.nii",  "bad-header.nrrd",
                                                 "garbage.h5" };
  for (const auto & d : smsmimagetest::DicomFiles())
  {
    files.push_back(d);
  }
  for (const auto & bad : files)
  {
    if (bad.name.find(".dcm") == std::string::npos && std::find(chosen.begin(), chosen.end(), bad.name) == chosen.end())
    {
      continue;
    }
    const std::string file = folder.File(bad.name);
    smsmimagetest::WriteBytes(file, bad.bytes);
    const auto message = MessageOf([&]() { itk::SMSMReadImage<FloatImageType>(file); });
    std::cout << bad.name << ": " << message << std::endl;
    EXPECT_NE(message.find(file), std::string::npos) << bad.name;
    EXPECT_NE(message.find(bad.phrase), std::string::npos) << bad.name;
  }
}

TEST(SMSMBadInput, HugeAndTinySensorSpacing)
{
  auto image = MakeImage(32);
  AddBall(image, 10.0, 1.0f);
  // A spacing larger than the object: one volumetric sensor, still a valid model with a surface.
  const auto model = Generate(image, 1000.0);
  EXPECT_NO_THROW(model->Validate());
  EXPECT_EQ(model->ComputeStatistics().perGroup[0].sensors, 1u);
  // A spacing far below the voxel size: the automatic surface edge keeps at least 1.2 voxels, so the model is
  // still made and valid.
  EXPECT_NO_THROW(Generate(image, 0.005)->Validate());
  // An explicit surface edge far below the voxel size: the surface cannot resolve it and refuses up front (rather
  // than splitting triangles without end).
  const auto message = MessageOf([&]() {
    auto generator = GeneratorType::New();
    generator->SetSegmentation(image);
    generator->SetSensorSpacing(6.0);
    generator->SetSurfaceEdgeLength(0.005);
    generator->SetObjectIntensity(100.0);
    generator->Update();
  });
  std::cout << "tiny spacing: " << message << std::endl;
  EXPECT_NE(message.find("edge length"), std::string::npos);
  // More seeds than the thinning's limit (4,000,000 by default; here lowered to 1000): refused up front.
  auto regions = itk::Image<unsigned char, 3>::New();
  regions->SetRegions(image->GetLargestPossibleRegion());
  regions->Allocate(true);
  for (itk::ImageRegionIterator<itk::Image<unsigned char, 3>> it(regions, regions->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    it.Set(image->GetPixel(it.GetIndex()) != 0.0f ? 1 : 0);
  }
  auto thinning = itk::SensorCentroidThinningFilter<itk::Image<unsigned char, 3>>::New();
  thinning->SetRegionImage(regions);
  thinning->SetRegionLabel(1);
  thinning->SetNeighbourhoodRadius(0.5);
  thinning->SetMaximumNumberOfSeeds(1000);
  const auto seeds = MessageOf([&]() { thinning->Update(); });
  std::cout << "too many seeds: " << seeds << std::endl;
  EXPECT_NE(seeds.find("seed"), std::string::npos);
}

TEST(SMSMBadInput, NonFiniteIntensities)
{
  // A sample image and a patient image with NaN and infinite voxels: no NaN in the model or the result.
  auto segmentation = MakeImage(32);
  AddBall(segmentation, 10.0, 1.0f);
  auto image = MakeImage(32);
  AddBall(image, 10.0, 100.0f);
  image->SetPixel({ { 16, 16, 16 } }, std::numeric_limits<float>::quiet_NaN());
  image->SetPixel({ { 5, 16, 16 } }, std::numeric_limits<float>::infinity());
  image->SetPixel({ { 26, 16, 16 } }, -std::numeric_limits<float>::infinity());
  auto generator = GeneratorType::New();
  generator->SetSegmentation(segmentation);
  generator->SetIntensityImage(image);
  generator->SetSensorSpacing(6.0);
  ModelType::Pointer model;
  try
  {
    generator->Update();
    model = generator->GetOutput();
  }
  catch (const itk::ExceptionObject & e)
  {
    // A clear refusal is also an acceptable outcome.
    std::cout << "non-finite sample image refused: " << e.GetDescription() << std::endl;
    EXPECT_NE(std::string(e.GetDescription()).find("finite"), std::string::npos);
    return;
  }
  for (const auto & m : model->GetMasses())
  {
    EXPECT_TRUE(std::isfinite(m.targetIntensity) && std::isfinite(m.intensityTolerance));
  }
  auto registration = itk::SMSMRegistrationFilter<FloatImageType, MaskType>::New();
  registration->SetModel(model);
  registration->SetImage(image);
  try
  {
    registration->Update();
    for (const auto & m : registration->GetOutputModel()->GetMasses())
    {
      EXPECT_TRUE(std::isfinite(m.position[0]) && std::isfinite(m.position[1]) && std::isfinite(m.position[2]));
    }
    std::cout << "non-finite image: " << registration->GetNumberOfIterationsRun() << " iterations, finite result"
              << std::endl;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cout << "non-finite patient image refused: " << e.GetDescription() << std::endl;
    EXPECT_NE(std::string(e.GetDescription()).find("finite"), std::string::npos);
  }
}

TEST(SMSMDeterminism, WholePipelineIsByteIdenticalForOneAndTwoThreads)
{
  itk::SMSMPhantomParameters sample;
  sample.size = { { 48, 48, 48 } };
  sample.spacing = { { 2.8, 2.8, 2.8 } };
  auto patient = sample;
  patient.seed = 5;
  patient.scale = 1.05;
  patient.defectFraction = 0.2;
  const auto  samplePhantom = itk::MakeSMSMPhantom(sample);
  const auto  patientPhantom = itk::MakeSMSMPhantom(patient);
  std::string bytes[2][2];
  for (int run = 0; run < 2; ++run)
  {
    const unsigned int threads = run == 0 ? 1 : 2;
    itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(threads);
    auto generator = itk::StableMassSpringModelGenerator<MaskType, FloatImageType>::New();
    generator->ApplyPreset("ventricle");
    generator->SetSegmentation(samplePhantom.segmentation);
    generator->SetIntensityImage(samplePhantom.image);
    generator->Update();
    auto registration = itk::SMSMRegistrationFilter<FloatImageType, MaskType>::New();
    registration->SetModel(generator->GetOutput());
    registration->SetImage(patientPhantom.image);
    registration->SizeInvariantOn();
    registration->Update();
    const std::string prefix = ::testing::TempDir() + "/smsm-determinism-" + std::to_string(threads);
    itk::WriteStableMassSpringModel(registration->GetOutputModel(), prefix + ".vtp");
    itk::SMSMWriteImage(registration->GetSegmentation(), prefix + ".nii.gz");
    bytes[run][0] = FileBytes(prefix + ".vtp");
    bytes[run][1] = FileBytes(prefix + ".nii.gz");
    std::remove((prefix + ".vtp").c_str());
    std::remove((prefix + ".nii.gz").c_str());
    std::cout << threads << " thread(s): " << registration->GetNumberOfIterationsRun() << " iterations, model file "
              << bytes[run][0].size() << " bytes" << std::endl;
  }
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(0);
  EXPECT_FALSE(bytes[0][0].empty());
  EXPECT_TRUE(bytes[0][0] == bytes[1][0]) << "deformed model files differ";
  EXPECT_TRUE(bytes[0][1] == bytes[1][1]) << "segmentation files differ";
}
