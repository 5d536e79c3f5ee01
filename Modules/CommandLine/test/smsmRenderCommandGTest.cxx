/*=========================================================================
 *
 *  StableMassSpringModels: tests of smsm render and smsm render-slices
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMImageIO.h"
#include "itkSMSMTestModels.h"
#include "itkSMSMTestUtilities.h"
#include "itkStableMassSpringModelFileWriter.h"

#include "itkImageRegionIteratorWithIndex.h"

#include "gtest/gtest.h"

#include <iostream>

namespace
{
using itk::SMSMTest::CountDifferentPixels;
using itk::SMSMTest::ReadPNG;
using itk::SMSMTest::RunCommand;

const std::string Smsm = SMSM_EXECUTABLE;
/** No display, and no xvfb-run to fall back on. */
const std::string NoDisplayNoXvfb = "/usr/bin/env -i PATH=/nonexistent DISPLAY= HOME=/tmp ";

template <typename TImage>
typename TImage::Pointer
BallImage(double radius, double inside, double outside)
{
  auto                      image = TImage::New();
  typename TImage::SizeType size = { { 30, 26, 18 } };
  image->SetRegions(typename TImage::RegionType(size));
  typename TImage::SpacingType spacing;
  spacing[0] = 1.0;
  spacing[1] = 1.2;
  spacing[2] = 1.5;
  image->SetSpacing(spacing);
  typename TImage::PointType origin;
  origin[0] = -15.0;
  origin[1] = -15.6;
  origin[2] = -13.5;
  image->SetOrigin(origin);
  image->Allocate();
  itk::ImageRegionIteratorWithIndex<TImage> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    typename TImage::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    it.Set(p.GetVectorFromOrigin().GetNorm() <= radius ? inside : outside);
  }
  return image;
}
} // namespace

TEST(SMSMRenderCommand, RendersAModelEvenWithoutDisplay)
{
  itk::SMSMTest::TemporaryFolder folder;
  const auto                     model = itk::SMSMTest::MakeOctahedronModel();
  itk::WriteStableMassSpringModel(model, folder.File("model.vtp"));
  const char * display = std::getenv("DISPLAY");
  if ((display == nullptr || display[0] == '\0') && !itk::SMSMTest::ProgramInPath("xvfb-run"))
  {
    GTEST_SKIP() << "neither an X display nor xvfb-run (Debian package xvfb): cannot test rendering";
  }
  // With DISPLAY unset, smsm reruns itself under xvfb-run.
  const auto result = RunCommand("/usr/bin/env -u DISPLAY " + Smsm + " render '" + folder.File("model.vtp") + "' -o '" +
                                   folder.File("model.png") + "' --width 300 --height 200 --view side " +
                                   "--azimuth 10 --elevation 20 --title octahedron",
                                 folder.Path());
  std::cout << result.output;
  ASSERT_EQ(result.exitCode, 0);
  const auto picture = ReadPNG(folder.File("model.png"));
  EXPECT_EQ(picture->GetLargestPossibleRegion().GetSize()[0], 300u);
  EXPECT_EQ(picture->GetLargestPossibleRegion().GetSize()[1], 200u);
  const std::size_t drawn =
    CountDifferentPixels(picture, itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255)));
  std::cout << "non-background pixels " << drawn << std::endl;
  EXPECT_GT(drawn, 300u * 200u / 20);
}

TEST(SMSMRenderCommand, WithoutDisplayOrXvfbExitsWithOne)
{
  itk::SMSMTest::TemporaryFolder folder;
  const auto                     model = itk::SMSMTest::MakeOctahedronModel();
  itk::WriteStableMassSpringModel(model, folder.File("model.vtp"));
  const auto result = RunCommand(NoDisplayNoXvfb + Smsm + " render '" + folder.File("model.vtp") + "' -o '" +
                                   folder.File("model.png") + "'",
                                 folder.Path());
  std::cout << result.output;
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_NE(result.output.find("no X display"), std::string::npos);
  EXPECT_NE(result.output.find("xvfb-run"), std::string::npos);
  EXPECT_FALSE(itksys::SystemTools::FileExists(folder.File("model.png")));
}

TEST(SMSMRenderCommand, BadArgumentsAreReported)
{
  itk::SMSMTest::TemporaryFolder folder;
  const auto                     model = itk::SMSMTest::MakeOctahedronModel();
  itk::WriteStableMassSpringModel(model, folder.File("model.vtp"));
  const auto view =
    RunCommand(Smsm + " render '" + folder.File("model.vtp") + "' -o '" + folder.File("a.png") + "' --view diagonal",
               folder.Path());
  EXPECT_EQ(view.exitCode, 2) << view.output;
  const auto size = RunCommand(
    Smsm + " render '" + folder.File("model.vtp") + "' -o '" + folder.File("a.png") + "' --width 3", folder.Path());
  EXPECT_EQ(size.exitCode, 2) << size.output;
  // A missing model is reported before any display is looked for.
  const auto missing =
    RunCommand(NoDisplayNoXvfb + Smsm + " render '" + folder.File("none.vtp") + "' -o '" + folder.File("a.png") + "'",
               folder.Path());
  std::cout << missing.output;
  EXPECT_EQ(missing.exitCode, 1);
  EXPECT_NE(missing.output.find("no such file"), std::string::npos);
}

TEST(SMSMRenderCommand, RenderSlicesNeedsNoDisplay)
{
  itk::SMSMTest::TemporaryFolder folder;
  using FloatImageType = itk::Image<float, 3>;
  using MaskType = itk::Image<unsigned char, 3>;
  itk::SMSMWriteImage(BallImage<FloatImageType>(8.0, 300.0, 50.0).GetPointer(), folder.File("image.nii.gz"));
  itk::SMSMWriteImage(BallImage<MaskType>(8.0, 1, 0).GetPointer(), folder.File("segmentation.nii.gz"));
  itk::SMSMWriteImage(BallImage<MaskType>(6.0, 1, 0).GetPointer(), folder.File("reference.nii.gz"));
  const auto result =
    RunCommand(NoDisplayNoXvfb + Smsm + " render-slices '" + folder.File("image.nii.gz") + "' -o '" +
                 folder.File("slices.png") + "' --segmentation '" + folder.File("segmentation.nii.gz") +
                 "' --reference '" + folder.File("reference.nii.gz") + "' --width 450 --height 200",
               folder.Path());
  std::cout << result.output;
  ASSERT_EQ(result.exitCode, 0);
  const auto picture = ReadPNG(folder.File("slices.png"));
  EXPECT_EQ(picture->GetLargestPossibleRegion().GetSize()[0], 450u);
  EXPECT_EQ(picture->GetLargestPossibleRegion().GetSize()[1], 200u);
  const std::size_t green = itk::SMSMTest::CountColour(picture, 0, 220, 0);
  const std::size_t magenta = itk::SMSMTest::CountColour(picture, 230, 0, 230);
  std::cout << "green " << green << ", magenta " << magenta << std::endl;
  EXPECT_GT(green, 100u);
  EXPECT_GT(magenta, 100u);
  EXPECT_GT(CountDifferentPixels(picture, itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255))),
            450u * 200u / 4);
  // Two balls of radii 8 and 6 mm about one centre: Dice 2 x 216 / (512 + 216) in the continuum.
  EXPECT_NE(result.output.find("Dice 0.5"), std::string::npos) << result.output;
  const auto missing = RunCommand(
    Smsm + " render-slices '" + folder.File("none.nii.gz") + "' -o '" + folder.File("b.png") + "'", folder.Path());
  EXPECT_EQ(missing.exitCode, 1) << missing.output;

  // A mosaic of four slices per view, and the whole image instead of the structure.
  const auto mosaic = RunCommand(
    Smsm + " render-slices '" + folder.File("image.nii.gz") + "' -o '" + folder.File("mosaic.png") +
      "' --segmentation '" + folder.File("segmentation.nii.gz") + "' --slices 4 --no-zoom --width 640 --height 480",
    folder.Path());
  ASSERT_EQ(mosaic.exitCode, 0) << mosaic.output;
  EXPECT_NE(mosaic.output.find("4 slices per view"), std::string::npos) << mosaic.output;
  const auto tiles = ReadPNG(folder.File("mosaic.png"));
  EXPECT_GT(itk::SMSMTest::CountColour(tiles, 0, 220, 0), 12u * 20u);
  for (const char * slices : { "0", "17", "two" })
  {
    const auto bad = RunCommand(Smsm + " render-slices '" + folder.File("image.nii.gz") + "' -o '" +
                                  folder.File("c.png") + "' --slices " + slices,
                                folder.Path());
    EXPECT_EQ(bad.exitCode, 2) << slices << ": " << bad.output;
  }
}
