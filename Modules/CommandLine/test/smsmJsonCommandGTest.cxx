/*=========================================================================
 *
 *  StableMassSpringModels: tests of --json, a global option of every command
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMTestUtilities.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

namespace
{
const std::string Smsm = SMSM_EXECUTABLE;

/** Standard output of `smsm ARGS` (standard error dropped) and its exit code. */
itk::SMSMTest::CommandResult
Stdout(const std::string & arguments, const itk::SMSMTest::TemporaryFolder & folder)
{
  return itk::SMSMTest::RunCommand("( cd '" + folder.Path() + "' && '" + Smsm + "' " + arguments + " 2>/dev/null )",
                                   folder.Path());
}

/** The number after `"key": ` in a JSON text (NaN when absent). */
double
JsonValue(const std::string & json, const std::string & key)
{
  const std::size_t at = json.find("\"" + key + "\": ");
  return at == std::string::npos ? std::nan("") : std::strtod(json.c_str() + at + key.size() + 4, nullptr);
}

/** One JSON object: starts with '{', ends with "}\n". */
void
ExpectOneObject(const itk::SMSMTest::CommandResult & result)
{
  EXPECT_EQ(result.exitCode, 0) << result.output;
  ASSERT_FALSE(result.output.empty());
  EXPECT_EQ(result.output.front(), '{') << result.output;
  EXPECT_EQ(result.output.substr(result.output.size() - 2), "}\n") << result.output;
}
} // namespace

TEST(SmsmJson, WorksBeforeAndAfterEveryCommand)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-json");
  const auto                     phantom = Stdout("--json phantom lv -o sample --size 32 --spacing 3", folder);
  ExpectOneObject(phantom);
  EXPECT_NE(phantom.output.find("\"folder\": \"sample\""), std::string::npos) << phantom.output;
  EXPECT_NE(phantom.output.find("\"size\": [32, 32, 32]"), std::string::npos) << phantom.output;
  EXPECT_GT(JsonValue(phantom.output, "object_volume_mm3"), 0.0) << phantom.output;

  const auto generate =
    Stdout("--json generate sample/segmentation.nii.gz --image sample/image.nii.gz -o m.vtp", folder);
  ExpectOneObject(generate);
  // The total includes the read of the inputs.
  const double read = JsonValue(generate.output, "read");
  const double total = JsonValue(generate.output, "total");
  EXPECT_GT(read, 0.0) << generate.output;
  EXPECT_GE(total, read + JsonValue(generate.output, "region marking")) << generate.output;

  const auto before = Stdout("--json info m.vtp", folder);
  const auto after = Stdout("info m.vtp --json", folder);
  ExpectOneObject(before);
  EXPECT_EQ(before.output, after.output);
  EXPECT_EQ(Stdout("--quiet --json info m.vtp", folder).output, before.output);

  const auto slices =
    Stdout("--json render-slices sample/image.nii.gz -o s.png --reference sample/segmentation.nii.gz", folder);
  ExpectOneObject(slices);
  EXPECT_NE(slices.output.find("\"picture\": \"s.png\""), std::string::npos) << slices.output;
  EXPECT_NE(slices.output.find("\"segmentation\": null"), std::string::npos) << slices.output;
  EXPECT_NE(slices.output.find("\"reference\": \"sample/segmentation.nii.gz\""), std::string::npos) << slices.output;
  if (itk::SMSMTest::ProgramInPath("xvfb-run") || std::getenv("DISPLAY") != nullptr)
  {
    const auto render = Stdout("render m.vtp -o m.png --width 64 --height 64 --json", folder);
    ExpectOneObject(render);
    EXPECT_NE(render.output.find("\"model\": \"m.vtp\""), std::string::npos) << render.output;
    EXPECT_NE(render.output.find("\"width\": 64"), std::string::npos) << render.output;
  }
}

TEST(SmsmJson, SegmentGivesWarningsAsAListNullForAbsentOutputsAndTheTextsMutualInformation)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-json-segment");
  ASSERT_EQ(Stdout("--quiet phantom lv -o sample --size 32 --spacing 3", folder).exitCode, 0);
  ASSERT_EQ(Stdout("--quiet generate sample/segmentation.nii.gz --image sample/image.nii.gz -o m.vtp", folder).exitCode,
            0);
  // 5 iterations cannot converge: one warning.
  const auto json = Stdout("--json segment m.vtp sample/image.nii.gz -o r.nii.gz --iterations 5", folder);
  ExpectOneObject(json);
  EXPECT_NE(json.output.find("\"warnings\": [\"The adaptation did not converge"), std::string::npos) << json.output;
  EXPECT_NE(json.output.find("\"output_model\": null"), std::string::npos) << json.output;
  EXPECT_NE(json.output.find("\"output_transform\": null"), std::string::npos) << json.output;
  EXPECT_EQ(json.output.find("\"metric\""), std::string::npos) << json.output;
  const double mutualInformation = JsonValue(json.output, "mutual_information");
  EXPECT_GT(mutualInformation, 0.0) << json.output;

  const auto        text = Stdout("segment m.vtp sample/image.nii.gz -o r2.nii.gz --iterations 5", folder);
  const std::size_t at = text.output.find("mutual information ");
  ASSERT_NE(at, std::string::npos) << text.output;
  EXPECT_NEAR(std::strtod(text.output.c_str() + at + 19, nullptr), mutualInformation, 0.0006) << text.output;

  const auto given = Stdout("--json segment m.vtp sample/image.nii.gz -o r3.nii.gz --iterations 200 "
                            "--output-model d.vtp --output-transform t.tfm",
                            folder);
  ExpectOneObject(given);
  EXPECT_NE(given.output.find("\"output_model\": \"d.vtp\""), std::string::npos) << given.output;
  EXPECT_NE(given.output.find("\"output_transform\": \"t.tfm\""), std::string::npos) << given.output;
  EXPECT_NE(given.output.find("\"warnings\": []"), std::string::npos) << given.output;
}
