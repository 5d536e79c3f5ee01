/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMSegmentationMetrics.h"

#include "itkEuler3DTransform.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkLabelOverlapMeasuresImageFilter.h"

#include "gtest/gtest.h"

#include <algorithm>
#include <functional>
#include <string>
#include <cmath>
#include <iostream>

namespace
{
using MaskType = itk::Image<unsigned char, 3>;

/** A grid of the given size and spacing, origin (-size*spacing/2) rotated by `direction`. */
MaskType::Pointer
MakeGrid(unsigned int n, const MaskType::SpacingType & spacing, const MaskType::DirectionType & direction)
{
  auto               image = MaskType::New();
  MaskType::SizeType size;
  size.Fill(n);
  image->SetRegions(MaskType::RegionType(size));
  image->SetSpacing(spacing);
  image->SetDirection(direction);
  MaskType::PointType origin;
  for (unsigned int d = 0; d < 3; ++d)
  {
    origin[d] = 0.0;
  }
  image->SetOrigin(origin);
  // Centre the grid on the world origin, whatever the direction.
  MaskType::IndexType centre;
  centre.Fill(static_cast<itk::IndexValueType>(n / 2));
  MaskType::PointType c;
  image->TransformIndexToPhysicalPoint(centre, c);
  for (unsigned int d = 0; d < 3; ++d)
  {
    origin[d] = -c[d];
  }
  image->SetOrigin(origin);
  image->Allocate(true);
  return image;
}

MaskType::DirectionType
Identity()
{
  MaskType::DirectionType d;
  d.SetIdentity();
  return d;
}

MaskType::SpacingType
Isotropic(double s)
{
  MaskType::SpacingType spacing;
  spacing.Fill(s);
  return spacing;
}

/** Sets the voxels whose centre lies within `radius` mm of `centre` (physical space). */
void
PaintSphere(MaskType * image, const itk::Point<double, 3> & centre, double radius)
{
  itk::ImageRegionIteratorWithIndex<MaskType> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    MaskType::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    if (p.EuclideanDistanceTo(centre) <= radius)
    {
      it.Set(1);
    }
  }
}

itk::Point<double, 3>
At(double x, double y, double z)
{
  itk::Point<double, 3> p;
  p[0] = x;
  p[1] = y;
  p[2] = z;
  return p;
}

double
SphereVolume(double r)
{
  return 4.0 / 3.0 * itk::Math::pi * r * r * r;
}

/** Volume of the intersection of two spheres of radii r1, r2 whose centres are d apart. */
double
LensVolume(double r1, double r2, double d)
{
  if (d >= r1 + r2)
  {
    return 0.0;
  }
  if (d <= std::abs(r1 - r2))
  {
    return SphereVolume(std::min(r1, r2));
  }
  return itk::Math::pi * (r1 + r2 - d) * (r1 + r2 - d) *
         (d * d + 2.0 * d * r2 - 3.0 * r2 * r2 + 2.0 * d * r1 + 6.0 * r1 * r2 - 3.0 * r1 * r1) / (12.0 * d);
}
} // namespace

TEST(SMSMSegmentationMetrics, IdenticalImagesGiveDiceOneAndZeroDistances)
{
  auto a = MakeGrid(32, Isotropic(1.0), Identity());
  PaintSphere(a, At(0, 0, 0), 9.0);
  const itk::SMSMSegmentationMetrics m = itk::ComputeSMSMSegmentationMetrics(a, a);
  std::cout << m << std::endl;
  EXPECT_DOUBLE_EQ(m.dice, 1.0);
  EXPECT_DOUBLE_EQ(m.jaccard, 1.0);
  EXPECT_EQ(m.hausdorff, 0.0);
  EXPECT_EQ(m.hausdorff95, 0.0);
  EXPECT_EQ(m.meanSurfaceDistance, 0.0);
  EXPECT_EQ(m.referenceVoxels, m.segmentationVoxels);
  EXPECT_GT(m.referenceVoxels, 0u);
}

TEST(SMSMSegmentationMetrics, OverlappingSpheresMatchAnalyticDice)
{
  // Partly overlapping spheres: r1 = 10, r2 = 8, centres 6 mm apart.
  const double r1 = 10.0;
  const double r2 = 8.0;
  const double d = 6.0;
  auto         ref = MakeGrid(48, Isotropic(1.0), Identity());
  auto         seg = MakeGrid(48, Isotropic(1.0), Identity());
  PaintSphere(ref, At(0.3, -0.2, 0.1), r1);
  PaintSphere(seg, At(0.3 + d, -0.2, 0.1), r2);
  const itk::SMSMSegmentationMetrics m = itk::ComputeSMSMSegmentationMetrics(ref, seg);
  const double                       lens = LensVolume(r1, r2, d);
  const double                       dice = 2.0 * lens / (SphereVolume(r1) + SphereVolume(r2));
  const double                       jaccard = lens / (SphereVolume(r1) + SphereVolume(r2) - lens);
  std::cout << m << "\nanalytic Dice " << dice << ", Jaccard " << jaccard << std::endl;
  EXPECT_NEAR(m.dice, dice, 0.015 * dice);
  EXPECT_NEAR(m.jaccard, jaccard, 0.02 * jaccard);
  EXPECT_NEAR(m.referenceVoxels, SphereVolume(r1), 0.02 * SphereVolume(r1));
  // Farthest point of sphere 2's surface from sphere 1's surface: the pole at +x, d + r2 - r1 = 4 mm outside
  // sphere 1; farthest of sphere 1's from sphere 2's: the pole at -x, d + r1 - r2 = 8 mm.
  EXPECT_NEAR(m.hausdorff, d + r1 - r2, 1.0);

  // Cross-check the overlap against ITK's LabelOverlapMeasuresImageFilter.
  using OverlapType = itk::LabelOverlapMeasuresImageFilter<MaskType>;
  auto overlap = OverlapType::New();
  overlap->SetSourceImage(seg);
  overlap->SetTargetImage(ref);
  overlap->Update();
  std::cout << "ITK Dice " << overlap->GetDiceCoefficient(1) << ", Jaccard " << overlap->GetJaccardCoefficient(1)
            << std::endl;
  EXPECT_NEAR(m.dice, overlap->GetDiceCoefficient(1), 1e-9);
  EXPECT_NEAR(m.jaccard, overlap->GetJaccardCoefficient(1), 1e-9);
}

TEST(SMSMSegmentationMetrics, NestedSpheresGiveKnownHausdorff)
{
  // Sphere 2 lies inside sphere 1: the surface distances run from r1 - r2 - d to r1 - r2 + d; the
  // Hausdorff distance is |r1 - r2| + d.
  const double r1 = 12.0;
  const double r2 = 8.0;
  const double d = 2.0;
  auto         ref = MakeGrid(40, Isotropic(1.0), Identity());
  auto         seg = MakeGrid(40, Isotropic(1.0), Identity());
  PaintSphere(ref, At(0, 0, 0), r1);
  PaintSphere(seg, At(d, 0, 0), r2);
  const itk::SMSMSegmentationMetrics m = itk::ComputeSMSMSegmentationMetrics(ref, seg);
  std::cout << m << std::endl;
  EXPECT_NEAR(m.hausdorff, r1 - r2 + d, 1.0);
  EXPECT_LE(m.hausdorff95, m.hausdorff);
  EXPECT_GT(m.hausdorff95, r1 - r2 - 1.0);
  EXPECT_GT(m.meanSurfaceDistance, r1 - r2 - d - 1.0);
  EXPECT_LT(m.meanSurfaceDistance, r1 - r2 + d);
  EXPECT_NEAR(m.dice, 2.0 * SphereVolume(r2) / (SphereVolume(r1) + SphereVolume(r2)), 0.02);
}

TEST(SMSMSegmentationMetrics, ConcentricSpheresOnAnObliqueAnisotropicGrid)
{
  // Concentric spheres: every surface distance is r1 - r2, in physical mm, whatever the grid.
  const double          r1 = 10.0;
  const double          r2 = 6.0;
  MaskType::SpacingType spacing;
  spacing[0] = 0.8;
  spacing[1] = 1.0;
  spacing[2] = 1.25;
  itk::Euler3DTransform<double>::Pointer rotation = itk::Euler3DTransform<double>::New();
  rotation->SetRotation(0.3, -0.5, 0.7);
  MaskType::DirectionType direction;
  direction = rotation->GetMatrix();
  auto ref = MakeGrid(36, spacing, direction);
  auto seg = MakeGrid(36, spacing, direction);
  PaintSphere(ref, At(0.2, 0.1, -0.3), r1);
  PaintSphere(seg, At(0.2, 0.1, -0.3), r2);
  const itk::SMSMSegmentationMetrics m = itk::ComputeSMSMSegmentationMetrics(ref, seg);
  std::cout << m << std::endl;
  EXPECT_NEAR(m.hausdorff, r1 - r2, 1.25);
  EXPECT_NEAR(m.hausdorff95, r1 - r2, 1.0);
  EXPECT_NEAR(m.meanSurfaceDistance, r1 - r2, 0.6);
  const double dice = 2.0 * SphereVolume(r2) / (SphereVolume(r1) + SphereVolume(r2));
  std::cout << "analytic Dice " << dice << std::endl;
  EXPECT_NEAR(m.dice, dice, 0.02 * dice);
  // Symmetric: swapping the images changes nothing but the voxel counts' roles.
  const itk::SMSMSegmentationMetrics swapped = itk::ComputeSMSMSegmentationMetrics(seg, ref);
  EXPECT_DOUBLE_EQ(swapped.dice, m.dice);
  EXPECT_DOUBLE_EQ(swapped.hausdorff, m.hausdorff);
  EXPECT_DOUBLE_EQ(swapped.hausdorff95, m.hausdorff95);
  EXPECT_NEAR(swapped.meanSurfaceDistance, m.meanSurfaceDistance, 1e-9);
}

// Issue 17: two empty masks agree (Dice 1, distances 0); one empty mask against a non-empty one: Dice 0 and
// infinite distances.
TEST(SMSMSegmentationMetrics, TwoEmptyImagesAgreePerfectly)
{
  auto       empty = MakeGrid(16, Isotropic(1.0), Identity());
  auto       other = MakeGrid(16, Isotropic(1.0), Identity());
  const auto m = itk::ComputeSMSMSegmentationMetrics(empty, other);
  std::cout << m << std::endl;
  EXPECT_EQ(m.dice, 1.0);
  EXPECT_EQ(m.jaccard, 1.0);
  EXPECT_EQ(m.hausdorff, 0.0);
  EXPECT_EQ(m.hausdorff95, 0.0);
  EXPECT_EQ(m.meanSurfaceDistance, 0.0);
  EXPECT_EQ(m.referenceVoxels, 0u);
  EXPECT_EQ(m.segmentationVoxels, 0u);
}

TEST(SMSMSegmentationMetrics, OneEmptyImageGivesZeroDiceAndInfiniteDistances)
{
  auto full = MakeGrid(16, Isotropic(1.0), Identity());
  auto empty = MakeGrid(16, Isotropic(1.0), Identity());
  PaintSphere(full, At(0, 0, 0), 4.0);
  for (const auto & m :
       { itk::ComputeSMSMSegmentationMetrics(full, empty), itk::ComputeSMSMSegmentationMetrics(empty, full) })
  {
    std::cout << m << std::endl;
    EXPECT_EQ(m.dice, 0.0);
    EXPECT_EQ(m.jaccard, 0.0);
    EXPECT_TRUE(std::isinf(m.hausdorff) && m.hausdorff > 0);
    EXPECT_TRUE(std::isinf(m.hausdorff95));
    EXPECT_TRUE(std::isinf(m.meanSurfaceDistance));
  }
}

TEST(SMSMSegmentationMetrics, ObjectTouchingTheImageBorderHasABoundary)
{
  // A full image: its boundary is the image border, so identical full images give zero distances.
  auto full = MakeGrid(8, Isotropic(1.0), Identity());
  full->FillBuffer(1);
  const auto m = itk::ComputeSMSMSegmentationMetrics(full, full);
  EXPECT_EQ(m.hausdorff, 0.0);
  EXPECT_EQ(m.dice, 1.0);
}

TEST(SMSMSegmentationMetrics, DifferentGridsThrowNamingTheProperty)
{
  auto a = MakeGrid(16, Isotropic(1.0), Identity());
  PaintSphere(a, At(0, 0, 0), 4.0);
  auto expectThrow = [&a](MaskType * b, const std::string & property) {
    try
    {
      itk::ComputeSMSMSegmentationMetrics(a, b);
      ADD_FAILURE() << "no exception for a different " << property;
    }
    catch (const itk::ExceptionObject & e)
    {
      const std::string what = e.GetDescription();
      std::cout << what << std::endl;
      EXPECT_NE(what.find(property), std::string::npos) << what;
      EXPECT_NE(what.find("Resample"), std::string::npos) << what;
    }
  };
  auto size = MakeGrid(17, Isotropic(1.0), Identity());
  expectThrow(size, "voxels");
  auto spacing = MakeGrid(16, Isotropic(1.0), Identity());
  spacing->SetSpacing(Isotropic(1.1));
  expectThrow(spacing, "spacing");
  auto origin = MakeGrid(16, Isotropic(1.0), Identity());
  auto o = origin->GetOrigin();
  o[1] += 0.5;
  origin->SetOrigin(o);
  expectThrow(origin, "origin");
  auto                    direction = MakeGrid(16, Isotropic(1.0), Identity());
  MaskType::DirectionType flipped = Identity();
  flipped[0][0] = -1.0;
  direction->SetDirection(flipped);
  direction->SetOrigin(a->GetOrigin());
  expectThrow(direction, "direction");
  // A tiny difference (float rounding in a file header) is accepted.
  auto close = MakeGrid(16, Isotropic(1.0), Identity());
  auto co = close->GetOrigin();
  co[0] += 1e-6;
  close->SetOrigin(co);
  EXPECT_NO_THROW(itk::ComputeSMSMSegmentationMetrics(a, close));
  EXPECT_THROW(itk::ComputeSMSMSegmentationMetrics(nullptr, a.GetPointer()), itk::ExceptionObject);
}

TEST(SMSMSegmentationMetrics, NonZeroMaskMarksEveryNonZeroVoxel)
{
  using FloatImage = itk::Image<float, 3>;
  auto                  image = FloatImage::New();
  FloatImage::SizeType  size = { { 3, 2, 2 } };
  FloatImage::IndexType start = { { 4, -1, 2 } };
  image->SetRegions(FloatImage::RegionType(start, size));
  FloatImage::SpacingType spacing;
  spacing[0] = 0.5;
  spacing[1] = 1.5;
  spacing[2] = 2.0;
  image->SetSpacing(spacing);
  image->Allocate();
  const float values[12] = { 0.0f, 1.0f, -2.0f, 0.0f, 255.0f, std::nanf(""), -0.0f, 0.5f, 0.0f, 3.0f, 0.0f, 1e-30f };
  std::copy(values, values + 12, image->GetBufferPointer());
  const auto mask = itk::SMSMNonZeroMask(image);
  EXPECT_EQ(mask->GetLargestPossibleRegion(), image->GetLargestPossibleRegion());
  EXPECT_EQ(mask->GetSpacing(), image->GetSpacing());
  const unsigned char expected[12] = { 0, 1, 1, 0, 1, 1, 0, 1, 0, 1, 0, 1 };
  for (unsigned int i = 0; i < 12; ++i)
  {
    EXPECT_EQ(mask->GetBufferPointer()[i], expected[i]) << "voxel " << i << " value " << values[i];
  }
  EXPECT_THROW(itk::SMSMNonZeroMask(nullptr), itk::ExceptionObject);
}

namespace
{
using FloatImageType = itk::Image<float, 3>;

/** A 24^3 image of 1 mm: value label inside the box [lo, hi] (voxel indices, inclusive), others left as they are. */
void
FillBox(FloatImageType * image, int lo, int hi, float label, int dx = 0)
{
  for (itk::ImageRegionIteratorWithIndex<FloatImageType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd();
       ++it)
  {
    const auto & i = it.GetIndex();
    if (i[0] - dx >= lo && i[0] - dx <= hi && i[1] >= lo && i[1] <= hi && i[2] >= lo && i[2] <= hi)
    {
      it.Set(label);
    }
  }
}

FloatImageType::Pointer
EmptyImage()
{
  auto                       image = FloatImageType::New();
  FloatImageType::RegionType region;
  FloatImageType::SizeType   size{ { 24, 24, 24 } };
  region.SetSize(size);
  image->SetRegions(region);
  image->Allocate();
  image->FillBuffer(0.0f);
  return image;
}

std::string
ErrorOf(const std::function<void()> & f)
{
  try
  {
    f();
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  return {};
}
} // namespace

// An atlas (labels 1, 2, 3 in three boxes) against the binary segmentation of label 2 (a box one voxel off).
TEST(SMSMEvaluateSegmentation, LabelOfAnAtlasAgainstABinaryMask)
{
  auto atlas = EmptyImage();
  FillBox(atlas, 1, 6, 1.0f);
  FillBox(atlas, 8, 15, 2.0f);
  FillBox(atlas, 17, 22, 3.0f);
  auto mask = EmptyImage();
  FillBox(mask, 8, 15, 1.0f, 1);
  // Label 2 against the mask: 7 of the box's 8 columns overlap.
  const auto labelled = itk::SMSMEvaluateSegmentation(atlas, mask, 2.0);
  EXPECT_EQ(labelled.label, 2.0);
  EXPECT_EQ(labelled.metrics.referenceVoxels, 512u);
  EXPECT_EQ(labelled.metrics.intersectionVoxels, 448u);
  EXPECT_NEAR(labelled.metrics.dice, 2.0 * 448 / 1024, 1e-12);
  EXPECT_TRUE(labelled.warnings.empty());
  EXPECT_TRUE(labelled.perLabel.empty());
  // Without a label: all non-zero voxels, and a warning that says to give one.
  const auto whole = itk::SMSMEvaluateSegmentation(atlas, mask);
  EXPECT_EQ(whole.metrics.referenceVoxels, 216u + 512u + 216u);
  ASSERT_EQ(whole.warnings.size(), 1u);
  EXPECT_NE(whole.warnings[0].find("reference has 3 labels (1, 2, 3) but the segmentation is a binary mask"),
            std::string::npos)
    << whole.warnings[0];
  EXPECT_NE(whole.warnings[0].find("--label"), std::string::npos) << whole.warnings[0];
  // A label the reference does not have: its labels are listed.
  EXPECT_NE(ErrorOf([&] {
              itk::SMSMEvaluateSegmentation(atlas, mask, 5.0);
            }).find("Label 5 is not in the reference, which has 3 labels (1, 2, 3)"),
            std::string::npos);
  // A segmentation with other labels only.
  auto other = EmptyImage();
  FillBox(other, 1, 6, 7.0f);
  FillBox(other, 8, 15, 9.0f);
  EXPECT_NE(ErrorOf([&] {
              itk::SMSMEvaluateSegmentation(atlas, other, 2.0);
            }).find("Label 2 is not in the segmentation, which has 2 labels (7, 9)"),
            std::string::npos);
}

TEST(SMSMEvaluateSegmentation, EveryLabelOfTwoLabelMaps)
{
  auto reference = EmptyImage();
  FillBox(reference, 1, 6, 1.0f);
  FillBox(reference, 8, 15, 2.0f);
  auto segmentation = EmptyImage();
  FillBox(segmentation, 1, 6, 1.0f);     // label 1 exact
  FillBox(segmentation, 8, 15, 2.0f, 1); // label 2 one voxel off
  FillBox(segmentation, 18, 20, 4.0f);   // a label the reference lacks
  const auto evaluation = itk::SMSMEvaluateSegmentation(reference, segmentation);
  EXPECT_TRUE(evaluation.warnings.empty());
  ASSERT_EQ(evaluation.perLabel.size(), 3u);
  EXPECT_EQ(evaluation.perLabel[0].first, 1.0);
  EXPECT_EQ(evaluation.perLabel[0].second.dice, 1.0);
  EXPECT_EQ(evaluation.perLabel[0].second.hausdorff95, 0.0);
  EXPECT_EQ(evaluation.perLabel[1].first, 2.0);
  EXPECT_NEAR(evaluation.perLabel[1].second.dice, 2.0 * 448 / 1024, 1e-12);
  EXPECT_NEAR(evaluation.perLabel[1].second.hausdorff, 1.0, 1e-9);
  // The per-label measures (on the label's box) equal those on the whole grid.
  const auto full = itk::SMSMEvaluateSegmentation(reference, segmentation, 2.0);
  EXPECT_EQ(evaluation.perLabel[1].second.hausdorff95, full.metrics.hausdorff95);
  EXPECT_EQ(evaluation.perLabel[1].second.meanSurfaceDistance, full.metrics.meanSurfaceDistance);
  EXPECT_EQ(evaluation.perLabel[2].first, 4.0);
  EXPECT_EQ(evaluation.perLabel[2].second.referenceVoxels, 0u);
  EXPECT_EQ(evaluation.perLabel[2].second.dice, 0.0);
}

TEST(SMSMEvaluateSegmentation, AnIntensityImageGivenAsASegmentationIsNamed)
{
  auto  ct = EmptyImage();
  float value = -1024.0f;
  for (itk::ImageRegionIteratorWithIndex<FloatImageType> it(ct, ct->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    it.Set(value);
    value += 0.5f;
  }
  auto mask = EmptyImage();
  FillBox(mask, 8, 15, 1.0f);
  const auto evaluation = itk::SMSMEvaluateSegmentation(mask, ct);
  ASSERT_EQ(evaluation.warnings.size(), 1u);
  EXPECT_NE(evaluation.warnings[0].find("The segmentation holds more than 4096 distinct values, from -1024 to 5887.5"),
            std::string::npos)
    << evaluation.warnings[0];
  EXPECT_NE(evaluation.warnings[0].find("intensity image"), std::string::npos) << evaluation.warnings[0];
  // Another grid is refused as before, before any label is looked at.
  auto small = FloatImageType::New();
  small->SetRegions(FloatImageType::SizeType{ { 8, 8, 8 } });
  small->Allocate();
  small->FillBuffer(1.0f);
  EXPECT_NE(ErrorOf([&] { itk::SMSMEvaluateSegmentation(mask, small, 2.0); }).find("different grids"),
            std::string::npos);
}
