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

#include <cmath>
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

/** Pixels of a picture that are mostly of one hue (shaded colours included): their number and mean column. */
struct HuePixels
{
  std::size_t count{ 0 };
  double      meanColumn{ 0.0 };
  /** Mean distance (pixels) from the picture's centre. */
  double meanRadius{ 0.0 };
};

enum class Hue
{
  Blue,   // SMSMGroupColour(0) and the low end of a colour bar
  Orange, // SMSMGroupColour(1)
  Red,    // the high end of the displacement colour bar, the low end of the quality one
  Green   // the high end of the quality colour bar
};

HuePixels
FindHue(const itk::SMSMTest::RGBImageType * picture, Hue hue, unsigned int firstColumn = 0, unsigned int endColumn = 0)
{
  HuePixels    found;
  const auto   size = picture->GetLargestPossibleRegion().GetSize();
  const auto   end = endColumn > 0 ? endColumn : static_cast<unsigned int>(size[0]);
  const auto * pixels = picture->GetBufferPointer();
  for (std::size_t y = 0; y < size[1]; ++y)
  {
    for (std::size_t x = firstColumn; x < end; ++x)
    {
      const auto & p = pixels[y * size[0] + x];
      const int    r = p[0];
      const int    g = p[1];
      const int    b = p[2];
      bool         match = false;
      switch (hue)
      {
        case Hue::Blue:
          match = b > r + 60 && b > 60;
          break;
        case Hue::Orange:
          match = r > b + 100 && g > b + 40 && r > g + 40;
          break;
        case Hue::Red:
          match = r > 80 && r > 2 * g + 30 && r > 2 * b + 30;
          break;
        case Hue::Green:
          match = g > 80 && g > 2 * r + 30 && g > 2 * b + 30;
          break;
      }
      if (match)
      {
        ++found.count;
        found.meanColumn += static_cast<double>(x);
        found.meanRadius += std::hypot(x - 0.5 * (size[0] - 1.0), y - 0.5 * (size[1] - 1.0));
      }
    }
  }
  if (found.count > 0)
  {
    found.meanColumn /= static_cast<double>(found.count);
    found.meanRadius /= static_cast<double>(found.count);
  }
  return found;
}

/** Mean of red minus blue over the drawn (not white) pixels of the columns [first, end): how warm that part is. */
double
Warmth(const itk::SMSMTest::RGBImageType * picture, unsigned int first, unsigned int end)
{
  const auto   size = picture->GetLargestPossibleRegion().GetSize();
  const auto * pixels = picture->GetBufferPointer();
  double       sum = 0.0;
  std::size_t  count = 0;
  for (std::size_t y = 0; y < size[1]; ++y)
  {
    for (std::size_t x = first; x < end; ++x)
    {
      const auto & p = pixels[y * size[0] + x];
      if (p[0] < 250 || p[1] < 250 || p[2] < 250)
      {
        sum += static_cast<double>(p[0]) - static_cast<double>(p[2]);
        ++count;
      }
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

bool
CanRender()
{
  const char * display = std::getenv("DISPLAY");
  return (display != nullptr && display[0] != '\0') || itk::SMSMTest::ProgramInPath("xvfb-run");
}

/** A label map of two balls of radius 6 mm: label 3 at x = +10 mm (the patient's left, LPS), label 7 at x = -10 mm
 * (right), on a grid whose x axis runs from left to right (direction -1 along x) with anisotropic spacing. */
itk::Image<float, 3>::Pointer
TwoLabelBalls()
{
  using ImageType = itk::Image<float, 3>;
  auto                image = ImageType::New();
  ImageType::SizeType size = { { 40, 24, 20 } };
  image->SetRegions(ImageType::RegionType(size));
  ImageType::SpacingType spacing;
  spacing[0] = 1.0;
  spacing[1] = 1.25;
  spacing[2] = 1.5;
  image->SetSpacing(spacing);
  ImageType::DirectionType direction;
  direction.SetIdentity();
  direction(0, 0) = -1.0;
  image->SetDirection(direction);
  ImageType::PointType origin;
  origin[0] = 20.0;
  origin[1] = -15.0;
  origin[2] = -15.0;
  image->SetOrigin(origin);
  image->Allocate();
  itk::ImageRegionIteratorWithIndex<ImageType> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    ImageType::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const double left = std::hypot(p[0] - 10.0, p[1], p[2]);
    const double right = std::hypot(p[0] + 10.0, p[1], p[2]);
    it.Set(left <= 6.0 ? 3.0f : (right <= 6.0 ? 7.0f : 0.0f));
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

TEST(SMSMRenderCommand, RendersASegmentationInThePatientFrame)
{
  if (!CanRender())
  {
    GTEST_SKIP() << "neither an X display nor xvfb-run (Debian package xvfb): cannot test rendering";
  }
  itk::SMSMTest::TemporaryFolder folder;
  itk::SMSMWriteImage(TwoLabelBalls().GetPointer(), folder.File("labels.nii.gz"));
  // Seen from the front (anterior), the patient's left (label 3, the first colour, blue) is on the right of the
  // picture and the right (label 7, orange) on the left, although the grid's x axis runs the other way.
  const auto result = RunCommand(Smsm + " render --json '" + folder.File("labels.nii.gz") + "' -o '" +
                                   folder.File("labels.png") + "' --view front --width 400 --height 300",
                                 folder.Path());
  std::cout << result.output;
  ASSERT_EQ(result.exitCode, 0);
  EXPECT_NE(result.output.find("\"labels\": [3, 7]"), std::string::npos);
  const auto picture = ReadPNG(folder.File("labels.png"));
  EXPECT_EQ(picture->GetLargestPossibleRegion().GetSize()[0], 400u);
  const HuePixels left = FindHue(picture, Hue::Blue);
  const HuePixels right = FindHue(picture, Hue::Orange);
  std::cout << "label 3: " << left.count << " pixels about column " << left.meanColumn << "; label 7: " << right.count
            << " pixels about column " << right.meanColumn << std::endl;
  EXPECT_GT(left.count, 2000u);
  EXPECT_GT(right.count, 2000u);
  EXPECT_GT(left.meanColumn, 230.0);
  EXPECT_LT(right.meanColumn, 170.0);
  // Two balls of one size: about as many pixels each.
  EXPECT_NEAR(static_cast<double>(left.count) / static_cast<double>(right.count), 1.0, 0.25);

  // One label alone, in the first colour; from the side (looking along -x) both balls lie one behind the other.
  const auto one = RunCommand(Smsm + " render '" + folder.File("labels.nii.gz") + "' -o '" + folder.File("one.png") +
                                "' --label 7 --view front --width 400 --height 300",
                              folder.Path());
  ASSERT_EQ(one.exitCode, 0) << one.output;
  const auto      single = ReadPNG(folder.File("one.png"));
  const HuePixels alone = FindHue(single, Hue::Blue);
  EXPECT_GT(alone.count, 2000u);
  EXPECT_EQ(FindHue(single, Hue::Orange).count, 0u);
  // The camera frames the object drawn: the ball alone fills the middle of the picture.
  EXPECT_NEAR(alone.meanColumn, 200.0, 30.0);
}

TEST(SMSMRenderCommand, SegmentationErrorsNameTheFile)
{
  itk::SMSMTest::TemporaryFolder folder;
  using ImageType = itk::Image<float, 3>;
  itk::SMSMWriteImage(TwoLabelBalls().GetPointer(), folder.File("labels.nii.gz"));
  itk::SMSMWriteImage(BallImage<ImageType>(8.0, 0.0, 0.0).GetPointer(), folder.File("empty.nii.gz"));
  auto ramp = BallImage<ImageType>(8.0, 0.0, 0.0);
  for (std::size_t i = 0; i < ramp->GetBufferedRegion().GetNumberOfPixels(); ++i)
  {
    ramp->GetBufferPointer()[i] = 0.37f * static_cast<float>(i % 10000);
  }
  itk::SMSMWriteImage(ramp.GetPointer(), folder.File("intensity.nii.gz"));
  struct Case
  {
    std::string arguments;
    int         exitCode;
    std::string words;
  };
  const Case cases[] = {
    { "'" + folder.File("empty.nii.gz") + "'", 1, "empty.nii.gz': it is empty (no non-zero voxel)" },
    { "'" + folder.File("intensity.nii.gz") + "'", 1, "looks like an intensity image" },
    { "'" + folder.File("labels.nii.gz") + "' --label 5", 1, "Label 5 is not in the segmentation" },
    { "'" + folder.File("labels.nii.gz") + "' --colour-by quality", 2, "--colour-by" },
    { "'" + folder.File("labels.nii.gz") + "' --surface-only", 2, "--surface-only" },
    { "'" + folder.File("none.nii.gz") + "'", 1, "none.nii.gz" },
  };
  for (const Case & c : cases)
  {
    // The errors come before any display is needed.
    const auto result = RunCommand(
      NoDisplayNoXvfb + Smsm + " render " + c.arguments + " -o '" + folder.File("x.png") + "'", folder.Path());
    EXPECT_EQ(result.exitCode, c.exitCode) << c.arguments << ": " << result.output;
    EXPECT_NE(result.output.find(c.words), std::string::npos) << c.arguments << ": " << result.output;
    EXPECT_EQ(std::count(result.output.begin(), result.output.end(), '\n'), 1) << result.output;
    EXPECT_FALSE(itksys::SystemTools::FileExists(folder.File("x.png")));
  }
}

TEST(SMSMRenderCommand, ColoursAModelByDisplacementAndQuality)
{
  if (!CanRender())
  {
    GTEST_SKIP() << "neither an X display nor xvfb-run (Debian package xvfb): cannot test rendering";
  }
  itk::SMSMTest::TemporaryFolder folder;
  // The octahedron's +x vertex (the patient's left) pulled out by 20 mm after anchoring: displaced from the rest
  // shape, the others much less (by the share the rigid fit of the rest shape gives them).
  auto model = itk::SMSMTest::MakeOctahedronModel();
  model->GetMass(0).position[0] += 20.0;
  itk::WriteStableMassSpringModel(model, folder.File("deformed.vtp"));
  const auto result =
    RunCommand(Smsm + " render --json '" + folder.File("deformed.vtp") + "' -o '" + folder.File("displacement.png") +
                 "' --colour-by displacement --view front --width 400 --height 300",
               folder.Path());
  std::cout << result.output;
  ASSERT_EQ(result.exitCode, 0);
  EXPECT_NE(result.output.find("\"surface_only\": true"), std::string::npos);
  EXPECT_NE(result.output.find("\"mass_glyphs\": false"), std::string::npos);
  const auto picture = ReadPNG(folder.File("displacement.png"));
  // Seen from the front, the surface (left of the colour bar) is warm at the pulled vertex on the right and blue on
  // the left: the colours of the scale, interpolated as values.
  const double left = Warmth(picture, 0, 200);
  const double right = Warmth(picture, 200, 330);
  std::cout << "red minus blue: left " << left << ", right " << right << std::endl;
  EXPECT_LT(left, -60.0);
  EXPECT_GT(right, left + 60.0);
  // The colour bar at the right: both ends of the scale.
  EXPECT_GT(FindHue(picture, Hue::Red, 340, 400).count, 50u);
  EXPECT_GT(FindHue(picture, Hue::Blue, 340, 400).count, 50u);
  // Its range: 0 to the largest displacement, most of the 20 mm (the rigid fit takes a share).
  const auto range = result.output.find("\"colour_range\": [0, ");
  ASSERT_NE(range, std::string::npos);
  const double maximum = std::stod(result.output.substr(range + 19));
  EXPECT_GT(maximum, 12.0);
  EXPECT_LT(maximum, 20.0);

  // Quality: only a segmented model has it.
  const auto noQuality = RunCommand(NoDisplayNoXvfb + Smsm + " render '" + folder.File("deformed.vtp") + "' -o '" +
                                      folder.File("q.png") + "' --colour-by quality",
                                    folder.Path());
  EXPECT_EQ(noQuality.exitCode, 1) << noQuality.output;
  EXPECT_NE(noQuality.output.find("no per-mass quality"), std::string::npos) << noQuality.output;
  EXPECT_FALSE(itksys::SystemTools::FileExists(folder.File("q.png")));
  std::vector<float> quality(model->GetNumberOfMasses(), 1.0f);
  quality[0] = 0.0f;
  model->SetMassQuality(quality);
  itk::WriteStableMassSpringModel(model, folder.File("segmented.vtp"));
  const auto withQuality =
    RunCommand(Smsm + " render '" + folder.File("segmented.vtp") + "' -o '" + folder.File("quality.png") +
                 "' --colour-by quality --view front --width 400 "
                 "--height 300",
               folder.Path());
  ASSERT_EQ(withQuality.exitCode, 0) << withQuality.output;
  const auto qualityPicture = ReadPNG(folder.File("quality.png"));
  // Quality 1 (green) on the left, 0 (red) at the +x vertex on the right.
  EXPECT_GT(FindHue(qualityPicture, Hue::Green, 0, 200).count, 1000u);
  EXPECT_GT(Warmth(qualityPicture, 200, 330), Warmth(qualityPicture, 0, 200) + 30.0);
}

TEST(SMSMRenderCommand, SurfaceOnlyDrawsNoMassesOrSprings)
{
  if (!CanRender())
  {
    GTEST_SKIP() << "neither an X display nor xvfb-run (Debian package xvfb): cannot test rendering";
  }
  itk::SMSMTest::TemporaryFolder folder;
  const auto                     model = itk::SMSMTest::MakeOctahedronModel();
  itk::WriteStableMassSpringModel(model, folder.File("model.vtp"));
  // Seen from the front, the octahedron is a square standing on a corner; the masses' spheres stick out beyond its
  // corners and the springs to the fixed centre mass show through the translucent faces. The surface alone is the
  // opaque square of the first group's colour.
  const auto full = RunCommand(Smsm + " render '" + folder.File("model.vtp") + "' -o '" + folder.File("full.png") +
                                 "' --view front --width 300 --height 300",
                               folder.Path());
  ASSERT_EQ(full.exitCode, 0) << full.output;
  const auto surface =
    RunCommand(Smsm + " render --json '" + folder.File("model.vtp") + "' -o '" + folder.File("surface.png") +
                 "' --surface-only --view front --width 300 --height 300",
               folder.Path());
  ASSERT_EQ(surface.exitCode, 0) << surface.output;
  EXPECT_NE(surface.output.find("\"triangles\": 8"), std::string::npos) << surface.output;
  EXPECT_NE(surface.output.find("\"mass_glyphs\": false"), std::string::npos) << surface.output;
  const auto fullPicture = ReadPNG(folder.File("full.png"));
  const auto surfacePicture = ReadPNG(folder.File("surface.png"));
  const auto white = itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255));
  const auto orange = FindHue(fullPicture, Hue::Orange).count;
  std::cout << "full: " << CountDifferentPixels(fullPicture, white) << " drawn, orange (core) " << orange
            << "; surface only: " << CountDifferentPixels(surfacePicture, white) << " drawn, blue "
            << FindHue(surfacePicture, Hue::Blue).count << std::endl;
  // The core group's orange mass and links are gone, the surface is drawn opaque and no larger.
  EXPECT_GT(orange, 20u);
  EXPECT_EQ(FindHue(surfacePicture, Hue::Orange).count, 0u);
  EXPECT_GT(FindHue(surfacePicture, Hue::Blue).count, FindHue(fullPicture, Hue::Blue).count);
  EXPECT_LT(CountDifferentPixels(surfacePicture, white), CountDifferentPixels(fullPicture, white) + 50);
}
