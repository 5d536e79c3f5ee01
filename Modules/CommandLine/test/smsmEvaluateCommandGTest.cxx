/*=========================================================================
 *
 *  StableMassSpringModels: tests of smsm evaluate
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMImageIO.h"
#include "itkSMSMSegmentationMetrics.h"
#include "itkSMSMTestUtilities.h"

#include "itkImageRegionIteratorWithIndex.h"

#include "gtest/gtest.h"

#include <iostream>

namespace
{
using MaskType = itk::Image<unsigned char, 3>;
using itk::SMSMTest::RunCommand;

MaskType::Pointer
Ball(double cx, double radius, unsigned int n = 32, double spacing = 1.0)
{
  auto               image = MaskType::New();
  MaskType::SizeType size;
  size.Fill(n);
  image->SetRegions(MaskType::RegionType(size));
  MaskType::SpacingType s;
  s.Fill(spacing);
  image->SetSpacing(s);
  MaskType::PointType origin;
  origin.Fill(-0.5 * n * spacing);
  image->SetOrigin(origin);
  image->Allocate(true);
  itk::ImageRegionIteratorWithIndex<MaskType> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    MaskType::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    it.Set(radius >= 0.0 && (p[0] - cx) * (p[0] - cx) + p[1] * p[1] + p[2] * p[2] <= radius * radius ? 255 : 0);
  }
  return image;
}

double
JsonValue(const std::string & json, const std::string & key)
{
  const auto pos = json.find("\"" + key + "\":");
  if (pos == std::string::npos)
  {
    return -1.0;
  }
  return std::stod(json.substr(pos + key.size() + 3));
}
} // namespace

TEST(SMSMEvaluateCommand, PrintsTheLibraryMeasures)
{
  itk::SMSMTest::TemporaryFolder folder;
  const auto                     reference = Ball(0.0, 9.0);
  const auto                     segmentation = Ball(2.0, 8.0);
  itk::SMSMWriteImage(reference.GetPointer(), folder.File("reference.nii.gz"));
  itk::SMSMWriteImage(segmentation.GetPointer(), folder.File("segmentation.nrrd"));
  const itk::SMSMSegmentationMetrics expected = itk::ComputeSMSMSegmentationMetrics(reference, segmentation);
  std::cout << "library: " << expected << std::endl;

  const std::string command = std::string(SMSM_EXECUTABLE) + " evaluate '" + folder.File("reference.nii.gz") + "' '" +
                              folder.File("segmentation.nrrd") + "'";
  const auto text = RunCommand(command, folder.Path());
  std::cout << text.output;
  EXPECT_EQ(text.exitCode, 0);
  EXPECT_NE(text.output.find("Dice"), std::string::npos);
  EXPECT_NE(text.output.find("95% Hausdorff"), std::string::npos);
  EXPECT_NE(text.output.find("Mean surface distance"), std::string::npos);

  const auto json = RunCommand(command + " --json", folder.Path());
  std::cout << json.output;
  ASSERT_EQ(json.exitCode, 0);
  EXPECT_NEAR(JsonValue(json.output, "dice"), expected.dice, 1e-8);
  EXPECT_NEAR(JsonValue(json.output, "jaccard"), expected.jaccard, 1e-8);
  EXPECT_NEAR(JsonValue(json.output, "hausdorff_mm"), expected.hausdorff, 1e-5);
  EXPECT_NEAR(JsonValue(json.output, "hausdorff95_mm"), expected.hausdorff95, 1e-5);
  EXPECT_NEAR(JsonValue(json.output, "mean_surface_distance_mm"), expected.meanSurfaceDistance, 1e-5);
  EXPECT_EQ(JsonValue(json.output, "reference_voxels"), static_cast<double>(expected.referenceVoxels));
}

TEST(SMSMEvaluateCommand, EmptySegmentationGivesNullDistances)
{
  itk::SMSMTest::TemporaryFolder folder;
  itk::SMSMWriteImage(Ball(0.0, 6.0).GetPointer(), folder.File("reference.nii.gz"));
  itk::SMSMWriteImage(Ball(0.0, -1.0).GetPointer(), folder.File("empty.nii.gz"));
  const auto json = RunCommand(std::string(SMSM_EXECUTABLE) + " evaluate --json '" + folder.File("reference.nii.gz") +
                                 "' '" + folder.File("empty.nii.gz") + "'",
                               folder.Path());
  std::cout << json.output;
  EXPECT_EQ(json.exitCode, 0);
  EXPECT_NE(json.output.find("\"dice\": 0"), std::string::npos);
  EXPECT_NE(json.output.find("\"hausdorff_mm\": null"), std::string::npos);
}

TEST(SMSMEvaluateCommand, DifferentGridsExitWithOne)
{
  itk::SMSMTest::TemporaryFolder folder;
  itk::SMSMWriteImage(Ball(0.0, 6.0).GetPointer(), folder.File("reference.nii.gz"));
  itk::SMSMWriteImage(Ball(0.0, 6.0, 16, 2.0).GetPointer(), folder.File("coarse.nii.gz"));
  const auto result = RunCommand(std::string(SMSM_EXECUTABLE) + " evaluate '" + folder.File("reference.nii.gz") +
                                   "' '" + folder.File("coarse.nii.gz") + "'",
                                 folder.Path());
  std::cout << result.output;
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_NE(result.output.find("different grids"), std::string::npos);
  EXPECT_NE(result.output.find("Resample"), std::string::npos);
  // One line, no ITK file/line prefix.
  EXPECT_EQ(result.output.find("ITK ERROR"), std::string::npos);

  const auto missing = RunCommand(std::string(SMSM_EXECUTABLE) + " evaluate '" + folder.File("nothing.nii.gz") + "' '" +
                                    folder.File("coarse.nii.gz") + "'",
                                  folder.Path());
  EXPECT_EQ(missing.exitCode, 1);
  EXPECT_NE(missing.output.find("no such file"), std::string::npos) << missing.output;
  const auto usage =
    RunCommand(std::string(SMSM_EXECUTABLE) + " evaluate '" + folder.File("reference.nii.gz") + "'", folder.Path());
  EXPECT_EQ(usage.exitCode, 2);
}

// An atlas of two labels against the binary segmentation of one: --label N compares that structure, without it a
// warning says what to give; two label maps give every label's measures.
TEST(SMSMEvaluateCommand, LabelOfAnAtlasAndEveryLabelOfTwoLabelMaps)
{
  itk::SMSMTest::TemporaryFolder folder;
  auto                           atlas = Ball(-8.0, 6.0);
  const auto                     right = Ball(8.0, 6.0);
  for (std::size_t i = 0; i < atlas->GetLargestPossibleRegion().GetNumberOfPixels(); ++i)
  {
    auto & v = atlas->GetBufferPointer()[i];
    v = v ? 1 : (right->GetBufferPointer()[i] ? 2 : 0);
  }
  itk::SMSMWriteImage(atlas.GetPointer(), folder.File("atlas.nii.gz"));
  itk::SMSMWriteImage(right.GetPointer(), folder.File("right.nii.gz"));
  const std::string smsm = "cd '" + folder.Path() + "' && " + std::string(SMSM_EXECUTABLE) + " ";

  const auto whole = RunCommand(smsm + "evaluate atlas.nii.gz right.nii.gz", folder.Path());
  EXPECT_EQ(whole.exitCode, 0) << whole.output;
  EXPECT_NE(whole.output.find("smsm: warning: The reference has 2 labels (1, 2) but the segmentation is a binary "
                              "mask"),
            std::string::npos)
    << whole.output;
  EXPECT_NE(whole.output.find("give --label"), std::string::npos) << whole.output;

  const auto labelled = RunCommand(smsm + "--json evaluate atlas.nii.gz right.nii.gz --label 2", folder.Path());
  EXPECT_EQ(labelled.exitCode, 0) << labelled.output;
  EXPECT_EQ(JsonValue(labelled.output, "dice"), 1.0) << labelled.output;
  EXPECT_NE(labelled.output.find("\"label\": 2"), std::string::npos) << labelled.output;
  EXPECT_NE(labelled.output.find("\"warnings\": []"), std::string::npos) << labelled.output;
  EXPECT_EQ(labelled.output.find("smsm: warning"), std::string::npos) << labelled.output;

  const auto missing = RunCommand(smsm + "evaluate atlas.nii.gz right.nii.gz --label 5", folder.Path());
  EXPECT_EQ(missing.exitCode, 1) << missing.output;
  EXPECT_EQ(missing.output,
            "smsm: error: Label 5 is not in the reference, which has 2 labels (1, 2); give one of its "
            "labels with --label / label=\n");

  const auto maps = RunCommand(smsm + "--json evaluate atlas.nii.gz atlas.nii.gz", folder.Path());
  EXPECT_EQ(maps.exitCode, 0) << maps.output;
  EXPECT_NE(maps.output.find("\"per_label\": [\n    {\"label\": 1,"), std::string::npos) << maps.output;
  EXPECT_NE(maps.output.find("{\"label\": 2,"), std::string::npos) << maps.output;
  const auto table = RunCommand(smsm + "evaluate atlas.nii.gz atlas.nii.gz", folder.Path());
  EXPECT_NE(table.output.find("Per label (both are label maps):"), std::string::npos) << table.output;
}
