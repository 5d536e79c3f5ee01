/*=========================================================================
 *
 *  StableMassSpringModels: tests of smsm mark-regions
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkImage.h"
#include "itkImageFileReader.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkSMSMImageIO.h"
#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace
{
using LabelImageType = itk::Image<unsigned char, 3>;
using FloatImageType = itk::Image<float, 3>;

struct Result
{
  int         exitCode{ -1 };
  std::string output; // standard output and error
};

class MarkRegionsCommand : public ::testing::Test
{
protected:
  void
  SetUp() override
  {
    m_Directory = itksys::SystemTools::GetCurrentWorkingDirectory() + "/smsm-mark-regions-cli-" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name() + "-" +
                  std::to_string(static_cast<long>(::getpid()));
    itksys::SystemTools::RemoveADirectory(m_Directory);
    ASSERT_TRUE(itksys::SystemTools::MakeDirectory(m_Directory));
  }
  void
  TearDown() override
  {
    itksys::SystemTools::RemoveADirectory(m_Directory);
  }

  Result
  Smsm(const std::string & arguments) const
  {
    const std::string log = m_Directory + "/log.txt";
    const std::string command = std::string("\"") + SMSM_EXECUTABLE + "\" " + arguments + " > \"" + log + "\" 2>&1";
    const int         status = std::system(command.c_str());
    Result            result;
    result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream      in(log);
    std::ostringstream text;
    text << in.rdbuf();
    result.output = text.str();
    std::cout << "smsm " << arguments << " -> exit " << result.exitCode << ": " << result.output
              << (!result.output.empty() && result.output.back() == '\n' ? "" : "\n");
    return result;
  }

  std::string
  Path(const std::string & name) const
  {
    return m_Directory + "/" + name;
  }

  /** A 32^3 image (1.5 mm voxels) holding a spherical shell 6 <= r <= 12 mm around the grid centre, closed or
   * cut open at z >= 3 mm, with values `value`. Returns the number of voxels strictly inside r < 6 (the
   * analytic inner region of the closed shell). */
  template <typename TImage>
  std::size_t
  WriteShell(const std::string & name, bool open, float value) const
  {
    auto                        image = TImage::New();
    typename TImage::RegionType region;
    region.SetSize({ { 32, 32, 32 } });
    image->SetRegions(region);
    typename TImage::SpacingType spacing;
    spacing.Fill(1.5);
    image->SetSpacing(spacing);
    typename TImage::PointType origin;
    origin.Fill(-1.5 * 15.5);
    image->SetOrigin(origin);
    image->Allocate(true);
    std::size_t                               inner = 0;
    itk::ImageRegionIteratorWithIndex<TImage> it(image, region);
    for (; !it.IsAtEnd(); ++it)
    {
      typename TImage::PointType p;
      image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
      const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
      const bool   wall = r >= 6.0 && r <= 12.0 && !(open && p[2] >= 3.0);
      it.Set(wall ? static_cast<typename TImage::PixelType>(value) : 0);
      inner += (r < 6.0);
    }
    itk::SMSMWriteImage(image.GetPointer(), Path(name));
    return inner;
  }

  std::string m_Directory;
};

std::size_t
CountLabel(const std::string & fileName, unsigned char label)
{
  auto reader = itk::ImageFileReader<LabelImageType>::New();
  reader->SetFileName(fileName);
  reader->Update();
  const LabelImageType * image = reader->GetOutput();
  std::size_t            count = 0;
  for (std::size_t v = 0; v < image->GetBufferedRegion().GetNumberOfPixels(); ++v)
  {
    count += image->GetBufferPointer()[v] == label;
  }
  return count;
}
} // namespace

TEST_F(MarkRegionsCommand, FillHullAndJson)
{
  const std::size_t inner = WriteShell<LabelImageType>("closed.nii.gz", false, 1.0f);
  Result r = Smsm("mark-regions " + Path("closed.nii.gz") + " -o " + Path("labels.nii.gz") + " --inner fill");
  ASSERT_EQ(r.exitCode, 0);
  EXPECT_NE(r.output.find("label 2 inner"), std::string::npos);
  const std::size_t marked = CountLabel(Path("labels.nii.gz"), 2);
  std::cout << "inner voxels " << marked << ", analytic " << inner << std::endl;
  EXPECT_EQ(marked, inner);
  EXPECT_GT(CountLabel(Path("labels.nii.gz"), 1), 0u);

  // An open cup: fill finds nothing, hull finds the cavity; JSON output.
  WriteShell<FloatImageType>("open.nrrd", true, 1.0f);
  r = Smsm("mark-regions " + Path("open.nrrd") + " -o " + Path("fill.nii.gz") + " --inner fill");
  ASSERT_EQ(r.exitCode, 0);
  EXPECT_EQ(CountLabel(Path("fill.nii.gz"), 2), 0u);
  EXPECT_NE(r.output.find("no inner region"), std::string::npos);
  r = Smsm("mark-regions " + Path("open.nrrd") + " -o " + Path("hull.nii.gz") + " --inner HULL --json");
  ASSERT_EQ(r.exitCode, 0);
  const std::size_t hullInner = CountLabel(Path("hull.nii.gz"), 2);
  std::cout << "hull inner voxels " << hullInner << std::endl;
  EXPECT_GT(hullInner, inner / 2);
  EXPECT_LT(hullInner, inner);
  EXPECT_NE(r.output.find("\"inner_method\": \"hull\""), std::string::npos);
  EXPECT_NE(r.output.find("\"voxels\": " + std::to_string(hullInner)), std::string::npos);

  // --quiet prints nothing; --min-component removes the whole inner region when it is larger than it.
  r = Smsm("--quiet mark-regions " + Path("closed.nii.gz") + " -o " + Path("q.nii.gz") +
           " --inner fill --min-component 100000");
  EXPECT_EQ(r.exitCode, 1); // the object (about 6500 mm^3) is removed too: nothing left
  EXPECT_NE(r.output.find("minimum component volume"), std::string::npos);
  r = Smsm("--quiet mark-regions " + Path("closed.nii.gz") + " -o " + Path("q.nii.gz") +
           " --inner fill --min-component 1000");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_TRUE(r.output.empty());
  EXPECT_EQ(CountLabel(Path("q.nii.gz"), 2), 0u); // the inner ball (about 900 mm^3) is removed
}

TEST_F(MarkRegionsCommand, LabelsAndErrors)
{
  // A label image: the shell has label 3, plus one voxel of label 7.
  WriteShell<LabelImageType>("shell3.nii.gz", false, 3.0f);
  {
    auto reader = itk::ImageFileReader<LabelImageType>::New();
    reader->SetFileName(Path("shell3.nii.gz"));
    reader->Update();
    LabelImageType::Pointer image = reader->GetOutput();
    image->SetPixel({ { 1, 1, 1 } }, 7);
    itk::SMSMWriteImage(image.GetPointer(), Path("labels.nii.gz"));
  }
  Result r = Smsm("mark-regions " + Path("labels.nii.gz") + " -o " + Path("out.nii.gz"));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("2 labels (3, 7)"), std::string::npos);
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1);
  r = Smsm("mark-regions " + Path("labels.nii.gz") + " -o " + Path("out.nii.gz") + " --label 5");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("label 5 is not in the segmentation"), std::string::npos);
  r = Smsm("mark-regions " + Path("labels.nii.gz") + " -o " + Path("out.nii.gz") + " --label 3 --inner fill");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_GT(CountLabel(Path("out.nii.gz"), 2), 0u);

  // Empty and non-binary input.
  {
    auto                       image = FloatImageType::New();
    FloatImageType::RegionType region;
    region.SetSize({ { 8, 8, 8 } });
    image->SetRegions(region);
    image->Allocate(true);
    itk::SMSMWriteImage(image.GetPointer(), Path("empty.nrrd"));
    image->SetPixel({ { 4, 4, 4 } }, 0.5f);
    itk::SMSMWriteImage(image.GetPointer(), Path("half.nrrd"));
  }
  r = Smsm("mark-regions " + Path("empty.nrrd") + " -o " + Path("out.nii.gz"));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("segmentation is empty"), std::string::npos);
  r = Smsm("mark-regions " + Path("half.nrrd") + " -o " + Path("out.nii.gz"));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("not a binary or label image"), std::string::npos);

  // Usage errors exit with 2.
  r = Smsm("mark-regions " + Path("shell3.nii.gz") + " -o " + Path("out.nii.gz") + " --inner convex");
  EXPECT_EQ(r.exitCode, 2);
  r = Smsm("mark-regions " + Path("shell3.nii.gz") + " -o " + Path("out.nii.gz") + " --min-component -1");
  EXPECT_EQ(r.exitCode, 2);
  r = Smsm("mark-regions " + Path("shell3.nii.gz"));
  EXPECT_EQ(r.exitCode, 2);
  // A missing file is a runtime error.
  r = Smsm("mark-regions " + Path("missing.nii.gz") + " -o " + Path("out.nii.gz"));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("no such file"), std::string::npos);
}
