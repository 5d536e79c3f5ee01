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

TEST(SMSMFuzzRegression, KnownCrashInputsAreRefusedAsCorrupt)
{
  const std::string                           dir = RegressionDirectory("model");
  const std::pair<const char *, const char *> expected[] = {
    { "crash-unknown-array-type.vtp", "unknown type 'Ynt32'" },
    { "timeout-huge-compressed-block.vtp", "binary header of an array declares more data" },
    { "crash-string-array-overrun.vtp", "the data of the string array 'SMSMGroupNames' cannot be decoded" },
    // VTK's appended data starts at the '8' before the '_': the string array SMSMGroupNames holds 154 strings.
    { "crash-appended-start-string-overrun.vtp", "its <AppendedData> section does not start with '_'" },
    // Group, RestLength and RestDirection twice in <CellData>: vtkXMLPolyDataReader::ReadArrayForCells got a
    // null array.
    { "crash-duplicate-cell-array-name.vtp", "two arrays in <CellData> are named 'Group'" },
    // The last line offset rewritten to 2.3e18: VTK allocated that many connectivity values.
    { "oom-cell-offsets-beyond-connectivity.vtp",
      "the offsets of <Lines> reach 2.30595574385082e+18, beyond its "
      "20 connectivity values" },
    // "<Arrayep ty=..." in <FieldData>: vtkXMLReader::ReadXMLInformation created a null array for it.
    { "crash-field-data-element-not-an-array.vtp", "the element <Arrayep> in <FieldData> is not an array" },
    // A polarity of 4294967297: converting it to int was undefined behaviour in our reader.
    { "ubsan-polarity-out-of-int-range.vtp", "mass 0 has the polarity 4294967297;" },
    // A compressed block of 4 GB declared: vtkXMLDataParser::ReadBlock allocated it.
    { "oom-compressed-block-size-beyond-file.vtp", "declares more compressed data than the file holds" },
  };
  for (const auto & entry : expected)
  {
    const std::string outcome = ParseOutcome(ReadText(dir + "/" + entry.first), entry.first);
    std::cout << entry.first << ": " << outcome << std::endl;
    EXPECT_NE(outcome.find("corrupt"), std::string::npos) << entry.first;
    EXPECT_NE(outcome.find(entry.second), std::string::npos) << entry.first << ": " << outcome;
  }
}

TEST(SMSMFuzzRegression, EveryEncodingOfVTKsWriterReads)
{
  // Testing/Fuzzing/Seeds/model: one small model written by smsmFuzzSeeds in every encoding VTK 9.1's XML
  // writer has (ASCII; inline base64; appended raw and base64; with and without zlib; 32- and 64-bit headers).
  const std::vector<std::string> files = FilesIn(FuzzingDirectory() + "/Seeds/model");
  ASSERT_GE(files.size(), 9u);
  const auto reference = itk::ReadStableMassSpringModel(FuzzingDirectory() + "/Seeds/model/model-binary-zlib.vtp");
  for (const std::string & file : files)
  {
    const std::string name = itksys::SystemTools::GetFilenameName(file);
    EXPECT_EQ(ParseOutcome(ReadText(file), name), "") << name;
    if (name == "model-empty-ascii.vtp")
    {
      continue;
    }
    const auto model = itk::ReadStableMassSpringModel(file);
    std::cout << name << ": " << model->GetNumberOfMasses() << " masses, " << model->GetNumberOfSprings()
              << " springs, " << model->GetNumberOfFaces() << " faces" << std::endl;
    EXPECT_EQ(model->GetNumberOfMasses(), reference->GetNumberOfMasses()) << name;
    EXPECT_EQ(model->GetNumberOfSprings(), reference->GetNumberOfSprings()) << name;
    EXPECT_EQ(model->GetNumberOfFaces(), reference->GetNumberOfFaces()) << name;
    EXPECT_EQ(model->GetNumberOfGroups(), reference->GetNumberOfGroups()) << name;
  }
}

TEST(SMSMFuzzRegression, DataIsLocatedAsVTKLocatesIt)
{
  // The appended regression input with its two mutations undone is the valid raw appended seed.
  std::string appended = ReadText(RegressionDirectory("model") + "/crash-appended-start-string-overrun.vtp");
  std::string restored = appended;
  ASSERT_TRUE(ReplaceOnce(restored, "encoding=\"raw\">8   _", "encoding=\"raw\">\n   _"));
  ASSERT_TRUE(ReplaceOnce(restored, "offset=\"1286\"", "offset=\"1689\""));
  EXPECT_EQ(ParseOutcome(restored, "restored"), "");
  // No '_' at all: VTK then reads from the first character.
  std::string bad = restored;
  ASSERT_TRUE(ReplaceOnce(bad, "encoding=\"raw\">\n   _", "encoding=\"raw\">\n   "));
  EXPECT_NE(ParseOutcome(bad, "no underscore").find("does not start with '_'"), std::string::npos);
  bad = restored;
  ASSERT_TRUE(ReplaceOnce(bad, "<AppendedData encoding", "<AppendedDataX encoding"));
  EXPECT_NE(ParseOutcome(bad, "other name").find("not <AppendedData>"), std::string::npos);

  const std::string good = WriteSmallModel();
  // An offset makes VTK read an array from appended data whatever its format says.
  bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "Name=\"SMSMGroupNames\"", "Name=\"SMSMGroupNames\" offset=\"0\""));
  std::string outcome = ParseOutcome(bad, "offset without appended data");
  std::cout << outcome << std::endl;
  EXPECT_NE(outcome.find("has an offset into appended data, but there is no <AppendedData>"), std::string::npos);
  // VTK's base64 reader takes groups of four characters as they are: no blanks inside the data.
  bad = good;
  const auto data = bad.find('>', bad.find("Name=\"SMSMGroupNames\"")) + 1;
  const auto first = bad.find_first_not_of(" \t\r\n", data);
  bad.insert(first + 2, " ");
  outcome = ParseOutcome(bad, "blank in base64");
  std::cout << outcome << std::endl;
  EXPECT_NE(outcome.find("does not start with a base64 header"), std::string::npos);
  // VTK finds inline data after the first '>' of the tag, even inside an attribute value.
  bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "Name=\"SMSMGroupNames\"", "Name=\"SMSM>GroupNames\""));
  EXPECT_NE(ParseOutcome(bad, "> in a value").find("holds '>'"), std::string::npos);
}

TEST(SMSMFuzzRegression, AmbiguousStructureIsRefused)
{
  const std::string good = WriteSmallModel();
  // A second array of one name in <PointData> (VTK reads it into a null array, as in <CellData>).
  std::string bad = good;
  const auto  start = bad.find("<DataArray type=\"Float64\" Name=\"Mass\"");
  ASSERT_NE(start, std::string::npos);
  const auto        end = bad.find("</DataArray>", start) + 12;
  const std::string element = bad.substr(start, end - start);
  bad.insert(end, element);
  std::string outcome = ParseOutcome(bad, "duplicate point array");
  std::cout << outcome << std::endl;
  EXPECT_NE(outcome.find("two arrays in <PointData> are named 'Mass'"), std::string::npos);
  // The same name in two containers is fine: a point array named like a cell array.
  bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "Name=\"Fixed\"", "Name=\"Group\""));
  EXPECT_EQ(ParseOutcome(bad, "shared name").find("two arrays"), std::string::npos);
  // Two pieces: VTK allocates the output from the first piece's arrays only.
  bad = good;
  const auto pieceStart = bad.find("<Piece");
  const auto pieceEnd = bad.find("</Piece>") + 8;
  bad.insert(pieceEnd, bad.substr(pieceStart, pieceEnd - pieceStart));
  EXPECT_NE(ParseOutcome(bad, "two pieces").find("2 <Piece> elements"), std::string::npos);
  // Counts VTK's operator>> would read differently ("1e3" is 1 for VTK).
  bad = good;
  ASSERT_TRUE(
    ReplaceOnce(bad, "Name=\"SMSMGroupNames\" NumberOfTuples=\"2\"", "Name=\"SMSMGroupNames\" NumberOfTuples=\"2e3\""));
  EXPECT_NE(ParseOutcome(bad, "exponent").find("not a whole number"), std::string::npos);
  bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "NumberOfPoints=\"5\"", "NumberOfPoints=\"5.5\""));
  EXPECT_NE(ParseOutcome(bad, "fraction").find("not a whole number"), std::string::npos);
  // A compressor VTK does not know: it would read the compressed data as plain data.
  bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "compressor=\"vtkZLibDataCompressor\"", "compressor=\"vtkLZ5DataCompressor\""));
  EXPECT_NE(ParseOutcome(bad, "compressor").find("names the compressor 'vtkLZ5DataCompressor'"), std::string::npos);
  // A document type declaration could define entities that expand attribute values.
  bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "<VTKFile", "<!DOCTYPE VTKFile [<!ENTITY t \"2\">]>\n<VTKFile"));
  EXPECT_NE(ParseOutcome(bad, "doctype").find("document type declaration"), std::string::npos);
  // Entity references in attribute values are decoded as expat decodes them.
  bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "format=\"binary\"", "format=\"&#98;inary\""));
  EXPECT_EQ(ParseOutcome(bad, "character reference"), "");
  // A comment is no element.
  bad = good;
  ASSERT_TRUE(ReplaceOnce(bad, "<PolyData>", "<PolyData><!-- <Piece> -->"));
  EXPECT_EQ(ParseOutcome(bad, "comment"), "");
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
