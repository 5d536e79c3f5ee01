/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMTestModels.h"
#include "itkSMSMTestUtilities.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include "itksys/Directory.hxx"

#include "gtest/gtest.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <limits>
#include <regex>

namespace
{
using ModelType = itk::StableMassSpringModel;
using itk::SMSMTest::ReadTextFile;

void
WriteTextFile(const std::string & file, const std::string & text)
{
  std::ofstream out(file, std::ios::binary);
  out << text;
}

bool
SameBits(double a, double b)
{
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

/** Expects reading `file` to throw with a message containing `part`. */
void
ExpectReadError(const std::string & file, const std::string & part)
{
  try
  {
    itk::ReadStableMassSpringModel(file);
    ADD_FAILURE() << "reading '" << file << "' did not throw (expected: " << part << ")";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string what = e.GetDescription();
    std::cout << what << std::endl;
    EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' missing in: " << what;
  }
}

void
AssertSameSize(const ModelType & a, const ModelType & b)
{
  ASSERT_EQ(a.GetNumberOfMasses(), b.GetNumberOfMasses());
  ASSERT_EQ(a.GetNumberOfSprings(), b.GetNumberOfSprings());
  ASSERT_EQ(a.GetNumberOfFaces(), b.GetNumberOfFaces());
  ASSERT_EQ(a.GetNumberOfGroups(), b.GetNumberOfGroups());
}

/** A model with awkward doubles in every attribute. */
ModelType::Pointer
AwkwardModel()
{
  auto   model = itk::SMSMTest::MakeOctahedronModel(10.0 / 3.0, itk::SMSMTest::Point3(1.0 / 7.0, -2e-7, 1e5 + 0.1));
  auto & masses = model->GetMasses();
  for (std::size_t i = 0; i < masses.size(); ++i)
  {
    masses[i].position[0] += std::sqrt(2.0) * 1e-9 * i;
    masses[i].targetIntensity = -1.0 / (3.0 + i);
    masses[i].intensityTolerance = 0.1 + 1.0 / (7.0 + i);
    masses[i].mass = 1.0 + 1.0 / (11.0 + i);
  }
  masses[1].polarity = -1;
  masses[2].fixed = true;
  model->Anchor();
  for (std::size_t s = 0; s < model->GetNumberOfSprings(); ++s)
  {
    model->GetSprings()[s].stiffness = 0.5 + 1.0 / (3.0 + s);
  }
  return model;
}
} // namespace

TEST(StableMassSpringModelFileIO, RoundTripIsExact)
{
  itk::SMSMTest::TemporaryFolder folder;
  const auto                     model = AwkwardModel();
  ASSERT_NO_THROW(model->Validate());
  const std::string file = folder.File("model.vtp");
  itk::WriteStableMassSpringModel(model, file);
  const auto read = itk::ReadStableMassSpringModel(file);
  ASSERT_NO_FATAL_FAILURE(AssertSameSize(*model, *read));
  std::size_t doubles = 0;
  for (ModelType::MassIndexType i = 0; i < model->GetNumberOfMasses(); ++i)
  {
    const ModelType::Mass & a = model->GetMass(i);
    const ModelType::Mass & b = read->GetMass(i);
    for (unsigned int d = 0; d < 3; ++d)
    {
      EXPECT_TRUE(SameBits(a.position[d], b.position[d])) << "mass " << i;
      EXPECT_TRUE(SameBits(a.normal[d], b.normal[d])) << "mass " << i;
      doubles += 2;
    }
    EXPECT_TRUE(SameBits(a.mass, b.mass)) << "mass " << i;
    EXPECT_TRUE(SameBits(a.targetIntensity, b.targetIntensity)) << "mass " << i;
    EXPECT_TRUE(SameBits(a.intensityTolerance, b.intensityTolerance)) << "mass " << i;
    doubles += 3;
    EXPECT_EQ(a.fixed, b.fixed);
    EXPECT_EQ(a.group, b.group);
    EXPECT_EQ(a.sensorKind, b.sensorKind);
    EXPECT_EQ(a.polarity, b.polarity);
  }
  for (std::size_t s = 0; s < model->GetNumberOfSprings(); ++s)
  {
    const ModelType::Spring & a = model->GetSpring(s);
    const ModelType::Spring & b = read->GetSpring(s);
    EXPECT_EQ(a.first, b.first);
    EXPECT_EQ(a.second, b.second);
    EXPECT_TRUE(SameBits(a.restLength, b.restLength)) << "spring " << s;
    EXPECT_TRUE(SameBits(a.stiffness, b.stiffness)) << "spring " << s;
    for (unsigned int d = 0; d < 3; ++d)
    {
      EXPECT_TRUE(SameBits(a.restDirection[d], b.restDirection[d])) << "spring " << s;
    }
    doubles += 5;
  }
  for (std::size_t f = 0; f < model->GetNumberOfFaces(); ++f)
  {
    EXPECT_EQ(model->GetFace(f).a, read->GetFace(f).a);
    EXPECT_EQ(model->GetFace(f).b, read->GetFace(f).b);
    EXPECT_EQ(model->GetFace(f).c, read->GetFace(f).c);
  }
  for (ModelType::GroupIndexType g = 0; g < model->GetNumberOfGroups(); ++g)
  {
    EXPECT_EQ(model->GetGroup(g).name, read->GetGroup(g).name);
    EXPECT_EQ(model->GetGroup(g).kind, read->GetGroup(g).kind);
    EXPECT_EQ(model->GetGroup(g).sourceLabel, read->GetGroup(g).sourceLabel);
    EXPECT_EQ(model->GetGroup(g).parameters, read->GetGroup(g).parameters);
  }
  EXPECT_EQ(read->GetGroup(1).parameters.at("note"), "with spaces, = signs and \"quotes\"");
  EXPECT_EQ(read->GetTorsionFrame(), ModelType::TorsionFrame::Mass);
  EXPECT_EQ(read->GetGenerationParameters(), model->GetGenerationParameters());
  std::cout << doubles << " doubles compared bit for bit" << std::endl;

  // The reader filter gives the same.
  auto reader = itk::StableMassSpringModelFileReader::New();
  reader->SetFileName(file);
  reader->Update();
  EXPECT_EQ(reader->GetOutput()->GetNumberOfSprings(), model->GetNumberOfSprings());
  EXPECT_TRUE(SameBits(reader->GetOutput()->GetMass(3).position[2], model->GetMass(3).position[2]));
}

TEST(StableMassSpringModelFileIO, LargeModelRoundTripsThroughSeveralCompressionBlocks)
{
  // 1000 octahedra: 6000 masses, so each array of doubles spans several 32 KB zlib blocks.
  itk::SMSMTest::TemporaryFolder folder;
  auto                           model = ModelType::New();
  for (unsigned int k = 0; k < 1000; ++k)
  {
    itk::SMSMTest::AddOctahedron(
      *model,
      itk::SMSMTest::Point3(30.0 * (k % 10), 30.0 * (k / 10 % 10), 30.0 * (k / 100) + 1.0 / 3.0),
      10.0,
      "surface" + std::to_string(k));
  }
  model->Anchor();
  ASSERT_NO_THROW(model->Validate());
  const std::string file = folder.File("large.vtp");
  itk::WriteStableMassSpringModel(model, file);
  const auto read = itk::ReadStableMassSpringModel(file);
  ASSERT_NO_FATAL_FAILURE(AssertSameSize(*model, *read));
  for (ModelType::MassIndexType i = 0; i < model->GetNumberOfMasses(); ++i)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      ASSERT_TRUE(SameBits(model->GetMass(i).position[d], read->GetMass(i).position[d])) << "mass " << i;
    }
    ASSERT_EQ(model->GetMass(i).group, read->GetMass(i).group);
  }
  EXPECT_EQ(read->GetGroup(999).name, "surface999");
  EXPECT_EQ(read->GetSpring(11999).second, model->GetSpring(11999).second);
}

TEST(StableMassSpringModelFileIO, CorruptFilesThrowMeaningfulErrors)
{
  itk::SMSMTest::TemporaryFolder folder;
  const std::string              file = folder.File("model.vtp");
  itk::WriteStableMassSpringModel(AwkwardModel(), file);
  const std::string text = ReadTextFile(file);
  ASSERT_GT(text.size(), 1000u);

  ExpectReadError(folder.File("missing.vtp"), "no such file");
  WriteTextFile(folder.File("empty.vtp"), "");
  ExpectReadError(folder.File("empty.vtp"), "empty");
  WriteTextFile(folder.File("truncated.vtp"), text.substr(0, text.size() / 2));
  ExpectReadError(folder.File("truncated.vtp"), "truncated");
  WriteTextFile(folder.File("text.vtp"), "hello, this is not a model\n");
  ExpectReadError(folder.File("text.vtp"), "not a VTK XML file");

  // Corrupted bytes in the middle (the file keeps its length and its closing tag).
  for (const double where : { 0.3, 0.5, 0.7 })
  {
    std::string       corrupt = text;
    const std::size_t middle = static_cast<std::size_t>(where * corrupt.size());
    for (std::size_t i = middle; i < middle + 40 && i < corrupt.size(); ++i)
    {
      corrupt[i] = static_cast<char>('#' + (i % 7));
    }
    const std::string name = folder.File("corrupt-" + std::to_string(static_cast<int>(where * 10)) + ".vtp");
    WriteTextFile(name, corrupt);
    ExpectReadError(name, "Cannot read model file");
  }
  // Corrupted binary data: valid base64 letters inside the encoded arrays (the XML stays well formed).
  std::string      corrupt = text;
  std::size_t      changed = 0;
  const std::regex binaryArray("format=\"binary\"[^>]*>\\s*");
  auto             begin = std::sregex_iterator(text.begin(), text.end(), binaryArray);
  for (auto it = begin; it != std::sregex_iterator(); ++it)
  {
    const std::size_t start = static_cast<std::size_t>(it->position() + it->length()) + 40;
    for (std::size_t i = start; i < start + 12 && i < corrupt.size() && corrupt[i] != '<'; ++i)
    {
      corrupt[i] = corrupt[i] == 'Q' ? 'R' : 'Q';
      ++changed;
    }
  }
  ASSERT_GT(changed, 0u);
  WriteTextFile(folder.File("corrupt-data.vtp"), corrupt);
  ExpectReadError(folder.File("corrupt-data.vtp"), "Cannot read model file");
}

TEST(StableMassSpringModelFileIO, ForeignPolyDataIsRecognised)
{
  itk::SMSMTest::TemporaryFolder folder;
  // A plain surface (a tetrahedron) as any VTK program writes it, without the model's arrays.
  const std::string foreign = R"(<?xml version="1.0"?>
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <PolyData>
    <Piece NumberOfPoints="4" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="4">
      <PointData Normals="Normals">
        <DataArray type="Float32" Name="Normals" NumberOfComponents="3" format="ascii">
          0 0 -1 1 0 0 0 1 0 0 0 1
        </DataArray>
      </PointData>
      <Points>
        <DataArray type="Float32" Name="Points" NumberOfComponents="3" format="ascii">
          0 0 0 1 0 0 0 1 0 0 0 1
        </DataArray>
      </Points>
      <Polys>
        <DataArray type="Int64" Name="connectivity" format="ascii">
          0 2 1 0 1 3 0 3 2 1 2 3
        </DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">
          3 6 9 12
        </DataArray>
      </Polys>
    </Piece>
  </PolyData>
</VTKFile>
)";
  WriteTextFile(folder.File("sphere.vtp"), foreign);
  ExpectReadError(folder.File("sphere.vtp"), "not a Stable Mass-Spring Model");
  // An image file in VTK XML is not PolyData.
  WriteTextFile(folder.File("image.vti"),
                "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\">\n</VTKFile>\n");
  ExpectReadError(folder.File("image.vti"), "not PolyData");
}

TEST(StableMassSpringModelFileIO, NewerFormatVersionIsRefused)
{
  itk::SMSMTest::TemporaryFolder folder;
  const std::string              file = folder.File("model.vtp");
  itk::WriteStableMassSpringModel(AwkwardModel(), file);
  const std::string text = ReadTextFile(file);
  // Replace the version array by one holding another version: base64 of the compression header (1 block of
  // 32768 bytes, 4 in the last, 12 compressed) and of the zlib-compressed Int32.
  const std::regex versionArray("<DataArray[^>]*Name=\"SMSMFormatVersion\"[^>]*>[^<]*</DataArray>");
  ASSERT_TRUE(std::regex_search(text, versionArray)) << "no SMSMFormatVersion array in the file";
  const std::map<int, std::string> encoded = { { 0, "eJxjYGBgAAAABAAB" }, { 1, "eJxjZGBgAAAACAAC" },
                                               { 2, "eJxjYmBgAAAADAAD" }, { 3, "eJxjZmBgAAAAEAAE" },
                                               { 4, "eJxjYWBgAAAAFAAF" }, { 5, "eJxjZWBgAAAAGAAG" },
                                               { 6, "eJxjY2BgAAAAHAAH" } };
  ASSERT_EQ(itk::StableMassSpringModelFileReader::FormatVersion, 5);
  for (const int version : { 1, 2, 3, 4, 5, 6, 0 })
  {
    const std::string edited =
      std::regex_replace(text,
                         versionArray,
                         "<DataArray type=\"Int32\" Name=\"SMSMFormatVersion\" NumberOfTuples=\"1\" format=\"binary\">"
                         "AQAAAACAAAAEAAAADAAAAA==" +
                           encoded.at(version) + "</DataArray>");
    const std::string name = folder.File("version" + std::to_string(version) + ".vtp");
    WriteTextFile(name, edited);
    if (version >= 1 && version <= 5)
    {
      // The edit itself is sound: versions 1 (no profiles) to 5 read.
      EXPECT_NO_THROW(itk::ReadStableMassSpringModel(name));
    }
    else
    {
      ExpectReadError(name, "format version is " + std::to_string(version));
    }
  }
}

namespace
{
ModelType::PlacementImage
SmallPlacementImage()
{
  ModelType::PlacementImage placement;
  placement.size = { { 5, 4, 3 } };
  placement.origin[0] = -3.5;
  placement.origin[1] = 2.25;
  placement.origin[2] = 10.0;
  placement.spacing.Fill(2.5);
  placement.direction.SetIdentity();
  for (std::size_t i = 0; i < placement.GetNumberOfVoxels(); ++i)
  {
    placement.intensities.push_back(static_cast<float>(100.0 + 37.5 * std::sin(0.7 * i)));
    placement.mask.push_back(i % 3 == 0 ? 1 : 0);
  }
  return placement;
}
} // namespace

TEST(StableMassSpringModelFileIO, PlacementImageRoundTrips)
{
  itk::SMSMTest::TemporaryFolder  folder;
  const std::string               file = folder.File("placed.vtp");
  auto                            model = AwkwardModel();
  const ModelType::PlacementImage placement = SmallPlacementImage();
  model->SetPlacementImage(placement);
  itk::WriteStableMassSpringModel(model, file);
  const auto read = itk::ReadStableMassSpringModel(file);
  ASSERT_TRUE(read->HasPlacementImage());
  const ModelType::PlacementImage & back = read->GetPlacementImage();
  EXPECT_EQ(back.size, placement.size);
  EXPECT_EQ(back.mask, placement.mask);
  EXPECT_FALSE(back.fromMask);
  for (unsigned int d = 0; d < 3; ++d)
  {
    EXPECT_EQ(back.origin[d], placement.origin[d]);
    EXPECT_EQ(back.spacing[d], placement.spacing[d]);
  }
  // 16-bit levels over the intensity range: within half a level (75 / 65535 / 2).
  for (std::size_t i = 0; i < placement.intensities.size(); ++i)
  {
    EXPECT_NEAR(back.intensities[i], placement.intensities[i], 1e-3);
  }
  // Without it, the file has none.
  model->RemovePlacementImage();
  itk::WriteStableMassSpringModel(model, file);
  EXPECT_FALSE(itk::ReadStableMassSpringModel(file)->HasPlacementImage());
}

// A model in memory places itself as its file does: the placement images it holds are the file's, to the bit.
TEST(StableMassSpringModelFileIO, PlacementImagesInMemoryAreTheFilesOwn)
{
  itk::SMSMTest::TemporaryFolder folder;
  auto                           model = AwkwardModel();
  ModelType::PlacementImage      placement = SmallPlacementImage();
  // Intensities that fall between the file's 16-bit levels, and a range far from zero.
  for (std::size_t i = 0; i < placement.intensities.size(); ++i)
  {
    placement.intensities[i] = static_cast<float>(-2500.0 + 1234.567 * std::cos(1.3 * i) + 1e-3 * i);
  }
  model->SetPlacementImage(placement);
  model->SetPlacementContext(placement);
  const std::string file = folder.File("exact.vtp");
  itk::WriteStableMassSpringModel(model, file);
  const auto read = itk::ReadStableMassSpringModel(file);
  for (const bool context : { false, true })
  {
    const auto & inMemory = (context ? model->GetPlacementContext() : model->GetPlacementImage()).intensities;
    const auto & fromFile = (context ? read->GetPlacementContext() : read->GetPlacementImage()).intensities;
    ASSERT_EQ(inMemory.size(), fromFile.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < inMemory.size(); ++i)
    {
      differ += inMemory[i] != fromFile[i] ? 1 : 0;
    }
    EXPECT_EQ(differ, 0u) << "of " << inMemory.size() << " intensities";
  }
  // Writing the read model again gives the same file.
  const std::string again = folder.File("again.vtp");
  itk::WriteStableMassSpringModel(read, again);
  const auto twice = itk::ReadStableMassSpringModel(again);
  EXPECT_EQ(twice->GetPlacementImage().intensities, read->GetPlacementImage().intensities);
}

TEST(StableMassSpringModelFileIO, BadPlacementImagesAreRefused)
{
  ModelType::PlacementImage placement = SmallPlacementImage();
  auto                      model = AwkwardModel();
  auto                      bad = placement;
  bad.spacing[1] = 0.0;
  EXPECT_THROW(model->SetPlacementImage(bad), itk::ExceptionObject);
  bad = placement;
  bad.intensities.pop_back();
  EXPECT_THROW(model->SetPlacementImage(bad), itk::ExceptionObject);
  bad = placement;
  bad.intensities[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(model->SetPlacementImage(bad), itk::ExceptionObject);
  bad = placement;
  std::fill(bad.mask.begin(), bad.mask.end(), 0);
  EXPECT_THROW(model->SetPlacementImage(bad), itk::ExceptionObject);
  bad = placement;
  bad.direction[0][0] = 2.0;
  EXPECT_THROW(model->SetPlacementImage(bad), itk::ExceptionObject);

  // A version-2 file with a placement image is corrupt.
  itk::SMSMTest::TemporaryFolder folder;
  const std::string              file = folder.File("placed.vtp");
  model->SetPlacementImage(placement);
  itk::WriteStableMassSpringModel(model, file);
  const std::regex  versionArray("<DataArray[^>]*Name=\"SMSMFormatVersion\"[^>]*>[^<]*</DataArray>");
  const std::string edited =
    std::regex_replace(ReadTextFile(file),
                       versionArray,
                       "<DataArray type=\"Int32\" Name=\"SMSMFormatVersion\" NumberOfTuples=\"1\" format=\"binary\">"
                       "AQAAAACAAAAEAAAADAAAAA==eJxjYmBgAAAADAAD</DataArray>");
  WriteTextFile(folder.File("v2.vtp"), edited);
  ExpectReadError(folder.File("v2.vtp"), "version-2 file never has");
}

TEST(StableMassSpringModelFileIO, SpringsReferencingMissingMassesAreRefused)
{
  itk::SMSMTest::TemporaryFolder folder;
  auto                           model = AwkwardModel();
  ModelType::Spring              bad = model->GetSpring(0);
  bad.second = 42;
  model->AddSpring(bad);
  auto writer = itk::StableMassSpringModelFileWriter::New();
  writer->SetInput(model);
  writer->SetFileName(folder.File("bad.vtp"));
  // The writer validates by default.
  EXPECT_THROW(writer->Write(), itk::ExceptionObject);
  writer->ValidateModelOff();
  ASSERT_NO_THROW(writer->Write());
  ExpectReadError(folder.File("bad.vtp"), "spring 18 references mass 42");
}

TEST(StableMassSpringModelFileIO, WriterRejectsWrongExtensionAndMissingFolder)
{
  itk::SMSMTest::TemporaryFolder folder;
  const auto                     model = AwkwardModel();
  try
  {
    itk::WriteStableMassSpringModel(model, folder.File("model.vtk"));
    ADD_FAILURE() << "wrote a model to a .vtk file";
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cout << e.GetDescription() << std::endl;
    EXPECT_NE(std::string(e.GetDescription()).find(".vtp"), std::string::npos);
  }
  EXPECT_FALSE(itksys::SystemTools::FileExists(folder.File("model.vtk")));
  EXPECT_THROW(itk::WriteStableMassSpringModel(model, folder.File("no/such/folder/model.vtp")), itk::ExceptionObject);
  EXPECT_THROW(itk::WriteStableMassSpringModel(model, ""), itk::ExceptionObject);
  // Nothing but the temporary folder's own files is left behind.
  itksys::Directory directory;
  directory.Load(folder.Path());
  EXPECT_EQ(directory.GetNumberOfFiles(), 2u); // "." and ".."
}

// Format version 4: the wide placement copy and the per-mass quality of a segmented model round-trip; a version-3
// file with either is corrupt, and so is a quality outside [0, 1].
TEST(StableMassSpringModelFileIO, PlacementContextAndMassQualityRoundTrip)
{
  itk::SMSMTest::TemporaryFolder  folder;
  auto                            model = AwkwardModel();
  const ModelType::PlacementImage placement = SmallPlacementImage();
  ModelType::PlacementImage       context = placement;
  for (unsigned int d = 0; d < 3; ++d)
  {
    context.spacing[d] = 2.0 * placement.spacing[d];
    context.origin[d] = placement.origin[d] - 3.0;
  }
  model->SetPlacementImage(placement);
  model->SetPlacementContext(context);
  std::vector<float> quality(model->GetNumberOfMasses());
  for (std::size_t i = 0; i < quality.size(); ++i)
  {
    quality[i] = static_cast<float>(i % 5) / 4.0f;
  }
  model->SetMassQuality(quality);
  const std::string file = folder.File("quality.vtp");
  itk::WriteStableMassSpringModel(model, file);
  const auto read = itk::ReadStableMassSpringModel(file);
  ASSERT_TRUE(read->HasPlacementContext());
  EXPECT_EQ(read->GetPlacementContext().size, context.size);
  for (unsigned int d = 0; d < 3; ++d)
  {
    EXPECT_DOUBLE_EQ(read->GetPlacementContext().spacing[d], context.spacing[d]);
    EXPECT_DOUBLE_EQ(read->GetPlacementContext().origin[d], context.origin[d]);
  }
  EXPECT_EQ(read->GetPlacementContext().mask, context.mask);
  ASSERT_EQ(read->GetMassQuality().size(), quality.size());
  for (std::size_t i = 0; i < quality.size(); ++i)
  {
    EXPECT_FLOAT_EQ(read->GetMassQuality()[i], quality[i]);
  }
  // The same file declared as version 3 is corrupt.
  const std::regex  versionArray("<DataArray[^>]*Name=\"SMSMFormatVersion\"[^>]*>[^<]*</DataArray>");
  const std::string edited =
    std::regex_replace(ReadTextFile(file),
                       versionArray,
                       "<DataArray type=\"Int32\" Name=\"SMSMFormatVersion\" NumberOfTuples=\"1\" format=\"binary\">"
                       "AQAAAACAAAAEAAAADAAAAA==eJxjZmBgAAAAEAAE</DataArray>");
  WriteTextFile(folder.File("v3.vtp"), edited);
  ExpectReadError(folder.File("v3.vtp"), "version-3 file never has");
  // Bad values are refused when set.
  quality[0] = 1.5f;
  EXPECT_THROW(model->SetMassQuality(quality), itk::ExceptionObject);
  quality.pop_back();
  EXPECT_THROW(model->SetMassQuality(quality), itk::ExceptionObject);
}
