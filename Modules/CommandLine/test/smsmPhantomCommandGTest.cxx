/*=========================================================================
 *
 *  StableMassSpringModels: tests of smsm phantom
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkImage.h"
#include "itkImageFileReader.h"
#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace
{
struct Result
{
  int         exitCode{ -1 };
  std::string output; // standard output and error
};

class PhantomCommand : public ::testing::Test
{
protected:
  void
  SetUp() override
  {
    m_Directory = itksys::SystemTools::GetCurrentWorkingDirectory() + "/smsm-phantom-cli-" +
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
  Run(const std::string & arguments) const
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
    std::cout << "smsm " << arguments << " -> exit " << result.exitCode << ": " << result.output.substr(0, 300)
              << (!result.output.empty() && result.output.back() == '\n' ? "" : "\n");
    return result;
  }

  static std::size_t
  Lines(const std::string & text)
  {
    std::size_t n = 0;
    for (const char c : text)
    {
      n += c == '\n' ? 1 : 0;
    }
    return n;
  }

  std::string m_Directory;
};

using ImageType = itk::Image<float, 3>;

ImageType::Pointer
Read(const std::string & fileName)
{
  auto reader = itk::ImageFileReader<ImageType>::New();
  reader->SetFileName(fileName);
  reader->Update();
  return reader->GetOutput();
}
} // namespace

TEST_F(PhantomCommand, WritesTheFourFiles)
{
  const std::string out = m_Directory + "/lv";
  const Result      r = Run("phantom lv -o \"" + out + "\" --size 48 --spacing 3 --seed 4 --defect 0.2 --deform 2");
  ASSERT_EQ(r.exitCode, 0);
  EXPECT_EQ(Lines(r.output), 1u);
  EXPECT_NE(r.output.find("ventricle"), std::string::npos);
  for (const char * name : { "image.nii.gz", "segmentation.nii.gz", "regions.nii.gz" })
  {
    const auto image = Read(out + "/" + name);
    const auto size = image->GetLargestPossibleRegion().GetSize();
    EXPECT_EQ(size[0], 48u);
    EXPECT_EQ(size[1], 48u);
    EXPECT_EQ(size[2], 48u);
    EXPECT_NEAR(image->GetSpacing()[0], 3.0, 1e-6);
    EXPECT_NEAR(image->GetSpacing()[2], 3.0, 1e-6);
    EXPECT_NEAR(image->GetOrigin()[0], -70.5, 1e-4);
  }
  // The regions hold labels 0, 1 and 2; the segmentation 0 and 1.
  const auto   regions = Read(out + "/regions.nii.gz");
  const auto   segmentation = Read(out + "/segmentation.nii.gz");
  std::size_t  counts[3] = { 0, 0, 0 };
  const auto   n = regions->GetLargestPossibleRegion().GetNumberOfPixels();
  unsigned int mismatches = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    const float l = regions->GetBufferPointer()[i];
    ASSERT_TRUE(l == 0.0f || l == 1.0f || l == 2.0f);
    ++counts[static_cast<int>(l)];
    mismatches += (segmentation->GetBufferPointer()[i] == 1.0f) != (l == 1.0f) ? 1 : 0;
  }
  std::cout << "regions: " << counts[0] << " background, " << counts[1] << " wall, " << counts[2] << " pool voxels"
            << std::endl;
  EXPECT_GT(counts[1], 1000u);
  EXPECT_GT(counts[2], 500u);
  EXPECT_EQ(mismatches, 0u);
  std::ifstream      json(out + "/parameters.json");
  std::ostringstream text;
  text << json.rdbuf();
  EXPECT_NE(text.str().find("\"seed\": \"4\""), std::string::npos);
  EXPECT_NE(text.str().find("\"defect_fraction\": \"0.2\""), std::string::npos);
  EXPECT_NE(text.str().find("\"apex\""), std::string::npos);

  // The same command gives the same image.
  const std::string again = m_Directory + "/again";
  ASSERT_EQ(
    Run("-q phantom ventricle -o \"" + again + "\" --size 48 --spacing 3 --seed 4 --defect 0.2 --deform 2").exitCode,
    0);
  const auto a = Read(out + "/image.nii.gz");
  const auto b = Read(again + "/image.nii.gz");
  bool       same = true;
  for (std::size_t i = 0; i < n; ++i)
  {
    same = same && a->GetBufferPointer()[i] == b->GetBufferPointer()[i];
  }
  EXPECT_TRUE(same);
}

TEST_F(PhantomCommand, CartilageAnisotropic)
{
  const std::string out = m_Directory + "/cartilage";
  const Result      r = Run("phantom cartilage -o \"" + out +
                       "\" --size 40,32,24 --spacing 1.5,1.25,2 --gaps 2 --rotate 20 --rotate-axis 0,0,1 "
                            "--translate 0,8,-3 --scale 0.9 --noise 0.1 --blur 1.5 --quiet");
  ASSERT_EQ(r.exitCode, 0);
  EXPECT_TRUE(r.output.empty());
  const auto image = Read(out + "/image.nii.gz");
  const auto size = image->GetLargestPossibleRegion().GetSize();
  EXPECT_EQ(size[0], 40u);
  EXPECT_EQ(size[1], 32u);
  EXPECT_EQ(size[2], 24u);
  EXPECT_NEAR(image->GetSpacing()[0], 1.5, 1e-6);
  EXPECT_NEAR(image->GetSpacing()[1], 1.25, 1e-6);
  EXPECT_NEAR(image->GetSpacing()[2], 2.0, 1e-6);
  const auto  segmentation = Read(out + "/segmentation.nii.gz");
  std::size_t cartilage = 0;
  for (std::size_t i = 0; i < segmentation->GetLargestPossibleRegion().GetNumberOfPixels(); ++i)
  {
    cartilage += segmentation->GetBufferPointer()[i] == 1.0f ? 1 : 0;
  }
  std::cout << "cartilage voxels " << cartilage << std::endl;
  EXPECT_GT(cartilage, 300u);
  std::ifstream      json(out + "/parameters.json");
  std::ostringstream text;
  text << json.rdbuf();
  EXPECT_NE(text.str().find("\"gaps\": \"2\""), std::string::npos);
  EXPECT_NE(text.str().find("\"blur_fwhm_mm\": \"1.5\""), std::string::npos);
}

TEST_F(PhantomCommand, HelpAndUsageErrors)
{
  const Result help = Run("phantom --help");
  EXPECT_EQ(help.exitCode, 0);
  EXPECT_NE(help.output.find("--spacing"), std::string::npos);

  const std::string out = " -o \"" + m_Directory + "/bad\"";
  const auto        expectUsage = [&](const std::string & arguments) {
    const Result r = Run(arguments);
    EXPECT_EQ(r.exitCode, 2) << arguments;
    EXPECT_EQ(Lines(r.output), 1u) << arguments;
  };
  expectUsage("phantom kidney" + out);
  expectUsage("phantom lv" + out + " --size 8 --spacing 1,2");
  expectUsage("phantom lv" + out + " --size 8 --spacing 1,x,2");
  expectUsage("phantom lv" + out + " --size 8 --translate 1,2");
  expectUsage("phantom lv" + out + " --size 8.5");
  expectUsage("phantom lv" + out + " --size 8 --gaps 2");
  expectUsage("phantom cartilage" + out + " --size 8 --defect 0.2");
  expectUsage("phantom lv --size 8");

  const auto expectError = [&](const std::string & arguments) {
    const Result r = Run(arguments);
    EXPECT_TRUE(r.exitCode == 1 || r.exitCode == 2) << arguments;
    EXPECT_EQ(Lines(r.output), 1u) << arguments;
    EXPECT_NE(r.output.find("smsm: "), std::string::npos) << arguments;
  };
  expectError("phantom lv" + out + " --size 8 --spacing 0");
  expectError("phantom lv" + out + " --size 0");
  expectError("phantom lv" + out + " --size 2000");
  expectError("phantom lv" + out + " --size 8 --defect 1");
  expectError("phantom lv" + out + " --size 8 --scale -1");
  expectError("phantom lv" + out + " --size 8 --rotate-axis 0,0,0");
  EXPECT_FALSE(itksys::SystemTools::FileExists(m_Directory + "/bad/image.nii.gz"));
}
