/*=========================================================================
 *
 *  StableMassSpringModels: tests of the options made from the settings tables
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMTestUtilities.h"

#include <gtest/gtest.h>

#include <string>

namespace
{
const std::string Smsm = SMSM_EXECUTABLE;

/** Documentation/Parameters.md of the source tree (SMSM_TEST_DATA_DIR is Modules/CommandLine/test/Input). */
std::string
ParametersFile()
{
  const std::string input = SMSM_TEST_DATA_DIR;
  return input.substr(0, input.rfind("/Modules/")) + "/Documentation/Parameters.md";
}
} // namespace

// Documentation/Parameters.md holds the tables that `smsm parameters --markdown` makes from the library's settings;
// a setting changed in the library without the file being made again fails here. To make it again, replace the
// block between its two comments by the command's output.
TEST(SmsmParameters, DocumentationHoldsTheTablesOfTheSettings)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-parameters");
  const auto                     result = itk::SMSMTest::RunCommand(Smsm + " parameters --markdown", folder.Path());
  ASSERT_EQ(result.exitCode, 0) << result.output;
  const std::string generated = result.output;
  ASSERT_NE(generated.find("| `sensor_spacing` | `--sensor-spacing` | mm |"), std::string::npos) << generated;
  ASSERT_NE(generated.find("| `convergence_tolerance` | `--convergence-tolerance` | mm | 0.005 |"), std::string::npos)
    << generated;
  const std::string documentation = itk::SMSMTest::ReadTextFile(ParametersFile());
  ASSERT_FALSE(documentation.empty()) << ParametersFile();
  const std::string first = generated.substr(0, generated.find('\n') + 1);
  const std::size_t begin = documentation.find(first);
  ASSERT_NE(begin, std::string::npos) << "Parameters.md lacks the block of `smsm parameters --markdown`";
  EXPECT_EQ(documentation.substr(begin, generated.size()), generated)
    << "Documentation/Parameters.md is stale: replace its block by the output of `smsm parameters --markdown`";
}

// Every setting is an option of its command, with the table's help; the hidden command is not listed.
TEST(SmsmParameters, EverySettingIsAnOptionWithItsHelp)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-parameters");
  auto                           help = itk::SMSMTest::RunCommand(Smsm + " generate --help", folder.Path());
  ASSERT_EQ(help.exitCode, 0) << help.output;
  for (const char * option : { "--no-placement-image", "--surface-faces", "--sensor-spacing", "--preset" })
  {
    EXPECT_NE(help.output.find(option), std::string::npos) << option << "\n" << help.output;
  }
  EXPECT_NE(help.output.find("default 1.8"), std::string::npos) << help.output;
  help = itk::SMSMTest::RunCommand(Smsm + " segment --help", folder.Path());
  for (const char * option : { "--convergence-tolerance", "--size-invariant", "--placement-affine", "--frame" })
  {
    EXPECT_NE(help.output.find(option), std::string::npos) << option << "\n" << help.output;
  }
  const auto top = itk::SMSMTest::RunCommand(Smsm + " --help", folder.Path());
  EXPECT_EQ(top.output.find("\n  parameters "), std::string::npos) << top.output;
  const auto unknown = itk::SMSMTest::RunCommand(Smsm + " frobnicate", folder.Path());
  EXPECT_EQ(unknown.exitCode, 2);
  EXPECT_EQ(unknown.output.find(" parameters"), std::string::npos) << unknown.output;
}
