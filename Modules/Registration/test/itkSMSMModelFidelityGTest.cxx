/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The object thickness (3 V / A over voxel faces), the fidelity of a rest surface (Dice against its sample), the
// image blocks they read, and the generator's automatic detail that uses both.
#include "detail/itkSMSMImageBlock.h"
#include "itkSMSMModelFidelity.h"
#include "itkStableMassSpringModelGenerator.h"

#include "itkSMSMTestModels.h"
#include "smsmTestShapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

namespace
{
using ModelType = itk::StableMassSpringModel;
using smsmTest::FloatImageType;
using smsmTest::LabelImageType;
using smsmTest::PointType;
using GeneratorType = itk::StableMassSpringModelGenerator<LabelImageType, FloatImageType>;

itk::SMSMImageBlock
WholeBlock(const LabelImageType * image)
{
  const itk::SMSMVector3 far{ 1e6, 1e6, 1e6 };
  return itk::SMSMExtractImageBlock(image, { -1e6, -1e6, -1e6 }, far, 0.0);
}

/** A voxelised ball (label 1) on a cubic grid. */
LabelImageType::Pointer
Ball(const PointType & centre, double radius, double spacing, double halfExtent)
{
  auto image = smsmTest::MakeImageAround(centre, { halfExtent, halfExtent, halfExtent }, { spacing, spacing, spacing });
  smsmTest::Voxelise(image,
                     [&](const PointType & p) -> unsigned char { return p.EuclideanDistanceTo(centre) <= radius; });
  return image;
}

/** Volume of the intersection of two balls of radius r whose centres are d apart, over the volume of one: the Dice
 * coefficient of the two balls. */
double
TwoBallDice(double r, double d)
{
  if (d >= 2.0 * r)
  {
    return 0.0;
  }
  const double lens = itk::Math::pi * (4.0 * r + d) * (2.0 * r - d) * (2.0 * r - d) / 12.0;
  return lens / (4.0 / 3.0 * itk::Math::pi * r * r * r);
}

ModelType::Pointer
Translated(const ModelType * model, double dx)
{
  auto copy = ModelType::New();
  copy->DeepCopy(model);
  for (ModelType::Mass & m : copy->GetMasses())
  {
    m.position[0] += dx;
  }
  return copy;
}
} // namespace

TEST(SMSMObjectThickness, DigitalBallIsTwoThirdsOfItsRadius)
{
  // A ball's voxel faces overestimate its area by 3/2 (the mean of |n_x| + |n_y| + |n_z| over the sphere), so
  // 3 V / A_voxelfaces = 3 (4/3 pi R^3) / (3/2 4 pi R^2) = 2 R / 3.
  constexpr double R = 10.0;
  const auto       ball = Ball(smsmTest::MakePoint(0.1, -0.2, 0.3), R, 0.5, 12.0);
  const double     t = itk::SMSMObjectThickness(WholeBlock(ball), 1);
  std::cout << "ball R " << R << ": thickness " << t << " (2R/3 = " << 2.0 * R / 3.0 << ")" << std::endl;
  EXPECT_NEAR(t, 2.0 * R / 3.0, 0.06 * 2.0 * R / 3.0);
  // Another label of the same block: nothing.
  EXPECT_EQ(itk::SMSMObjectThickness(WholeBlock(ball), 2), 0.0);
}

TEST(SMSMObjectThickness, AxisAlignedPlateIsOneAndAHalfTimesItsThickness)
{
  // An axis-aligned plate's voxel faces are exactly its true faces (no staircase), so the voxel-face area has no
  // 3/2 overestimate and 3 V / A = 3 n^2 t / (2 n^2 + 4 n t), which tends to 1.5 t for large n. (The class
  // comment's "the thickness of a plate" holds only on average over the plate's orientations.)
  for (const double zSpacing : { 1.0, 0.5, 0.25 })
  {
    constexpr double n = 100.0; // mm
    constexpr double t = 2.0;   // mm
    auto             image =
      smsmTest::MakeImage<LabelImageType>({ 104, 104, static_cast<unsigned int>(std::lround(6.0 / zSpacing)) },
                                          { 1.0, 1.0, zSpacing },
                                          smsmTest::MakePoint(0, 0, 0),
                                          smsmTest::DirectionType::GetIdentity());
    const std::size_t voxels = smsmTest::Voxelise(image, [&](const PointType & p) -> unsigned char {
      return p[0] >= 2.0 && p[0] < 2.0 + n && p[1] >= 2.0 && p[1] < 2.0 + n && p[2] >= 2.0 && p[2] < 2.0 + t - 1e-9;
    });
    ASSERT_EQ(voxels, static_cast<std::size_t>(n * n * t / zSpacing));
    const double thickness = itk::SMSMObjectThickness(WholeBlock(image), 1);
    std::cout << "plate " << n << " x " << n << " x " << t << " (z spacing " << zSpacing << "): thickness " << thickness
              << std::endl;
    EXPECT_NEAR(thickness, 3.0 * n * n * t / (2.0 * n * n + 4.0 * n * t), 1e-9);
    EXPECT_NEAR(thickness, 1.5 * t, 0.05 * 1.5 * t);
  }
}

TEST(SMSMObjectThickness, BlockEdgesAndEmptyObjects)
{
  // An object filling the whole block: its faces on the block's edge count (4 x 4 x 4 mm: V 64, A 96).
  auto image = smsmTest::MakeImage<LabelImageType>(
    { 4, 4, 4 }, { 1.0, 1.0, 1.0 }, smsmTest::MakePoint(0, 0, 0), smsmTest::DirectionType::GetIdentity());
  image->FillBuffer(3);
  EXPECT_DOUBLE_EQ(itk::SMSMObjectThickness(WholeBlock(image), 3), 2.0);
  // One voxel of 1 x 2 x 3 mm: V 6, A 2 (2 + 3 + 6) = 22.
  auto voxel = smsmTest::MakeImage<LabelImageType>(
    { 3, 3, 3 }, { 1.0, 2.0, 3.0 }, smsmTest::MakePoint(0, 0, 0), smsmTest::DirectionType::GetIdentity());
  voxel->SetPixel({ { 1, 1, 1 } }, 1);
  EXPECT_DOUBLE_EQ(itk::SMSMObjectThickness(WholeBlock(voxel), 1), 18.0 / 22.0);
  EXPECT_EQ(itk::SMSMObjectThickness(WholeBlock(voxel), 5), 0.0);
  EXPECT_EQ(itk::SMSMObjectThickness(itk::SMSMImageBlock{}, 1), 0.0);
}

TEST(SMSMModelFidelity, GeneratedBallAndItsTranslation)
{
  constexpr double R = 8.0;
  const PointType  centre = smsmTest::MakePoint(0.2, 0.1, -0.3);
  const auto       ball = Ball(centre, R, 0.5, 14.0);
  auto             generator = GeneratorType::New();
  generator->SetSegmentation(ball);
  generator->Update();
  const ModelType * model = generator->GetOutput();
  const auto        block = WholeBlock(ball);
  const double      own = itk::SMSMModelFidelity(*model, block, 1);
  std::cout << "ball R " << R << ": " << model->GetNumberOfFaces() << " faces, fidelity " << own
            << " (generator: " << generator->GetFidelity() << ")" << std::endl;
  EXPECT_GT(own, 0.95);
  EXPECT_NEAR(own, generator->GetFidelity(), 0.01);
  EXPECT_LE(own, 1.0);

  // Translated by 3 mm: about the Dice of two balls 3 mm apart.
  const double expected = TwoBallDice(R, 3.0);
  const double shifted = itk::SMSMModelFidelity(*Translated(model, 3.0), block, 1);
  std::cout << "translated by 3 mm: " << shifted << " (two balls: " << expected << ")" << std::endl;
  EXPECT_NEAR(expected, 0.722, 0.001);
  EXPECT_NEAR(shifted, expected, 0.05);
  EXPECT_LT(shifted, own - 0.2);
  // Fully outside the object: 0.
  EXPECT_NEAR(itk::SMSMModelFidelity(*Translated(model, 2.0 * R + 4.0), block, 1), 0.0, 1e-12);
  // The wrong label: 0.
  EXPECT_EQ(itk::SMSMModelFidelity(*model, block, 2), 0.0);
  // Refinement rounds: all give about the same for a fine surface.
  for (unsigned int levels = 0; levels <= 3; ++levels)
  {
    EXPECT_GT(itk::SMSMModelFidelity(*model, block, 1, levels), 0.93) << levels << " rounds";
  }
}

TEST(SMSMModelFidelity, InvalidInputsThrow)
{
  const auto model = itk::SMSMTest::MakeOctahedronModel(5.0, itk::SMSMTest::Point3(0, 0, 0));
  const auto ball = Ball(smsmTest::MakePoint(0, 0, 0), 5.0, 1.0, 8.0);
  EXPECT_THROW(itk::SMSMModelFidelity(*model, itk::SMSMImageBlock{}, 1), itk::ExceptionObject);
  // The octahedron inscribed in the ball: its volume is (4/3 r^3) / (4/3 pi r^3) = 1/pi of the ball's.
  const double dice = itk::SMSMModelFidelity(*model, WholeBlock(ball), 1, 0);
  std::cout << "octahedron in its ball: " << dice << " (about 2 / (1 + pi) = " << 2.0 / (1.0 + itk::Math::pi) << ")"
            << std::endl;
  EXPECT_NEAR(dice, 2.0 / (1.0 + itk::Math::pi), 0.08);
  // Documented: a model without faces throws.
  auto            faceless = ModelType::New();
  ModelType::Mass m;
  faceless->AddMass(m);
  EXPECT_THROW(itk::SMSMModelFidelity(*faceless, WholeBlock(ball), 1), itk::ExceptionObject);
}

TEST(SMSMModelFidelity, GeneratorKeepsSmallStructuresFaithful)
{
  // An ellipsoid with semi-axes 3, 2, 1.5 mm on a 0.5 mm grid, default parameters: the automatic detail must
  // follow the object (sensor spacing from the thickness, well below the 8 mm cap) and refine the surface until
  // its rest shape reaches a Dice of 0.95.
  const PointType             centre = smsmTest::MakePoint(0.1, -0.15, 0.05);
  const std::array<double, 3> semiAxes{ 3.0, 2.0, 1.5 };
  auto                        image = smsmTest::MakeImageAround(centre, { 6.0, 5.0, 4.5 }, { 0.5, 0.5, 0.5 });
  const std::size_t           voxels = smsmTest::Voxelise(
    image, [&](const PointType & p) -> unsigned char { return smsmTest::InEllipsoid(p, centre, semiAxes); });
  ASSERT_NEAR(static_cast<double>(voxels) * 0.125, smsmTest::EllipsoidVolume(semiAxes), 3.0);
  auto generator = GeneratorType::New();
  generator->SetSegmentation(image);
  generator->Update();
  const ModelType * model = generator->GetOutput();
  const double      thickness = generator->GetObjectThickness();
  std::cout << "ellipsoid 3 x 2 x 1.5: thickness " << thickness << " mm, sensor spacing "
            << generator->GetEffectiveSensorSpacing() << " mm, surface edge "
            << generator->GetEffectiveSurfaceEdgeLength() << " mm, fidelity " << generator->GetFidelity() << ", "
            << model->GetNumberOfMasses() << " masses, " << model->GetNumberOfFaces() << " faces" << std::endl;
  EXPECT_GE(generator->GetFidelity(), 0.95);
  EXPECT_LT(generator->GetEffectiveSensorSpacing(), 8.0);
  // The rules of the class description: T = SMSMObjectThickness, spacing 2 T in [2 v, 8], edge 1.5 T in
  // [1.2 v, spacing] (or shorter after refinement).
  EXPECT_NEAR(thickness, itk::SMSMObjectThickness(WholeBlock(image), 1), 1e-9);
  EXPECT_DOUBLE_EQ(generator->GetEffectiveSensorSpacing(), std::clamp(2.0 * thickness, 1.0, 8.0));
  EXPECT_LE(generator->GetEffectiveSurfaceEdgeLength(), std::min(1.5 * thickness, 2.0 * thickness) + 1e-9);
  EXPECT_GE(generator->GetEffectiveSurfaceEdgeLength(), 0.6 - 1e-9);
  // The value stored in the model and the fidelity measured afresh agree with GetFidelity().
  EXPECT_NEAR(
    std::stod(model->GetGenerationParameters().at("generator.fidelity_dice")), generator->GetFidelity(), 1e-12);
  EXPECT_NEAR(itk::SMSMModelFidelity(*model, WholeBlock(image), 1), generator->GetFidelity(), 0.01);

  // An explicit coarse edge is kept as given, even though it is less faithful.
  auto coarse = GeneratorType::New();
  coarse->SetSegmentation(image);
  coarse->SetSurfaceEdgeLength(3.0);
  coarse->SetSensorSpacing(3.0);
  coarse->Update();
  std::cout << "explicit edge 3 mm: fidelity " << coarse->GetFidelity() << std::endl;
  EXPECT_EQ(coarse->GetEffectiveSurfaceEdgeLength(), 3.0);
  EXPECT_EQ(coarse->GetEffectiveSensorSpacing(), 3.0);
  EXPECT_LT(coarse->GetFidelity(), generator->GetFidelity());
}

TEST(SMSMImageBlock, ExtractAndInterquartileRange)
{
  // Values = linear index on a 10^3 grid, spacing 1, origin 0.
  auto image = smsmTest::MakeImage<FloatImageType>(
    { 10, 10, 10 }, { 1.0, 1.0, 1.0 }, smsmTest::MakePoint(0, 0, 0), smsmTest::DirectionType::GetIdentity());
  for (unsigned int v = 0; v < 1000; ++v)
  {
    image->GetBufferPointer()[v] = static_cast<float>(v);
  }
  // Box [2, 4]: indices 1-5 (one voxel beyond the box's floor and ceiling).
  const itk::SMSMImageBlock block = itk::SMSMExtractImageBlock(image.GetPointer(), { 2, 2, 2 }, { 4, 4, 4 }, 0.0);
  ASSERT_EQ(block.size[0], 5u);
  ASSERT_EQ(block.size[1], 5u);
  ASSERT_EQ(block.size[2], 5u);
  EXPECT_EQ(block.origin[0], 1.0);
  EXPECT_EQ(block.values.front(), 111.0f);
  EXPECT_EQ(block.values.back(), 555.0f);
  EXPECT_EQ(block.values[1 + 5 * (2 + 5 * 3)], 1.0f * (2 + 10 * (3 + 10 * 4)));
  // A margin of 1.5 mm grows it; the image's edge clips it.
  const itk::SMSMImageBlock grown = itk::SMSMExtractImageBlock(image.GetPointer(), { 2, 2, 2 }, { 4, 4, 4 }, 1.5);
  EXPECT_EQ(grown.size[0], 8u); // floor(0.5) - 1 = -1 -> 0 .. ceil(5.5) + 1 = 7
  EXPECT_EQ(grown.origin[0], 0.0);
  // Far outside: empty.
  EXPECT_TRUE(itk::SMSMExtractImageBlock(image.GetPointer(), { 50, 50, 50 }, { 60, 60, 60 }, 0.0).IsEmpty());
  EXPECT_TRUE(itk::SMSMExtractImageBlock(image.GetPointer(), { -1e300, 0, 0 }, { -1e299, 1, 1 }, 0.0).IsEmpty());
  // Spacing and physical-to-index of an anisotropic, rotated grid.
  auto rotated = smsmTest::MakeImage<FloatImageType>(
    { 4, 4, 4 }, { 0.5, 1.0, 2.0 }, smsmTest::MakePoint(0, 0, 0), smsmTest::RotationMatrix(0, 0, 90));
  const itk::SMSMImageBlock r = itk::SMSMExtractImageBlock(rotated.GetPointer(), { -10, -10, -10 }, { 10, 10, 10 }, 0);
  EXPECT_EQ(r.size[0], 4u);
  EXPECT_EQ(r.spacing[0], 0.5);
  EXPECT_EQ(r.spacing[2], 2.0);
  // Grid axis 0 points along world y: a physical offset of +1 mm in y is +2 index steps along axis 0.
  EXPECT_NEAR(r.physicalToIndex[1], 2.0, 1e-12);
  EXPECT_NEAR(r.physicalToIndex[0], 0.0, 1e-12);

  // Interquartile range of 0..999: the 0.75 and 0.25 quantiles at positions floor(q (n - 1)).
  const itk::SMSMImageBlock all = itk::SMSMExtractImageBlock(image.GetPointer(), { -5, -5, -5 }, { 20, 20, 20 }, 0);
  ASSERT_EQ(all.values.size(), 1000u);
  EXPECT_EQ(itk::SMSMInterquartileRange(all), 749.0 - 249.0);
  EXPECT_EQ(itk::SMSMInterquartileRange(itk::SMSMImageBlock{}), 0.0);
  // Gain invariance: the range scales with the intensities.
  itk::SMSMImageBlock scaled = all;
  for (float & v : scaled.values)
  {
    v = 3.0f * v + 7.0f;
  }
  EXPECT_EQ(itk::SMSMInterquartileRange(scaled), 3.0 * 500.0);
}
