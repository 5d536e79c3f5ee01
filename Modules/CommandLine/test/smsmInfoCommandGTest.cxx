/*=========================================================================
 *
 *  StableMassSpringModels: tests of smsm info
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMTestModels.h"
#include "itkSMSMTestUtilities.h"
#include "itkStableMassSpringModelFileWriter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

TEST(SmsmInfo, PrintsStatisticsAndErrorsInOneLine)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-info");
  const std::string              model = folder.File("model.vtp");
  itk::WriteStableMassSpringModel(itk::SMSMTest::MakeOctahedronModel(), model);
  const std::string smsm = SMSM_EXECUTABLE;

  auto result = itk::SMSMTest::RunCommand(smsm + " info '" + model + "'", folder.Path());
  EXPECT_EQ(result.exitCode, 0) << result.output;
  EXPECT_NE(result.output.find("closed yes, manifold yes"), std::string::npos) << result.output;
  result = itk::SMSMTest::RunCommand(smsm + " info --json '" + model + "'", folder.Path());
  EXPECT_EQ(result.exitCode, 0) << result.output;
  EXPECT_NE(result.output.find("\"closed\": true"), std::string::npos) << result.output;

  // A truncated model file: exit 1 and a single line (VTK's own error log must not reach the terminal).
  const std::string text = itk::SMSMTest::ReadTextFile(model);
  const std::string truncated = folder.File("truncated.vtp");
  std::ofstream(truncated, std::ios::binary) << text.substr(0, text.size() / 2) << "\n</VTKFile>\n";
  result = itk::SMSMTest::RunCommand(smsm + " info '" + truncated + "'", folder.Path());
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_EQ(std::count(result.output.begin(), result.output.end(), '\n'), 1) << result.output;
  EXPECT_NE(result.output.find("smsm: error: Cannot read model file"), std::string::npos) << result.output;

  result = itk::SMSMTest::RunCommand(smsm + " info", folder.Path());
  EXPECT_EQ(result.exitCode, 2) << result.output;
}
