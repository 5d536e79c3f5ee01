/*=========================================================================
 *
 *  StableMassSpringModels: tests of smsm generate --labels, info and segment with several structures
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMImageIO.h"
#include "itkSMSMRendering.h"
#include "itkSMSMStructureSetPhantom.h"
#include "itkSMSMTestUtilities.h"
#include "itkStableMassSpringModelFileReader.h"

#include "itkImageRegionConstIterator.h"

#include "gtest/gtest.h"

#include <algorithm>
#include <map>

namespace
{
using itk::SMSMTest::RunCommand;

/** Runs the smsm program in the folder (file names relative to it). */
itk::SMSMTest::CommandResult
Smsm(const itk::SMSMTest::TemporaryFolder & folder, const std::string & arguments)
{
  return RunCommand("cd '" + folder.Path() + "' && '" + std::string(SMSM_EXECUTABLE) + "' " + arguments, folder.Path());
}

std::size_t
Lines(const std::string & text)
{
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}
} // namespace

TEST(SMSMMultiStructureCommand, GenerateInfoSegmentEvaluateALabelMap)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-multi");
  const double                   noShift[3] = { 0.0, 0.0, 0.0 };
  const double                   shift[3] = { 2.0, 1.0, -1.5 };
  const auto                     sample = itk::SMSMTest::MakeStructureSetPhantom(noShift, 1.0, 4.0);
  const auto                     patient = itk::SMSMTest::MakeStructureSetPhantom(shift, 0.95, 4.0, 5);
  itk::SMSMWriteImage(sample.labels.GetPointer(), folder.File("labels.nii.gz"));
  itk::SMSMWriteImage(sample.image.GetPointer(), folder.File("image.nii.gz"));
  itk::SMSMWriteImage(patient.labels.GetPointer(), folder.File("truth.nii.gz"));
  itk::SMSMWriteImage(patient.image.GetPointer(), folder.File("patient.nii.gz"));

  auto r = Smsm(folder, "generate labels.nii.gz --image image.nii.gz --labels 11,12,13 -o set.vtp");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("3 structures"), std::string::npos) << r.output;
  const auto set = itk::ReadStableMassSpringModel(folder.File("set.vtp"));
  EXPECT_EQ(set->GetStructureLabels(), (std::vector<int>{ 11, 12, 13 }));

  r = Smsm(folder, "info set.vtp");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("structures: 3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("structure 11:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("touches 12 ("), std::string::npos) << r.output;
  r = Smsm(folder, "info --json set.vtp");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("\"structures\": ["), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("{\"label\": 13"), std::string::npos) << r.output;

  r = Smsm(folder, "segment set.vtp patient.nii.gz -o result.nii.gz --output-model deformed.vtp --json");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("\"structures\": ["), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("{\"label\": 12, \"voxels\": "), std::string::npos) << r.output;
  EXPECT_TRUE(itk::ReadStableMassSpringModel(folder.File("deformed.vtp"))->HasStructures());
  // One label map with the sample's values.
  const auto                 result = itk::SMSMReadImage<itk::Image<float, 3>>(folder.File("result.nii.gz"));
  std::map<int, std::size_t> values;
  for (itk::ImageRegionConstIterator<itk::Image<float, 3>> it(result, result->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    ++values[static_cast<int>(it.Get())];
  }
  EXPECT_EQ(values.size(), 4u);
  EXPECT_GT(values[11], 0u);
  EXPECT_GT(values[12], 0u);
  EXPECT_GT(values[13], 0u);

  // render-slices draws each structure's outline in its own colour, with a legend.
  r = Smsm(folder, "render-slices patient.nii.gz -o slices.png --segmentation result.nii.gz --width 600 --height 300");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const auto picture = itk::SMSMTest::ReadPNG(folder.File("slices.png"));
  for (unsigned int structure = 0; structure < 3; ++structure)
  {
    const auto c = itk::SMSMGroupColour(structure);
    EXPECT_GT(itk::SMSMTest::CountColour(picture, c[0], c[1], c[2]), 50u) << structure;
  }

  // evaluate compares the two label maps label by label.
  r = Smsm(folder, "evaluate truth.nii.gz result.nii.gz --json");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const std::string label : { "11", "12", "13" })
  {
    const auto at = r.output.find("\"label\": " + label);
    ASSERT_NE(at, std::string::npos) << r.output;
    const auto dice = r.output.find("\"dice\": ", at);
    ASSERT_NE(dice, std::string::npos) << r.output;
    EXPECT_GT(std::stod(r.output.substr(dice + 8)), 0.85) << label << ": " << r.output;
  }
}

TEST(SMSMMultiStructureCommand, BadLabelsAndOptionsGetOneLine)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-multi-bad");
  const double                   noShift[3] = { 0.0, 0.0, 0.0 };
  const auto                     sample = itk::SMSMTest::MakeStructureSetPhantom(noShift, 1.0, 0.0);
  itk::SMSMWriteImage(sample.labels.GetPointer(), folder.File("labels.nii.gz"));
  itk::SMSMWriteImage(sample.image.GetPointer(), folder.File("image.nii.gz"));

  // Usage errors: exit 2.
  for (const std::string options : { "--labels 11,12 --label 11",
                                     "--labels 11,12 --all-labels",
                                     "--min-volume 5",
                                     "--labels 11,0",
                                     "--labels 11,2.5",
                                     "--labels 12",
                                     "--labels 11,11",
                                     "--labels 11,12 --regions regions.nii.gz" })
  {
    const auto r = Smsm(folder, "generate labels.nii.gz -o set.vtp " + options);
    EXPECT_EQ(r.exitCode, 2) << options << ": " << r.output;
  }
  // Runtime errors: exit 1, one line that names the problem; no model file left.
  const std::map<std::string, std::string> failures = {
    { "--labels 11,99", "label 99" },
    { "--all-labels --min-volume 1e9", "--all-labels" },
  };
  for (const auto & failure : failures)
  {
    const auto r = Smsm(folder, "generate labels.nii.gz -o set.vtp " + failure.first);
    EXPECT_EQ(r.exitCode, 1) << failure.first << ": " << r.output;
    EXPECT_EQ(Lines(r.output), 1u) << r.output;
    EXPECT_NE(r.output.find("smsm: error: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(failure.second), std::string::npos) << failure.first << ": " << r.output;
    EXPECT_FALSE(itksys::SystemTools::FileExists(folder.File("set.vtp"))) << failure.first;
  }
  // An intensity image is not a label map.
  const auto noisy = itk::SMSMTest::MakeStructureSetPhantom(noShift, 1.0, 4.0);
  itk::SMSMWriteImage(noisy.image.GetPointer(), folder.File("noisy.nii.gz"));
  auto r = Smsm(folder, "generate noisy.nii.gz -o set.vtp --all-labels");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("not a label"), std::string::npos) << r.output;

  // segment --report shows one structure: refused for a set.
  r = Smsm(folder, "generate labels.nii.gz --labels 12,13 -o set.vtp");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = Smsm(folder, "segment set.vtp image.nii.gz -o out.nii.gz --report out.html");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("--report"), std::string::npos) << r.output;
  EXPECT_FALSE(itksys::SystemTools::FileExists(folder.File("out.nii.gz")));
}
