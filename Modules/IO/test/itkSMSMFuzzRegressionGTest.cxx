/*=========================================================================
 *
 *  StableMassSpringModels: regression inputs found by fuzzing (Testing/Fuzzing)
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Every file under Testing/Fuzzing/Regression/model once crashed, hung or exhausted memory in the model file
// reader. The contract: reading gives a valid model or an itk::ExceptionObject, nothing else. The tests below
// also refuse hand-made departures of a real model file from the subset the reader reads, so they stay
// meaningful if the fuzz inputs ever change.
#include "itkSMSMImageInputCheck.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"
#include "itkTransformFileReader.h"
#include "itksys/Directory.hxx"
#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace
{
using ModelType = itk::StableMassSpringModel;

std::string
FuzzingDirectory()
{
  // SMSM_TEST_DATA_DIR is Modules/IO/test/Input; the fuzzing inputs live in Testing/Fuzzing.
  std::string root = itksys::SystemTools::CollapseFullPath(std::string(SMSM_TEST_DATA_DIR) + "/../../../..");
  if (!itksys::SystemTools::FileIsDirectory(root + "/Testing/Fuzzing/Regression"))
  {
    root = itksys::SystemTools::CollapseFullPath(itksys::SystemTools::GetFilenamePath(__FILE__) + "/../../..");
  }
  return root + "/Testing/Fuzzing";
}

std::string
RegressionDirectory(const std::string & kind)
{
  return FuzzingDirectory() + "/Regression/" + kind;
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

TEST(SMSMFuzzRegression, KnownCrashInputsAreRefused)
{
  // Each of these once crashed, hung or exhausted memory in VTK 9.1's XML reader or in checks made before it; the
  // reader now parses the model-file subset itself, and each is refused for what makes it differ from it.
  const std::string                           dir = RegressionDirectory("model");
  const std::pair<const char *, const char *> expected[] = {
    { "crash-unknown-array-type.vtp", "the array 'SMSMGroupKinds' is not a <DataArray> of type Int32" },
    { "timeout-huge-compressed-block.vtp", "'SMSMFormatVersion' declares more data than a file of this size holds" },
    { "crash-string-array-overrun.vtp", "the element <AppendedData> in <VTKFile> is not part of a model file" },
    { "crash-appended-start-string-overrun.vtp",
      "the element <AppendedData> in <VTKFile> is not part of a model file" },
    { "crash-duplicate-cell-array-name.vtp", "two arrays in <CellData> are named 'Group'" },
    { "oom-cell-offsets-beyond-connectivity.vtp",
      "the element <AppendedData> in <VTKFile> is not part of a model file" },
    { "crash-field-data-element-not-an-array.vtp", "the element <Arrayep> in <FieldData> is not part of a model file" },
    { "ubsan-polarity-out-of-int-range.vtp", "the element <AppendedData> in <VTKFile> is not part of a model file" },
    { "oom-compressed-block-size-beyond-file.vtp",
      "the element <AppendedData> in <VTKFile> is not part of a model file" },
  };
  for (const auto & entry : expected)
  {
    const std::string outcome = ParseOutcome(ReadText(dir + "/" + entry.first), entry.first);
    std::cout << entry.first << ": " << outcome << std::endl;
    EXPECT_NE(outcome.find("Cannot read model file"), std::string::npos) << entry.first;
    EXPECT_NE(outcome.find(entry.second), std::string::npos) << entry.first << ": " << outcome;
  }
}

TEST(SMSMFuzzRegression, OnlyTheWritersEncodingReads)
{
  // Testing/Fuzzing/Seeds/model: a small model and an empty one written by the library, and the small model in
  // VTK 9.1's other encodings (ASCII; uncompressed inline base64; appended raw and base64; 64-bit headers).
  const std::vector<std::string> files = FilesIn(FuzzingDirectory() + "/Seeds/model");
  ASSERT_GE(files.size(), 9u);
  const auto reference = itk::ReadStableMassSpringModel(FuzzingDirectory() + "/Seeds/model/model-binary-zlib.vtp");
  EXPECT_EQ(reference->GetNumberOfMasses(), 5u);
  for (const std::string & file : files)
  {
    const std::string name = itksys::SystemTools::GetFilenameName(file);
    const std::string outcome = ParseOutcome(ReadText(file), name);
    std::cout << name << ": " << (outcome.empty() ? std::string("valid model") : outcome) << std::endl;
    if (name == "model-binary-zlib.vtp" || name == "model-empty.vtp" || name == "model-binary-zlib-uint64.vtp")
    {
      EXPECT_EQ(outcome, "") << name;
    }
    else
    {
      EXPECT_NE(outcome.find("model files are read only as smsm writes them"), std::string::npos) << name;
    }
  }
}

TEST(SMSMFuzzRegression, OutsideTheSubsetIsRefused)
{
  const std::string good = WriteSmallModel();
  ASSERT_EQ(ParseOutcome(good, "good"), "") << "a model file written by the library must read";
  const std::pair<std::pair<const char *, const char *>, const char *> edits[] = {
    // A second array of one name in <PointData>.
    { { "Name=\"Fixed\"", "Name=\"Mass\"" }, "two arrays in <PointData> are named 'Mass'" },
    { { "type=\"Int32\"", "type=\"Ynt32\"" }, "is not a <DataArray> of type Int32" },
    { { "type=\"Float64\" ", "" }, "is not a <DataArray> of type Float64" },
    { { "format=\"binary\"", "format=\"ascii\"" }, "not as format=\"binary\"" },
    { { "compressor=\"vtkZLibDataCompressor\"", "compressor=\"vtkLZ4DataCompressor\"" },
      "compressor=\"vtkZLibDataCompressor\"" },
    { { "<VTKFile", "<!DOCTYPE VTKFile [<!ENTITY t \"2\">]>\n<VTKFile" }, "document type declaration" },
    { { "<PolyData>", "<PolyData><!-- <Piece> -->" }, "a comment" },
    { { "format=\"binary\"", "format=\"&#98;inary\"" }, "'&'" },
    { { "Name=\"SMSMGroupNames\"", "Name=\"SMSMGroupNames\" Name=\"x\"" }, "given twice" },
    { { "NumberOfPoints=\"5\"", "NumberOfPoints=\"5.5\"" }, "not a whole number" },
    { { "NumberOfPoints=\"5\"", "NumberOfPoints=\"1000000000000\"" }, "not a whole number" },
    { { "NumberOfTuples=\"2\"", "NumberOfTuples=\"2e3\"" }, "not a whole number" },
    { { "NumberOfTuples=\"1\"", "NumberOfTuples=\"-4\"" }, "not a whole number" },
    { { "</PolyData>", "<AppendedData encoding=\"raw\">_</AppendedData></PolyData>" },
      "the element <AppendedData> in <PolyData> is not part of a model file" },
    // The version array's header rewritten to declare blocks of 2 GB.
    { { "AQAAAACAAAAEAAAADAAAAA==", "AQAAAP///3////9/DAAAAA==" }, "declares more data than a file of this size holds" },
  };
  for (const auto & edit : edits)
  {
    std::string bad = good;
    ASSERT_TRUE(ReplaceOnce(bad, edit.first.first, edit.first.second)) << edit.first.first;
    const std::string outcome = ParseOutcome(bad, edit.first.second);
    std::cout << outcome << std::endl;
    EXPECT_NE(outcome.find(edit.second), std::string::npos) << edit.first.second << ": " << outcome;
  }
  // Two pieces.
  std::string bad = good;
  const auto  pieceStart = bad.find("<Piece");
  const auto  pieceEnd = bad.find("</Piece>") + 8;
  bad.insert(pieceEnd, bad.substr(pieceStart, pieceEnd - pieceStart));
  EXPECT_NE(ParseOutcome(bad, "two pieces").find("more than one <Piece> in <PolyData>"), std::string::npos);
  // A blank inside base64 data.
  bad = good;
  const auto data = bad.find('>', bad.find("Name=\"SMSMGroupNames\"")) + 1;
  bad.insert(bad.find_first_not_of(" \t\r\n", data) + 2, " ");
  EXPECT_NE(ParseOutcome(bad, "blank in base64").find("base64"), std::string::npos);
  // Blanks and line breaks around elements and attributes are fine, as XML allows.
  bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "<PolyData>", "<PolyData   \n>"));
  EXPECT_EQ(ParseOutcome(bad, "blanks"), "");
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

TEST(SMSMFuzzRegression, EveryImageInputIsRefusedOrPassesTheChecks)
{
  // Inputs of smsmImageHeaderFuzzer (first byte: 0 header bytes, 1 .nii, 2 .nii.gz, 3 NRRD, 4 MetaImage) that
  // once broke a check: each is now refused with a message naming it, or passes.
  const std::vector<std::string> files = FilesIn(RegressionDirectory("image"));
  std::cout << files.size() << " image regression inputs" << std::endl;
  static const char * extensions[] = { "", ".nii", ".nii.gz", ".nrrd", ".mha" };
  for (const std::string & file : files)
  {
    const std::string input = ReadText(file);
    ASSERT_FALSE(input.empty()) << file;
    const unsigned int mode = static_cast<unsigned char>(input[0]) % 5;
    const std::string  name = ::testing::TempDir() + "/smsm-image-regression" + extensions[mode];
    try
    {
      if (mode == 0)
      {
        auto header = itk::SMSMParseNiftiHeader(input.data() + 1, input.size() - 1, name);
        itk::SMSMCheckNiftiHeader(header, name);
      }
      else
      {
        std::ofstream(name, std::ios::binary) << input.substr(1);
        mode <= 2 ? itk::SMSMCheckNiftiFile(name) : itk::SMSMCheckTextHeaderFile(name);
      }
    }
    catch (const itk::ExceptionObject & e)
    {
      std::cout << file << ": " << e.GetDescription() << std::endl;
      EXPECT_NE(std::string(e.GetDescription()).find(name), std::string::npos) << file;
    }
    std::remove(name.c_str());
  }
}
