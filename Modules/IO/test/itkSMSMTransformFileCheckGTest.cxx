/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMTransformFileCheck.h"

#include "itkMacro.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace
{
const std::string Header = "#Insight Transform File V1.0\n#Transform 0\n";

std::string
ExpectRefused(const std::string & text)
{
  try
  {
    itk::SMSMCheckTextTransformFile(text, "test.tfm");
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return std::string();
}
} // namespace

TEST(SMSMTransformFileCheck, AcceptsValidFiles)
{
  EXPECT_NO_THROW(itk::SMSMCheckTextTransformFile(Header + "Transform: Euler3DTransform_double_3_3\n"
                                                           "Parameters: 0.1 -0.2 0.05 10 0 -4\n"
                                                           "FixedParameters: 12 8 30 0\n",
                                                  "euler.tfm"));
  EXPECT_NO_THROW(itk::SMSMCheckTextTransformFile(
    Header +
      "Transform: AffineTransform_double_3_3\nParameters: 1 0 0 0 1 0 0 0 1 1.5 -2 3e-1\nFixedParameters: 0 0 0\n",
    "affine.tfm"));
  EXPECT_NO_THROW(itk::SMSMCheckTextTransformFile(
    Header + "Transform: TranslationTransform_double_3_3\nParameters: 1 2 3\nFixedParameters:\n", "t.tfm"));
  // Not a text transform file (e.g. HDF5): left to ITK's readers.
  EXPECT_NO_THROW(itk::SMSMCheckTextTransformFile(std::string("\x89HDF\r\n", 6), "t.h5"));
}

TEST(SMSMTransformFileCheck, RefusesWhatCrashesITK)
{
  // The input the fuzzer found (Testing/Fuzzing/ITKDefects): a control character after "Parameters:" makes
  // ITK 5.2's reader call Euler3DTransform::SetParameters with an empty array.
  // The repository's root is the part of the test data folder before /Modules/ (that folder need not exist).
  const std::string  dataDir = SMSM_TEST_DATA_DIR;
  const std::string  root = dataDir.substr(0, dataDir.rfind("/Modules/"));
  std::ifstream      in(root + "/Testing/Fuzzing/ITKDefects/euler-unparsable-parameters.tfm", std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  ASSERT_FALSE(text.str().empty());
  EXPECT_NE(ExpectRefused(text.str()).find("control character"), std::string::npos);
}

TEST(SMSMTransformFileCheck, NamesTheProblem)
{
  EXPECT_NE(
    ExpectRefused(Header + "Transform: Euler3DTransform_double_3_3\nParameters: 0.1 -0.2\n").find("2 parameters"),
    std::string::npos);
  EXPECT_NE(ExpectRefused(Header + "Transform: NoSuchTransform_double_3_3\nParameters: 1\n").find("NoSuchTransform"),
            std::string::npos);
  EXPECT_NE(ExpectRefused(Header + "Transform: Euler3DTransform_double_3_3\nParameters: 0 0 0 nan 0 0\n").find("nan"),
            std::string::npos);
  EXPECT_NE(ExpectRefused(Header + "Transform: Euler3DTransform_double_3_3\nParameters: 0 0 0 1x 0 0\n").find("1x"),
            std::string::npos);
  EXPECT_NE(ExpectRefused(Header + "Parameters: 0 0 0\n").find("before any Transform"), std::string::npos);
}
