/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMRendering.h"
#include "itkSMSMTestModels.h"
#include "itkSMSMTestUtilities.h"

#include "itkImageRegionIteratorWithIndex.h"

#include "gtest/gtest.h"

#include <cstdlib>
#include <iostream>
#include <set>

namespace
{
using FloatImageType = itk::Image<float, 3>;
using MaskType = itk::Image<unsigned char, 3>;
using itk::SMSMTest::CountColour;
using itk::SMSMTest::CountDifferentPixels;
using itk::SMSMTest::ReadPNG;

/** Unsets DISPLAY for the scope of the object. */
class ScopedNoDisplay
{
public:
  ScopedNoDisplay()
  {
    const char * d = std::getenv("DISPLAY");
    if (d)
    {
      m_Saved = d;
      m_Had = true;
    }
    ::unsetenv("DISPLAY");
  }
  ~ScopedNoDisplay()
  {
    if (m_Had)
    {
      ::setenv("DISPLAY", m_Saved.c_str(), 1);
    }
  }

private:
  std::string m_Saved;
  bool        m_Had{ false };
};

/** A 40 x 30 x 20 image (anisotropic spacing, non-zero origin) with a bright ball of radius 8 mm on a ramp. */
FloatImageType::Pointer
MakeBallImage()
{
  auto                     image = FloatImageType::New();
  FloatImageType::SizeType size = { { 40, 30, 20 } };
  image->SetRegions(FloatImageType::RegionType(size));
  FloatImageType::SpacingType spacing;
  spacing[0] = 0.8;
  spacing[1] = 1.0;
  spacing[2] = 1.6;
  image->SetSpacing(spacing);
  FloatImageType::PointType origin;
  origin[0] = -16.0;
  origin[1] = -15.0;
  origin[2] = -16.0;
  image->SetOrigin(origin);
  image->Allocate();
  itk::ImageRegionIteratorWithIndex<FloatImageType> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    FloatImageType::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    it.Set(static_cast<float>((r < 8.0 ? 200.0 : 20.0) + 0.5 * it.GetIndex()[0]));
  }
  return image;
}

MaskType::Pointer
MakeBallMask(const FloatImageType * grid, double cx, double radius)
{
  auto mask = MaskType::New();
  mask->CopyInformation(grid);
  mask->SetRegions(grid->GetLargestPossibleRegion());
  mask->Allocate(true);
  itk::ImageRegionIteratorWithIndex<MaskType> it(mask, mask->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    MaskType::PointType p;
    mask->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    it.Set((p[0] - cx) * (p[0] - cx) + p[1] * p[1] + p[2] * p[2] <= radius * radius ? 1 : 0);
  }
  return mask;
}
} // namespace

TEST(SMSMRendering, GroupColoursAreDistinct)
{
  std::set<std::array<unsigned char, 3>> seen;
  for (unsigned int g = 0; g < 24; ++g)
  {
    const auto c = itk::SMSMGroupColour(g);
    EXPECT_TRUE(seen.insert(c).second) << "group " << g << " repeats a colour";
    EXPECT_FALSE(c[0] == 128 && c[1] == 128 && c[2] == 128) << "group " << g << " uses the link grey";
  }
}

TEST(SMSMRendering, SlicesNeedNoDisplayAndShowBothOutlines)
{
  ScopedNoDisplay                noDisplay;
  itk::SMSMTest::TemporaryFolder folder;
  const FloatImageType::Pointer  image = MakeBallImage();
  const MaskType::Pointer        segmentation = MakeBallMask(image, 0.0, 8.0);
  const MaskType::Pointer        reference = MakeBallMask(image, 3.0, 7.0);
  itk::SMSMRenderOptions         options;
  options.width = 600;
  options.height = 260;
  options.title = "ball";
  options.background = { { 0.0, 0.0, 0.0 } };
  const std::string png = folder.File("slices.png");
  ASSERT_NO_THROW(itk::RenderSMSMSlices(image, segmentation, reference, png, options));
  const auto picture = ReadPNG(png);
  const auto size = picture->GetLargestPossibleRegion().GetSize();
  EXPECT_EQ(size[0], 600u);
  EXPECT_EQ(size[1], 260u);
  const std::size_t green = CountColour(picture, 0, 220, 0);
  const std::size_t magenta = CountColour(picture, 230, 0, 230);
  const std::size_t nonBackground =
    CountDifferentPixels(picture, itk::RGBPixel<unsigned char>(static_cast<unsigned char>(0)));
  std::cout << "non-background " << nonBackground << ", green outline " << green << ", magenta outline " << magenta
            << std::endl;
  EXPECT_GT(nonBackground, 600u * 260u / 4);
  // Three circles of ~8 mm radius at ~0.3 mm per pixel: a few hundred outline pixels each.
  EXPECT_GT(green, 300u);
  EXPECT_GT(magenta, 200u);
  // Bright ball and dark background: the windowed grey values span most of the range.
  std::size_t       bright = 0;
  std::size_t       dark = 0;
  const std::size_t n = picture->GetLargestPossibleRegion().GetNumberOfPixels();
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto & p = picture->GetBufferPointer()[i];
    if (p[0] == p[1] && p[1] == p[2])
    {
      bright += p[0] > 200;
      dark += (p[0] > 0 && p[0] < 60);
    }
  }
  std::cout << "bright grey " << bright << ", dark grey " << dark << std::endl;
  EXPECT_GT(bright, 1000u);
  EXPECT_GT(dark, 1000u);

  // Without outlines: no green or magenta at all.
  ASSERT_NO_THROW(itk::RenderSMSMSlices(image, nullptr, nullptr, png, options));
  const auto plain = ReadPNG(png);
  EXPECT_EQ(CountColour(plain, 0, 220, 0), 0u);
  EXPECT_EQ(CountColour(plain, 230, 0, 230), 0u);
}

namespace
{
/** A 40 mm box whose patient-left half (LPS x > 0) is bright, stored with the first index axis either along +x or
 * reversed (origin at the other end, direction column negated): the same physical image. */
FloatImageType::Pointer
MakeLeftBrightImage(bool reversed)
{
  auto                     image = FloatImageType::New();
  FloatImageType::SizeType size;
  size.Fill(40);
  image->SetRegions(FloatImageType::RegionType(size));
  FloatImageType::PointType origin;
  origin.Fill(-19.5);
  auto direction = image->GetDirection();
  if (reversed)
  {
    origin[0] = 19.5;
    direction[0][0] = -1.0;
  }
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate();
  for (itk::ImageRegionIteratorWithIndex<FloatImageType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd();
       ++it)
  {
    FloatImageType::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    it.Set(p[0] > 0.0 ? 200.0f : 10.0f);
  }
  return image;
}

/** Mean grey of the columns [x0, x1) of the rows [y0, y1) of a picture. */
double
MeanGrey(const itk::Image<itk::RGBPixel<unsigned char>, 2> * picture, int x0, int x1, int y0, int y1)
{
  double      sum = 0.0;
  std::size_t n = 0;
  for (int y = y0; y < y1; ++y)
  {
    for (int x = x0; x < x1; ++x)
    {
      itk::Index<2> index{ { x, y } };
      sum += picture->GetPixel(index)[1];
      ++n;
    }
  }
  return n ? sum / n : 0.0;
}
} // namespace

TEST(SMSMRendering, SlicesAreInThePatientsFrameWhateverTheStorageOrder)
{
  // Radiological convention: the patient's left (the bright half) is on the screen's right in the axial and the
  // coronal view, for either storage order of the voxels.
  itk::SMSMTest::TemporaryFolder folder;
  itk::SMSMRenderOptions         options;
  options.width = 600;
  options.height = 240;
  options.background = { { 0.0, 0.0, 0.0 } };
  for (const bool reversed : { false, true })
  {
    const auto        image = MakeLeftBrightImage(reversed);
    const std::string png = folder.File(reversed ? "reversed.png" : "plain.png");
    ASSERT_NO_THROW(itk::RenderSMSMSlices(image, nullptr, nullptr, png, options));
    const auto picture = ReadPNG(png);
    // Panels: three slots of 200 pixels; sample the middle rows of the axial and coronal panels, away from the
    // letters at the edges.
    for (const int slot : { 0, 1 })
    {
      const int    x0 = slot * 200;
      const double left = MeanGrey(picture, x0 + 30, x0 + 90, 100, 140);
      const double right = MeanGrey(picture, x0 + 110, x0 + 170, 100, 140);
      EXPECT_LT(left, 60.0) << (reversed ? "reversed, " : "plain, ") << "slot " << slot;
      EXPECT_GT(right, 200.0) << (reversed ? "reversed, " : "plain, ") << "slot " << slot;
    }
  }
}

TEST(SMSMRendering, MosaicSpreadsSlicesThroughTheStructureAndReportsDice)
{
  itk::SMSMTest::TemporaryFolder folder;
  const FloatImageType::Pointer  image = MakeBallImage();
  const MaskType::Pointer        segmentation = MakeBallMask(image, 0.0, 8.0);
  const MaskType::Pointer        reference = MakeBallMask(image, 3.0, 7.0);
  // The Dice of the two masks, counted here.
  std::size_t       a = 0;
  std::size_t       b = 0;
  std::size_t       both = 0;
  const std::size_t n = image->GetLargestPossibleRegion().GetNumberOfPixels();
  for (std::size_t i = 0; i < n; ++i)
  {
    a += segmentation->GetBufferPointer()[i];
    b += reference->GetBufferPointer()[i];
    both += segmentation->GetBufferPointer()[i] && reference->GetBufferPointer()[i];
  }
  itk::SMSMRenderOptions options;
  options.width = 900;
  options.height = 700;
  options.slices = 5;
  const std::string       png = folder.File("mosaic.png");
  itk::SMSMSliceRendering drawn;
  ASSERT_NO_THROW(drawn = itk::RenderSMSMSlices(image, segmentation, reference, png, options));
  EXPECT_NEAR(drawn.dice, 2.0 * both / static_cast<double>(a + b), 1e-12);
  EXPECT_TRUE(drawn.zoomed);
  // The structure spans x in [-8, 10] mm and y, z in [-8, 8] mm: five slices per view inside it, in order.
  const double       lower[3] = { -8.0, -8.0, -8.0 };
  const double       upper[3] = { 10.0, 8.0, 8.0 };
  const unsigned int fixedAxis[3] = { 2, 1, 0 };
  for (unsigned int v = 0; v < 3; ++v)
  {
    ASSERT_EQ(drawn.slicePositions[v].size(), 5u);
    for (unsigned int k = 0; k < 5; ++k)
    {
      EXPECT_GT(drawn.slicePositions[v][k], lower[fixedAxis[v]] - 1.0);
      EXPECT_LT(drawn.slicePositions[v][k], upper[fixedAxis[v]] + 1.0);
      if (k > 0)
      {
        EXPECT_GT(drawn.slicePositions[v][k], drawn.slicePositions[v][k - 1]);
      }
    }
  }
  const auto picture = ReadPNG(png);
  EXPECT_GT(CountColour(picture, 0, 220, 0), 15u * 100u);
  EXPECT_GT(CountColour(picture, 230, 0, 230), 15u * 100u);

  // Zoomed to a small structure (6 mm and 10 mm margins), the picture is finer than the whole image (32 mm
  // across); zoomed to a large one, it stays within the image.
  const MaskType::Pointer small = MakeBallMask(image, 0.0, 3.0);
  const auto              zoomed = itk::RenderSMSMSlices(image, small, nullptr, png, options);
  options.zoom = false;
  itk::SMSMSliceRendering whole;
  ASSERT_NO_THROW(whole = itk::RenderSMSMSlices(image, small, nullptr, png, options));
  EXPECT_FALSE(whole.zoomed);
  EXPECT_LT(zoomed.millimetresPerPixel, 0.9 * whole.millimetresPerPixel);
  EXPECT_LE(drawn.millimetresPerPixel, whole.millimetresPerPixel + 1e-12);
  // Without a reference there is no Dice.
  EXPECT_LT(itk::RenderSMSMSlices(image, segmentation, nullptr, png, options).dice, 0.0);
}

TEST(SMSMRendering, SlicesRejectBadInput)
{
  itk::SMSMTest::TemporaryFolder folder;
  itk::SMSMRenderOptions         options;
  EXPECT_THROW(itk::RenderSMSMSlices(nullptr, nullptr, nullptr, folder.File("a.png"), options), itk::ExceptionObject);
  const FloatImageType::Pointer image = MakeBallImage();
  options.width = 4;
  EXPECT_THROW(itk::RenderSMSMSlices(image, nullptr, nullptr, folder.File("a.png"), options), itk::ExceptionObject);
  options.width = 300;
  EXPECT_THROW(itk::RenderSMSMSlices(image, nullptr, nullptr, folder.File("missing/a.png"), options),
               itk::ExceptionObject);
  for (const unsigned int slices : { 0u, itk::SMSMRenderOptions::MaximumSlices + 1 })
  {
    options.slices = slices;
    EXPECT_THROW(itk::RenderSMSMSlices(image, nullptr, nullptr, folder.File("a.png"), options), itk::ExceptionObject);
  }
}

TEST(SMSMRendering, ModelWithoutDisplayThrowsInsteadOfAborting)
{
  ScopedNoDisplay                noDisplay;
  itk::SMSMTest::TemporaryFolder folder;
  const auto                     model = itk::SMSMTest::MakeOctahedronModel();
  std::string                    why;
  EXPECT_FALSE(itk::SMSMRenderingDisplayAvailable(&why));
  std::cout << "reason: " << why << std::endl;
  try
  {
    itk::RenderSMSMModel(*model, folder.File("model.png"), itk::SMSMRenderOptions());
    ADD_FAILURE() << "no exception without a display";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string what = e.GetDescription();
    std::cout << what << std::endl;
    EXPECT_NE(what.find("no X display"), std::string::npos);
    EXPECT_NE(what.find("xvfb-run"), std::string::npos);
  }
  EXPECT_FALSE(itksys::SystemTools::FileExists(folder.File("model.png")));
}

// Runs only with a display; ModelRendersUnderVirtualDisplay runs it under xvfb-run when there is none.
TEST(SMSMRendering, ModelRendersWithDisplay)
{
  std::string why;
  if (!itk::SMSMRenderingDisplayAvailable(&why))
  {
    GTEST_SKIP() << "no X display (" << why << "); ModelRendersUnderVirtualDisplay runs this test under xvfb-run";
  }
  itk::SMSMTest::TemporaryFolder folder;
  const auto                     model = itk::SMSMTest::MakeOctahedronModel();
  struct Case
  {
    std::string  view;
    unsigned int width;
    unsigned int height;
  };
  for (const Case & c : { Case{ "iso", 320, 240 }, Case{ "front", 200, 300 }, Case{ "top", 256, 256 } })
  {
    itk::SMSMRenderOptions options;
    options.view = c.view;
    options.width = c.width;
    options.height = c.height;
    options.title = "octahedron " + c.view;
    const std::string png = folder.File("model-" + c.view + ".png");
    ASSERT_NO_THROW(itk::RenderSMSMModel(*model, png, options)) << c.view;
    const auto picture = ReadPNG(png);
    const auto size = picture->GetLargestPossibleRegion().GetSize();
    EXPECT_EQ(size[0], c.width);
    EXPECT_EQ(size[1], c.height);
    const std::size_t drawn =
      CountDifferentPixels(picture, itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255)));
    std::cout << c.view << " " << c.width << "x" << c.height << ": " << drawn << " non-background pixels" << std::endl;
    EXPECT_GT(drawn, c.width * c.height / 20);
    EXPECT_LT(drawn, c.width * c.height);
  }
  // A black background, turned view.
  itk::SMSMRenderOptions options;
  options.width = 160;
  options.height = 120;
  options.background = { { 0.0, 0.0, 0.0 } };
  options.azimuth = 30.0;
  options.elevation = -20.0;
  ASSERT_NO_THROW(itk::RenderSMSMModel(*model, folder.File("black.png"), options));
  const auto black = ReadPNG(folder.File("black.png"));
  EXPECT_GT(CountDifferentPixels(black, itk::RGBPixel<unsigned char>(static_cast<unsigned char>(0))), 160u * 120u / 20);
  options.view = "diagonal";
  EXPECT_THROW(itk::RenderSMSMModel(*model, folder.File("bad.png"), options), itk::ExceptionObject);
}

/** A UV sphere of radius 50 mm as one surface group: rings x segments masses, two triangles per quad, an edge spring
 * per mesh edge; anchored. */
itk::StableMassSpringModel::Pointer
MakeSphereModel(unsigned int rings, unsigned int segments)
{
  using ModelType = itk::StableMassSpringModel;
  auto                   model = ModelType::New();
  ModelType::SensorGroup group;
  group.name = "sphere";
  group.kind = ModelType::GroupKind::Surface;
  const auto g = model->AddGroup(group);
  for (unsigned int r = 0; r < rings; ++r)
  {
    const double theta = itk::Math::pi * (r + 0.5) / rings;
    for (unsigned int s = 0; s < segments; ++s)
    {
      const double    phi = 2.0 * itk::Math::pi * s / segments;
      ModelType::Mass m;
      m.position[0] = 50.0 * std::sin(theta) * std::cos(phi);
      m.position[1] = 50.0 * std::sin(theta) * std::sin(phi);
      m.position[2] = 50.0 * std::cos(theta);
      m.group = g;
      m.sensorKind = ModelType::SensorKind::Contour;
      model->AddMass(m);
    }
  }
  const auto id = [segments](unsigned int r, unsigned int s) {
    return static_cast<ModelType::MassIndexType>(r * segments + s % segments);
  };
  for (unsigned int r = 0; r + 1 < rings; ++r)
  {
    for (unsigned int s = 0; s < segments; ++s)
    {
      model->AddFace(id(r, s), id(r + 1, s), id(r + 1, s + 1));
      model->AddFace(id(r, s), id(r + 1, s + 1), id(r, s + 1));
      model->AddSpring(id(r, s), id(r + 1, s));
      model->AddSpring(id(r, s), id(r, s + 1));
      model->AddSpring(id(r, s), id(r + 1, s + 1));
    }
  }
  model->Anchor();
  return model;
}

// Runs only with a display; ModelRendersUnderVirtualDisplay runs it under xvfb-run when there is none.
TEST(SMSMRendering, LargeModelRendersWithDisplay)
{
  std::string why;
  if (!itk::SMSMRenderingDisplayAvailable(&why))
  {
    GTEST_SKIP() << "no X display (" << why << "); ModelRendersUnderVirtualDisplay runs this test under xvfb-run";
  }
  itk::SMSMTest::TemporaryFolder folder;
  // 400 x 300 = 120,000 masses and 239,400 triangles: beyond both limits.
  const auto model = MakeSphereModel(400, 300);
  ASSERT_GT(model->GetNumberOfMasses(), itk::SMSMMassGlyphLimit);
  ASSERT_GT(model->GetNumberOfFaces(), itk::SMSMDisplayTriangleLimit);
  itk::SMSMRenderOptions options;
  options.width = 300;
  options.height = 300;
  options.view = "front";
  const itk::SMSMSurfaceRendering full = itk::RenderSMSMModel(*model, folder.File("full.png"), options);
  EXPECT_FALSE(full.massGlyphs);
  EXPECT_EQ(full.triangles, model->GetNumberOfFaces());
  // Bins of two pixels: a sphere seen whole in 300 pixels keeps some thousands of triangles.
  EXPECT_LT(full.drawnTriangles, full.triangles / 4);
  EXPECT_GT(full.drawnTriangles, 2000u);
  options.surfaceOnly = true;
  const itk::SMSMSurfaceRendering surface = itk::RenderSMSMModel(*model, folder.File("surface.png"), options);
  EXPECT_EQ(surface.drawnTriangles, full.drawnTriangles);
  // The sphere fills a disc about the centre: every pixel near the centre is drawn, the corners are background.
  const auto  picture = ReadPNG(folder.File("surface.png"));
  const auto  white = itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255));
  std::size_t centre = 0;
  std::size_t corners = 0;
  for (unsigned int y = 0; y < 300; ++y)
  {
    for (unsigned int x = 0; x < 300; ++x)
    {
      itk::SMSMTest::RGBImageType::IndexType index{ { x, y } };
      const auto &                           p = picture->GetPixel(index);
      const bool                             drawn = p != white;
      const double                           r = std::hypot(x - 149.5, y - 149.5);
      centre += r < 60.0 && drawn;
      // The top corners (the orientation letters lie at the middle of the edges, the legend at the bottom left).
      corners += (x < 40 || x >= 260) && y < 40 && drawn;
    }
  }
  std::cout << "drawn " << full.drawnTriangles << " of " << full.triangles << " triangles; centre " << centre
            << ", corners " << corners << std::endl;
  EXPECT_GT(centre, static_cast<std::size_t>(0.95 * itk::Math::pi * 60 * 60));
  EXPECT_EQ(corners, 0u);
}

TEST(SMSMRendering, ModelRendersUnderVirtualDisplay)
{
  if (itk::SMSMRenderingDisplayAvailable())
  {
    GTEST_SKIP() << "a display is available: ModelRendersWithDisplay renders directly";
  }
  if (!itk::SMSMTest::ProgramInPath("xvfb-run"))
  {
    GTEST_SKIP() << "neither an X display nor xvfb-run (Debian package xvfb) is available: cannot test rendering";
  }
  itk::SMSMTest::TemporaryFolder folder;
  char                           self[4096] = { 0 };
  ASSERT_GT(::readlink("/proc/self/exe", self, sizeof(self) - 1), 0);
  const auto result = itk::SMSMTest::RunCommand(std::string("xvfb-run -a -s '-screen 0 1280x1024x24' '") + self +
                                                  "' --gtest_filter='SMSMRendering.*ModelRendersWithDisplay'",
                                                folder.Path());
  std::cout << result.output << std::endl;
  EXPECT_EQ(result.exitCode, 0);
  EXPECT_NE(result.output.find("[  PASSED  ] 2 tests"), std::string::npos);
  EXPECT_EQ(result.output.find("SKIPPED"), std::string::npos);
}
