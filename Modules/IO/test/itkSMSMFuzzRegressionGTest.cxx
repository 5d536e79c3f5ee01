/*=========================================================================
 *
 *  StableMassSpringModels: regression inputs found by fuzzing (Testing/Fuzzing)
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Every file under Testing/Fuzzing/Regression/model once crashed, hung or exhausted memory in the model file
// reader. The contract: reading gives a valid model or an itk::ExceptionObject, nothing else. The tests below
// also check the two defences added for them on hand-made corruptions of a real model file, so they stay
// meaningful if the fuzz inputs ever change.
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"
#include "itkTransformFileReader.h"
#include "itksys/Directory.hxx"
#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

#include <algorithm>
#include <exception>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace
{
using ModelType = itk::StableMassSpringModel;

std::string
RegressionDirectory(const std::string & kind)
{
  // SMSM_TEST_DATA_DIR is Modules/IO/test/Input; the regression inputs live in Testing/Fuzzing/Regression.
  std::string root = itksys::SystemTools::CollapseFullPath(std::string(SMSM_TEST_DATA_DIR) + "/../../../..");
  if (!itksys::SystemTools::FileIsDirectory(root + "/Testing/Fuzzing/Regression"))
  {
    root = itksys::SystemTools::CollapseFullPath(itksys::SystemTools::GetFilenamePath(__FILE__) + "/../../..");
  }
  return root + "/Testing/Fuzzing/Regression/" + kind;
}

std::vector<std::string>
FilesIn(const std::string & directory)
{
  std::vector<std::string> files;
  itksys::Directory        dir;
  if (dir.Load(directory))
  {
    for (unsigned long i = 0; i < dir.GetNumberOfFiles(); ++i)
    {
      const std::string name = dir.GetFile(i);
      if (name != "." && name != ".." && name != "README.md")
      {
        files.push_back(directory + "/" + name);
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string
ReadText(const std::string & path)
{
  std::ifstream      in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/** "valid model or itk::ExceptionObject": returns the exception text, or "" for a valid model. */
std::string
ParseOutcome(const std::string & contents, const std::string & name)
{
  ModelType::Pointer model;
  try
  {
    model = itk::ParseStableMassSpringModel(contents, name);
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  EXPECT_TRUE(model.IsNotNull());
  EXPECT_NO_THROW(model->Validate()) << name << " was accepted but the model is invalid";
  return "";
}

/** A real model file written by the library: a tetrahedral surface group and a volumetric centre mass. */
std::string
WriteSmallModel()
{
  auto                   model = ModelType::New();
  ModelType::SensorGroup surface;
  surface.name = "surface";
  surface.kind = ModelType::GroupKind::Surface;
  const auto             s = model->AddGroup(surface);
  ModelType::SensorGroup volume;
  volume.name = "volume";
  const auto   v = model->AddGroup(volume);
  const double corners[4][3] = { { 0, 0, 0 }, { 10, 0, 0 }, { 0, 10, 0 }, { 0, 0, 10 } };
  for (const auto & c : corners)
  {
    ModelType::Mass m;
    for (unsigned int d = 0; d < 3; ++d)
    {
      m.position[d] = c[d];
    }
    m.group = s;
    m.sensorKind = ModelType::SensorKind::Contour;
    model->AddMass(m);
  }
  ModelType::Mass centre;
  centre.position.Fill(2.5);
  centre.group = v;
  const auto c = model->AddMass(centre);
  model->AddFace(0, 2, 1);
  model->AddFace(0, 1, 3);
  model->AddFace(0, 3, 2);
  model->AddFace(1, 2, 3);
  for (unsigned int i = 0; i < 4; ++i)
  {
    model->AddSpring(c, i);
    for (unsigned int j = i + 1; j < 4; ++j)
    {
      model->AddSpring(i, j);
    }
  }
  const std::string path = itksys::SystemTools::GetCurrentWorkingDirectory() + "/smsm-fuzz-regression-" +
                           std::to_string(static_cast<long>(::getpid())) + ".vtp";
  itk::WriteStableMassSpringModel(model, path);
  const std::string text = ReadText(path);
  itksys::SystemTools::RemoveFile(path);
  return text;
}

bool
ReplaceOnce(std::string & text, const std::string & from, const std::string & to)
{
  const auto pos = text.find(from);
  if (pos == std::string::npos)
  {
    return false;
  }
  text.replace(pos, from.size(), to);
  return true;
}
} // namespace

TEST(SMSMFuzzRegression, EveryModelInputGivesAValidModelOrAnException)
{
  const std::vector<std::string> files = FilesIn(RegressionDirectory("model"));
  std::cout << files.size() << " model regression inputs in " << RegressionDirectory("model") << std::endl;
  ASSERT_GE(files.size(), 2u) << "the regression inputs were not found";
  for (const std::string & file : files)
  {
    const std::string outcome = ParseOutcome(ReadText(file), file);
    std::cout << itksys::SystemTools::GetFilenameName(file) << ": "
              << (outcome.empty() ? std::string("valid model") : outcome) << std::endl;
    // Through the file API as well.
    try
    {
      auto model = itk::ReadStableMassSpringModel(file);
      EXPECT_NO_THROW(model->Validate());
    }
    catch (const itk::ExceptionObject &)
    {}
  }
}

TEST(SMSMFuzzRegression, KnownCrashInputsAreRefusedAsCorrupt)
{
  const std::string dir = RegressionDirectory("model");
  for (const char * name :
       { "crash-unknown-array-type.vtp", "timeout-huge-compressed-block.vtp", "crash-string-array-overrun.vtp" })
  {
    const std::string outcome = ParseOutcome(ReadText(dir + "/" + name), name);
    std::cout << name << ": " << outcome << std::endl;
    EXPECT_NE(outcome.find("corrupt"), std::string::npos) << name;
  }
}

TEST(SMSMFuzzRegression, UnknownArrayTypeIsRefusedBeforeVTKReadsIt)
{
  const std::string good = WriteSmallModel();
  EXPECT_EQ(ParseOutcome(good, "good"), "") << "a model file written by the library must read";
  std::string bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "type=\"Int32\"", "type=\"Ynt32\""));
  const std::string outcome = ParseOutcome(bad, "bad type");
  std::cout << outcome << std::endl;
  EXPECT_NE(outcome.find("unknown type 'Ynt32'"), std::string::npos);
  bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "type=\"Float64\"", ""));
  EXPECT_NE(ParseOutcome(bad, "no type").find("no type"), std::string::npos);
}

TEST(SMSMFuzzRegression, DeclaredSizesBeyondTheFileAreRefused)
{
  const std::string good = WriteSmallModel();
  // A huge point count.
  std::string bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "NumberOfPoints=\"5\"", "NumberOfPoints=\"1000000000000\""));
  std::string outcome = ParseOutcome(bad, "huge count");
  std::cout << outcome << std::endl;
  EXPECT_NE(outcome.find("NumberOfPoints"), std::string::npos);
  // A compressed block header declaring 2 GB blocks (the version array: 1 block of 32768 bytes, 4 in the last,
  // 12 compressed, rewritten as 0x7fffffff and 0x7fffffff).
  bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "AQAAAACAAAAEAAAADAAAAA==", "AQAAAP///3////9/DAAAAA=="));
  outcome = ParseOutcome(bad, "huge block");
  std::cout << outcome << std::endl;
  EXPECT_NE(outcome.find("binary header"), std::string::npos);
  // A negative tuple count.
  bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "NumberOfTuples=\"1\"", "NumberOfTuples=\"-4\""));
  EXPECT_NE(ParseOutcome(bad, "negative").find("NumberOfTuples"), std::string::npos);
}

TEST(SMSMFuzzRegression, TransformInputsReadOrThrow)
{
  const std::vector<std::string> files = FilesIn(RegressionDirectory("transform"));
  std::cout << files.size() << " transform regression inputs" << std::endl;
  for (const std::string & file : files)
  {
    auto reader = itk::TransformFileReaderTemplate<double>::New();
    reader->SetFileName(file);
    try
    {
      reader->Update();
      std::cout << itksys::SystemTools::GetFilenameName(file) << ": " << reader->GetTransformList()->size()
                << " transforms" << std::endl;
    }
    catch (const itk::ExceptionObject & e)
    {
      std::cout << itksys::SystemTools::GetFilenameName(file) << ": " << e.GetDescription() << std::endl;
    }
    catch (const std::exception & e)
    {
      // ITK 5.2's text transform reader throws std::out_of_range for some malformed lines.
      std::cout << itksys::SystemTools::GetFilenameName(file) << ": std::exception: " << e.what() << std::endl;
    }
  }
}
