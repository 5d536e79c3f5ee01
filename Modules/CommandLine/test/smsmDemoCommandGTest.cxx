/*=========================================================================
 *
 *  StableMassSpringModels: tests of smsm demo, the README's main job
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMTestUtilities.h"

#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

#include <iostream>
#include <regex>

namespace
{
/** The number after "key": {... "dice": in the demo's report.json, for the method `section`. */
double
ReportDice(const std::string & report, const std::string & section)
{
  const std::regex pattern("\"" + section + "\": \\{\"dice\": ([0-9.eE+-]+)");
  std::smatch      match;
  if (!std::regex_search(report, match, pattern))
  {
    ADD_FAILURE() << "no " << section << " Dice in the report:\n" << report;
    return 0.0;
  }
  return std::stod(match[1]);
}
} // namespace

TEST(SmsmDemo, VentricleEndToEndBeatsOtsu)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-demo");
  const std::string              out = folder.File("demo");
  const auto                     result = itk::SMSMTest::RunCommand(
    std::string(SMSM_EXECUTABLE) + " demo -o '" + out + "' --size 48 --spacing 2.8 --no-pictures", folder.Path());
  std::cout << result.output;
  ASSERT_EQ(result.exitCode, 0);
  for (const char * file : { "model.vtp",
                             "deformed-model.vtp",
                             "segmentation.nii.gz",
                             "otsu.nii.gz",
                             "report.json",
                             "sample/image.nii.gz",
                             "patient/segmentation.nii.gz" })
  {
    EXPECT_TRUE(itksys::SystemTools::FileExists(out + "/" + file)) << file;
  }
  const std::string report = itk::SMSMTest::ReadTextFile(out + "/report.json");
  const double      smsm = ReportDice(report, "smsm");
  const double      otsu = ReportDice(report, "otsu");
  std::cout << "demo Dice: SMSM " << smsm << ", Otsu " << otsu << std::endl;
  EXPECT_GT(smsm, otsu);
  EXPECT_GT(smsm, 0.85);
  EXPECT_NE(result.output.find("Otsu"), std::string::npos);
}

TEST(SmsmDemo, ErrorsAreOneLine)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-demo-errors");
  // A sample segmentation without a patient image is a usage error that names the missing option (issue 17).
  auto result = itk::SMSMTest::RunCommand(std::string(SMSM_EXECUTABLE) + " demo -o '" + folder.File("x") +
                                            "' --sample-segmentation /nonexistent.nii.gz",
                                          folder.Path());
  EXPECT_EQ(result.exitCode, 2) << result.output;
  EXPECT_NE(result.output.find("--patient-image"), std::string::npos) << result.output;
  // An unknown case is a usage error.
  result = itk::SMSMTest::RunCommand(std::string(SMSM_EXECUTABLE) + " demo --case liver", folder.Path());
  EXPECT_EQ(result.exitCode, 2) << result.output;
}

TEST(SmsmDemo, OutputFolderNameIsNeverRunAsCommand)
{
  // The demo starts `smsm render` for its model picture, on a file in a staging folder beside the output folder. A
  // parent folder whose name holds shell syntax must stay a name: the commands in it must not run, and the demo
  // still writes its files.
  itk::SMSMTest::TemporaryFolder folder("smsm-demo-name");
  const std::string              name = "in $(touch injected) `touch injected2` \"; touch injected3; \"";
  const std::string              parent = folder.File(name);
  ASSERT_TRUE(itksys::SystemTools::MakeDirectory(parent));
  // Run from the test's folder with a relative output path, so that a command run by a shell would write there.
  const auto result = itk::SMSMTest::RunCommand("cd '" + folder.Path() + "' && " + SMSM_EXECUTABLE + " demo -o '" +
                                                  name + "/out' --size 24 --spacing 5",
                                                folder.Path());
  std::cout << result.output;
  ASSERT_EQ(result.exitCode, 0);
  EXPECT_TRUE(itksys::SystemTools::FileExists(parent + "/out/model.vtp"));
  for (const char * file : { "injected", "injected2", "injected3" })
  {
    EXPECT_FALSE(itksys::SystemTools::FileExists(folder.File(file))) << file << " was created by the shell";
  }
}
