/*=========================================================================
 *
 *  StableMassSpringModels: tests of smsm export and segment --output-surface
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMSurfaceFile.h"
#include "itkStableMassSpringModelFileReader.h"

#include "itkSMSMTestUtilities.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>

namespace
{
const std::string Smsm = SMSM_EXECUTABLE;

itk::SMSMTest::CommandResult
RunSmsm(const std::string & arguments, const itk::SMSMTest::TemporaryFolder & folder)
{
  return itk::SMSMTest::RunCommand("cd '" + folder.Path() + "' && '" + Smsm + "' " + arguments, folder.Path());
}

std::size_t
Lines(const std::string & text)
{
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}
} // namespace

TEST(SmsmExport, WritesTheClosedSurfaceInEveryFormatAndFrame)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-export");
  ASSERT_EQ(RunSmsm("--quiet phantom lv -o sample --size 32 --spacing 3", folder).exitCode, 0);
  ASSERT_EQ(RunSmsm("--quiet generate sample/segmentation.nii.gz -o model.vtp", folder).exitCode, 0);
  const auto        model = itk::ReadStableMassSpringModel(folder.File("model.vtp"));
  const std::size_t faces = model->GetFaces().size();
  ASSERT_GT(faces, 0u);
  for (const std::string extension : { ".stl", ".obj", ".ply", ".vtp" })
  {
    const auto result = RunSmsm("export model.vtp -o surface" + extension + " --coordinates ras", folder);
    EXPECT_EQ(result.exitCode, 0) << result.output;
    EXPECT_NE(result.output.find(std::to_string(faces) + " triangles, RAS"), std::string::npos) << result.output;
  }
  // Binary STL: an 80-byte header ("SPACE=RAS"), a count, 50 bytes per triangle.
  const std::string stl = itk::SMSMTest::ReadTextFile(folder.File("surface.stl"));
  EXPECT_EQ(stl.size(), 84 + 50 * faces);
  EXPECT_EQ(stl.substr(0, 9), "SPACE=RAS");
  // The default frame is LPS, the model file's: the points are the model's surface masses unchanged.
  const auto json = RunSmsm("--json export model.vtp -o lps.obj", folder);
  EXPECT_EQ(json.exitCode, 0) << json.output;
  EXPECT_NE(json.output.find("\"coordinates\": \"lps\""), std::string::npos) << json.output;
  EXPECT_NE(json.output.find("\"triangles\": " + std::to_string(faces)), std::string::npos) << json.output;
  const auto lps = itk::SMSMExtractSurface(*model);
  const auto ras = itk::SMSMExtractSurface(*model, itk::SMSMCoordinates::RAS);
  ASSERT_EQ(lps.points.size(), ras.points.size());
  EXPECT_EQ(ras.points[0][0], -lps.points[0][0]);
  EXPECT_EQ(ras.points[0][1], -lps.points[0][1]);
  EXPECT_EQ(ras.points[0][2], lps.points[0][2]);
  const std::string obj = itk::SMSMTest::ReadTextFile(folder.File("lps.obj"));
  const std::size_t vertex = obj.find("\nv ");
  ASSERT_NE(vertex, std::string::npos);
  char * end = const_cast<char *>(obj.c_str()) + vertex + 3;
  for (unsigned int d = 0; d < 3; ++d)
  {
    EXPECT_NEAR(std::strtod(end, &end), lps.points[0][d], 1e-3);
  }

  // segment --output-surface: the deformed model's surface, with the segmentation.
  const auto segment = RunSmsm("--json segment model.vtp sample/image.nii.gz -o r.nii.gz --iterations 10 "
                               "--output-surface deformed.ply --surface-coordinates ras",
                               folder);
  EXPECT_EQ(segment.exitCode, 0) << segment.output;
  EXPECT_NE(segment.output.find("\"output_surface\": \"deformed.ply\""), std::string::npos) << segment.output;
  EXPECT_NE(itk::SMSMTest::ReadTextFile(folder.File("deformed.ply")).find("element face " + std::to_string(faces)),
            std::string::npos);
}

TEST(SmsmExport, RefusesWhatItCannotWriteInOneLine)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-export-bad");
  ASSERT_EQ(RunSmsm("--quiet phantom lv -o sample --size 32 --spacing 3", folder).exitCode, 0);
  ASSERT_EQ(RunSmsm("--quiet generate sample/segmentation.nii.gz -o model.vtp", folder).exitCode, 0);
  ASSERT_EQ(RunSmsm("--quiet generate sample/segmentation.nii.gz -o volume.vtp --no-surface", folder).exitCode, 0);
  for (const std::string & usage : { std::string("export model.vtp -o surface.png"),
                                     std::string("export model.vtp -o s.stl --coordinates xyz"),
                                     std::string("export model.vtp -o model.vtp"),
                                     std::string("export model.vtp") })
  {
    const auto result = RunSmsm(usage, folder);
    EXPECT_EQ(result.exitCode, 2) << usage << ": " << result.output;
    EXPECT_EQ(Lines(result.output), 1u) << result.output;
  }
  const auto noSurface = RunSmsm("export volume.vtp -o s.stl", folder);
  EXPECT_EQ(noSurface.exitCode, 1) << noSurface.output;
  EXPECT_EQ(Lines(noSurface.output), 1u) << noSurface.output;
  EXPECT_NE(noSurface.output.find("smsm: error: "), std::string::npos) << noSurface.output;
  EXPECT_NE(noSurface.output.find("no surface"), std::string::npos) << noSurface.output;
  EXPECT_FALSE(itksys::SystemTools::FileExists(folder.File("s.stl")));
  const auto segment =
    RunSmsm("segment volume.vtp sample/image.nii.gz -o r.nii.gz --output-surface s.stl --iterations 5", folder);
  EXPECT_EQ(segment.exitCode, 1) << segment.output;
  EXPECT_NE(segment.output.find("--output-surface"), std::string::npos) << segment.output;
  EXPECT_FALSE(itksys::SystemTools::FileExists(folder.File("r.nii.gz")));
}
