/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkRegionMarkingFilter.h"
#include "detail/itkSMSMBinaryInput.h"
#include "detail/itkSMSMConvexHull.h"

#include "itkImageRegionIteratorWithIndex.h"
#include "itkMath.h"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <cmath>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <tuple>

namespace
{
using LabelImageType = itk::Image<unsigned char, 3>;
using FloatImageType = itk::Image<float, 3>;
using PointType = LabelImageType::PointType;
using DirectionType = LabelImageType::DirectionType;
using FilterType = itk::RegionMarkingFilter<LabelImageType>;
using InnerRegion = itk::RegionMarkingFilterEnums::InnerRegion;
using Shape = std::function<unsigned char(const PointType &)>;

template <typename TImage = LabelImageType>
typename TImage::Pointer
MakeImage(const std::array<unsigned int, 3> & size,
          const std::array<double, 3> &       spacing,
          const std::array<double, 3> &       origin,
          const DirectionType &               direction)
{
  auto                         image = TImage::New();
  typename TImage::RegionType  region;
  typename TImage::SpacingType sp;
  PointType                    o;
  for (unsigned int d = 0; d < 3; ++d)
  {
    region.SetSize(d, size[d]);
    sp[d] = spacing[d];
    o[d] = origin[d];
  }
  image->SetRegions(region);
  image->SetSpacing(sp);
  image->SetOrigin(o);
  image->SetDirection(direction);
  image->Allocate(true);
  return image;
}

/** Axis-aligned grid of n^3 voxels of spacing 1 mm centred on the physical origin, voxel centres at odd
 * multiples of 0.5 mm when n is even. */
LabelImageType::Pointer
MakeCentredImage(unsigned int n)
{
  const double  o = -0.5 * (n - 1.0);
  DirectionType identity;
  identity.SetIdentity();
  return MakeImage({ n, n, n }, { 1.0, 1.0, 1.0 }, { o, o, o }, identity);
}

template <typename TImage>
std::size_t
Voxelise(TImage * image, const Shape & shape)
{
  std::size_t                               count = 0;
  itk::ImageRegionIteratorWithIndex<TImage> it(image, image->GetBufferedRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const unsigned char v = shape(p);
    it.Set(v);
    count += (v != 0);
  }
  return count;
}

double
Radius(const PointType & p)
{
  return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
}

/** Spherical shell 12 <= r <= 20 mm around the origin, optionally cut to z < cut. */
Shape
ShellShape(double cut = std::numeric_limits<double>::infinity())
{
  return [cut](const PointType & p) -> unsigned char {
    const double r = Radius(p);
    return (r >= 12.0 && r <= 20.0 && p[2] < cut) ? 1 : 0;
  };
}

LabelImageType::Pointer
Mark(const LabelImageType * input,
     InnerRegion            method,
     double                 minimumVolume,
     bool                   fully = false,
     FilterType::Pointer *  filterOut = nullptr)
{
  auto filter = FilterType::New();
  filter->SetInput(input);
  filter->SetInnerRegionMethod(method);
  filter->SetMinimumComponentVolume(minimumVolume);
  filter->SetFullyConnected(fully);
  filter->Update();
  if (filterOut)
  {
    *filterOut = filter;
  }
  return filter->GetOutput();
}

std::size_t
Count(const LabelImageType * image, unsigned char label)
{
  std::size_t count = 0;
  const auto  n = image->GetBufferedRegion().GetNumberOfPixels();
  for (std::size_t v = 0; v < n; ++v)
  {
    count += (image->GetBufferPointer()[v] == label);
  }
  return count;
}

/** Rotation of angleDegrees about a (normalised) axis. */
DirectionType
AxisRotation(std::array<double, 3> axis, double angleDegrees)
{
  const double n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  for (double & a : axis)
  {
    a /= n;
  }
  const double  t = angleDegrees * itk::Math::pi / 180.0;
  const double  c = std::cos(t);
  const double  s = std::sin(t);
  DirectionType r;
  const double  x = axis[0], y = axis[1], z = axis[2];
  r(0, 0) = c + x * x * (1 - c);
  r(0, 1) = x * y * (1 - c) - z * s;
  r(0, 2) = x * z * (1 - c) + y * s;
  r(1, 0) = y * x * (1 - c) + z * s;
  r(1, 1) = c + y * y * (1 - c);
  r(1, 2) = y * z * (1 - c) - x * s;
  r(2, 0) = z * x * (1 - c) - y * s;
  r(2, 1) = z * y * (1 - c) + x * s;
  r(2, 2) = c + z * z * (1 - c);
  return r;
}

/** A grid of the given spacing and orientation whose voxel centres cover the cube [-h, h]^3. */
LabelImageType::Pointer
MakeImageAround(double h, const std::array<double, 3> & spacing, const DirectionType & direction)
{
  std::array<unsigned int, 3> size{};
  for (unsigned int d = 0; d < 3; ++d)
  {
    double extent = 0.0;
    for (unsigned int k = 0; k < 3; ++k)
    {
      extent += std::abs(direction(k, d)) * h;
    }
    size[d] = static_cast<unsigned int>(std::ceil(2.0 * extent / spacing[d])) + 1;
  }
  std::array<double, 3> origin{ 0.0, 0.0, 0.0 };
  for (unsigned int k = 0; k < 3; ++k)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      origin[k] -= direction(k, d) * spacing[d] * 0.5 * (size[d] - 1.0);
    }
  }
  return MakeImage(size, spacing, origin, direction);
}
} // namespace

TEST(RegionMarkingFilter, ClosedShellFillMarksTheInnerBallExactly)
{
  auto                image = MakeCentredImage(44);
  const std::size_t   objectVoxels = Voxelise(image.GetPointer(), ShellShape());
  FilterType::Pointer filter;
  auto                output = Mark(image, InnerRegion::Fill, 10.0, false, &filter);

  std::size_t                                       mismatches = 0;
  std::size_t                                       expectedInner = 0;
  itk::ImageRegionIteratorWithIndex<LabelImageType> it(output, output->GetBufferedRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    PointType p;
    output->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const double        r = Radius(p);
    const unsigned char expected = (r >= 12.0 && r <= 20.0) ? 1 : (r < 12.0 ? 2 : 0);
    expectedInner += (expected == 2);
    mismatches += (it.Get() != expected);
  }
  std::cout << "object voxels " << objectVoxels << ", inner voxels " << filter->GetNumberOfInnerVoxels()
            << " (analytic " << expectedInner << "), mismatches " << mismatches << ", inner volume "
            << filter->GetInnerVolume() << " mm^3 (ball " << 4.0 / 3.0 * itk::Math::pi * 12 * 12 * 12 << ")"
            << std::endl;
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(filter->GetNumberOfInnerVoxels(), expectedInner);
  EXPECT_EQ(filter->GetNumberOfObjectVoxels(), objectVoxels);
  EXPECT_EQ(filter->GetNumberOfInnerComponents(), 1u);
  EXPECT_EQ(filter->GetNumberOfRemovedComponents(), 0u);
  EXPECT_NEAR(filter->GetInnerVolume(), 4.0 / 3.0 * itk::Math::pi * 12 * 12 * 12, 0.02 * 7238.0);

  // Geometry is the input's.
  EXPECT_EQ(output->GetLargestPossibleRegion(), image->GetLargestPossibleRegion());
  EXPECT_EQ(output->GetOrigin(), image->GetOrigin());
  EXPECT_EQ(output->GetSpacing(), image->GetSpacing());
  std::ostringstream print;
  filter->Print(print);
  EXPECT_NE(print.str().find("InnerRegionMethod: fill"), std::string::npos);
}

TEST(RegionMarkingFilter, OpenCupFillMarksNothingHullMarksTheCavity)
{
  const double cut = 5.0; // between voxel centres (at odd multiples of 0.5 mm)
  auto         image = MakeCentredImage(44);
  Voxelise(image.GetPointer(), ShellShape(cut));

  FilterType::Pointer fill;
  Mark(image, InnerRegion::Fill, 10.0, false, &fill);
  std::cout << "fill: inner voxels " << fill->GetNumberOfInnerVoxels() << std::endl;
  EXPECT_EQ(fill->GetNumberOfInnerVoxels(), 0u);

  FilterType::Pointer                               hull;
  auto                                              output = Mark(image, InnerRegion::Hull, 10.0, false, &hull);
  std::size_t                                       both = 0, marked = 0, analytic = 0, objectChanged = 0;
  itk::ImageRegionIteratorWithIndex<LabelImageType> it(output, output->GetBufferedRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    PointType p;
    output->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const bool expected = Radius(p) < 12.0 && p[2] < cut;
    const bool got = it.Get() == 2;
    both += (expected && got);
    marked += got;
    analytic += expected;
    objectChanged += ((it.Get() == 1) != (image->GetPixel(it.GetIndex()) == 1));
  }
  const double dice = 2.0 * static_cast<double>(both) / static_cast<double>(marked + analytic);
  std::cout << "hull: planes " << hull->GetNumberOfHullPlanes() << ", inner voxels " << marked << ", analytic "
            << analytic << ", Dice " << dice << ", removed inner components "
            << hull->GetNumberOfRemovedInnerComponents() << " (" << hull->GetNumberOfRemovedInnerVoxels() << " voxels)"
            << std::endl;
  EXPECT_GE(dice, 0.95);
  EXPECT_EQ(hull->GetNumberOfInnerComponents(), 1u);
  EXPECT_EQ(objectChanged, 0u);
  EXPECT_GT(hull->GetNumberOfHullPlanes(), 20u);

  // Without component removal, the artefacts at the non-convex outer staircase stay.
  FilterType::Pointer raw;
  Mark(image, InnerRegion::Hull, 0.0, false, &raw);
  std::cout << "hull without removal: inner components " << raw->GetNumberOfInnerComponents() << ", inner voxels "
            << raw->GetNumberOfInnerVoxels() << std::endl;
  EXPECT_GE(raw->GetNumberOfInnerComponents(), hull->GetNumberOfInnerComponents());
  EXPECT_EQ(raw->GetNumberOfInnerVoxels(), marked + hull->GetNumberOfRemovedInnerVoxels());
}

TEST(RegionMarkingFilter, HullArtefactsAtNonConvexPartsAreRemoved)
{
  // The cup with two knobs on its outside: the hull bridges the concave creases around them, which leaves
  // background pockets inside the hull outside the object (the paper's figure 1b artefacts).
  const double cut = 5.0;
  auto         image = MakeCentredImage(56);
  const auto   cup = ShellShape(cut);
  const auto   knob = [](const PointType & p, double x, double y, double z, double radius) {
    return (p[0] - x) * (p[0] - x) + (p[1] - y) * (p[1] - y) + (p[2] - z) * (p[2] - z) <= radius * radius;
  };
  Voxelise(image.GetPointer(), [&](const PointType & p) -> unsigned char {
    return (cup(p) || knob(p, 20.5, 0.0, -4.0, 2.0) || knob(p, -11.5, 14.0, -10.5, 2.0)) ? 1 : 0;
  });

  FilterType::Pointer raw, cleaned;
  Mark(image, InnerRegion::Hull, 0.0, false, &raw);
  auto                                              output = Mark(image, InnerRegion::Hull, 10.0, false, &cleaned);
  std::size_t                                       both = 0, marked = 0, analytic = 0;
  itk::ImageRegionIteratorWithIndex<LabelImageType> it(output, output->GetBufferedRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    PointType p;
    output->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const bool expected = Radius(p) < 12.0 && p[2] < cut;
    const bool got = it.Get() == 2;
    both += (expected && got);
    marked += got;
    analytic += expected;
  }
  const double dice = 2.0 * static_cast<double>(both) / static_cast<double>(marked + analytic);
  std::cout << "without removal: inner components " << raw->GetNumberOfInnerComponents() << ", inner voxels "
            << raw->GetNumberOfInnerVoxels() << "; with 10 mm^3: inner components "
            << cleaned->GetNumberOfInnerComponents() << ", removed " << cleaned->GetNumberOfRemovedInnerComponents()
            << " (" << cleaned->GetNumberOfRemovedInnerVoxels() << " voxels), Dice " << dice << std::endl;
  // 10 mm^3 removes the many small artefacts; the two creases around the knobs (about 90 mm^3 each) stay.
  EXPECT_GE(raw->GetNumberOfInnerComponents(), 10u);
  EXPECT_EQ(cleaned->GetNumberOfInnerComponents(), 3u);
  EXPECT_EQ(cleaned->GetNumberOfRemovedInnerComponents(), raw->GetNumberOfInnerComponents() - 3);
  EXPECT_EQ(cleaned->GetNumberOfInnerVoxels() + cleaned->GetNumberOfRemovedInnerVoxels(),
            raw->GetNumberOfInnerVoxels());
  EXPECT_LE(cleaned->GetNumberOfRemovedInnerVoxels(), 10u * cleaned->GetNumberOfRemovedInnerComponents());
  // A threshold between the crease and the cavity volume leaves the cavity alone.
  FilterType::Pointer strict;
  Mark(image, InnerRegion::Hull, 500.0, false, &strict);
  std::cout << "with 500 mm^3: inner components " << strict->GetNumberOfInnerComponents() << ", inner voxels "
            << strict->GetNumberOfInnerVoxels() << " (analytic cavity " << analytic << ")" << std::endl;
  EXPECT_EQ(strict->GetNumberOfInnerComponents(), 1u);
  EXPECT_NEAR(static_cast<double>(strict->GetNumberOfInnerVoxels()), static_cast<double>(analytic), 0.02 * analytic);
  EXPECT_GE(dice, 0.95);
}

TEST(RegionMarkingFilter, SmallSpecksAreRemovedLargePartsKept)
{
  DirectionType identity;
  identity.SetIdentity();
  auto       image = MakeImage({ 40, 40, 40 }, { 1.0, 1.0, 1.0 }, { 0.0, 0.0, 0.0 }, identity);
  const auto box = [&](int i0, int j0, int k0, int a, int b, int c, unsigned char value) {
    for (int k = k0; k < k0 + c; ++k)
      for (int j = j0; j < j0 + b; ++j)
        for (int i = i0; i < i0 + a; ++i)
          image->SetPixel({ { i, j, k } }, value);
  };
  box(2, 2, 2, 20, 20, 20, 1); // 8000 voxels, kept
  box(30, 30, 30, 4, 4, 4, 1); // 64 voxels, kept
  box(30, 5, 5, 3, 3, 3, 1);   // 27 voxels, removed
  box(35, 20, 20, 1, 1, 1, 1); // isolated voxels, removed
  box(25, 35, 3, 1, 1, 1, 1);
  box(5, 35, 35, 1, 1, 1, 1);
  box(30, 15, 30, 1, 1, 1, 1); // two voxels touching at an edge: one component only with 26-connectivity
  box(31, 16, 30, 1, 1, 1, 1);

  FilterType::Pointer filter;
  auto                output = Mark(image, InnerRegion::None, 30.0, false, &filter);
  std::cout << "face: kept " << filter->GetNumberOfObjectComponents() << ", removed "
            << filter->GetNumberOfRemovedObjectComponents() << " (" << filter->GetNumberOfRemovedObjectVoxels()
            << " voxels), object voxels " << filter->GetNumberOfObjectVoxels() << std::endl;
  EXPECT_EQ(filter->GetNumberOfObjectVoxels(), 8064u);
  EXPECT_EQ(filter->GetNumberOfObjectComponents(), 2u);
  EXPECT_EQ(filter->GetNumberOfRemovedObjectComponents(), 6u);
  EXPECT_EQ(filter->GetNumberOfRemovedObjectVoxels(), 32u);
  EXPECT_EQ(Count(output, 1), 8064u);
  EXPECT_EQ(Count(output, 2), 0u);
  EXPECT_EQ(output->GetPixel({ { 31, 6, 6 } }), 0);
  EXPECT_EQ(output->GetPixel({ { 31, 31, 31 } }), 1);

  // 1.5 mm^3: single voxels go; the diagonal pair survives only as one 26-connected component of 2 voxels.
  Mark(image, InnerRegion::None, 1.5, false, &filter);
  std::cout << "face, 1.5 mm^3: removed " << filter->GetNumberOfRemovedObjectComponents() << std::endl;
  EXPECT_EQ(filter->GetNumberOfRemovedObjectComponents(), 5u);
  EXPECT_EQ(filter->GetNumberOfObjectVoxels(), 8000u + 64u + 27u);
  Mark(image, InnerRegion::None, 1.5, true, &filter);
  std::cout << "full, 1.5 mm^3: removed " << filter->GetNumberOfRemovedObjectComponents() << std::endl;
  EXPECT_EQ(filter->GetNumberOfRemovedObjectComponents(), 3u);
  EXPECT_EQ(filter->GetNumberOfObjectVoxels(), 8000u + 64u + 27u + 2u);

  // 0 keeps everything.
  Mark(image, InnerRegion::None, 0.0, false, &filter);
  EXPECT_EQ(filter->GetNumberOfRemovedComponents(), 0u);
  EXPECT_EQ(filter->GetNumberOfObjectVoxels(), 8000u + 64u + 27u + 5u);

  // Inner components: a closed 2x2x2 cavity (8 mm^3) is removed, a 3x3x3 one (27 mm^3) kept.
  auto hollow = MakeImage({ 30, 20, 20 }, { 1.0, 1.0, 1.0 }, { 0.0, 0.0, 0.0 }, identity);
  for (int k = 2; k < 9; ++k)
    for (int j = 2; j < 9; ++j)
      for (int i = 2; i < 20; ++i)
        hollow->SetPixel({ { i, j, k } }, 1);
  for (int k = 4; k < 6; ++k)
    for (int j = 4; j < 6; ++j)
      for (int i = 4; i < 6; ++i)
        hollow->SetPixel({ { i, j, k } }, 0);
  for (int k = 4; k < 7; ++k)
    for (int j = 4; j < 7; ++j)
      for (int i = 12; i < 15; ++i)
        hollow->SetPixel({ { i, j, k } }, 0);
  auto cavities = Mark(hollow, InnerRegion::Fill, 10.0, false, &filter);
  std::cout << "cavities: inner voxels " << filter->GetNumberOfInnerVoxels() << ", removed inner components "
            << filter->GetNumberOfRemovedInnerComponents() << std::endl;
  EXPECT_EQ(filter->GetNumberOfInnerVoxels(), 27u);
  EXPECT_EQ(filter->GetNumberOfInnerComponents(), 1u);
  EXPECT_EQ(filter->GetNumberOfRemovedInnerComponents(), 1u);
  EXPECT_EQ(filter->GetNumberOfRemovedInnerVoxels(), 8u);
  EXPECT_EQ(cavities->GetPixel({ { 4, 4, 4 } }), 0);
  EXPECT_EQ(cavities->GetPixel({ { 13, 5, 5 } }), 2);
  // The mm^3 threshold honours the spacing: at 0.5 mm the cavities are 1 and 3.375 mm^3.
  LabelImageType::SpacingType half;
  half.Fill(0.5);
  hollow->SetSpacing(half);
  Mark(hollow, InnerRegion::Fill, 10.0, false, &filter);
  std::cout << "0.5 mm grid, 10 mm^3: inner voxels " << filter->GetNumberOfInnerVoxels() << ", object volume "
            << filter->GetObjectVolume() << " mm^3" << std::endl;
  EXPECT_EQ(filter->GetNumberOfInnerVoxels(), 0u);
  EXPECT_EQ(filter->GetNumberOfRemovedInnerComponents(), 2u);
  EXPECT_DOUBLE_EQ(filter->GetObjectVolume(), (18.0 * 7.0 * 7.0 - 8.0 - 27.0) * 0.125);
  Mark(hollow, InnerRegion::Fill, 3.0, false, &filter);
  EXPECT_EQ(filter->GetNumberOfInnerVoxels(), 27u);
  EXPECT_EQ(filter->GetNumberOfRemovedInnerComponents(), 1u);
}

TEST(RegionMarkingFilter, SamePhysicalResultOnAnisotropicRotatedGrid)
{
  const double cut = 5.2;
  auto         reference = MakeImageAround(22.0, { 1.0, 1.0, 1.0 }, DirectionType::GetIdentity());
  Voxelise(reference.GetPointer(), ShellShape(cut));
  const DirectionType rotation = AxisRotation({ 1.0, 2.0, 3.0 }, 30.0);
  auto                rotated = MakeImageAround(22.0, { 0.8, 1.1, 1.7 }, rotation);
  Voxelise(rotated.GetPointer(), ShellShape(cut));
  std::cout << "reference grid " << reference->GetLargestPossibleRegion().GetSize() << ", rotated grid "
            << rotated->GetLargestPossibleRegion().GetSize() << std::endl;

  for (const InnerRegion method : { InnerRegion::Fill, InnerRegion::Hull })
  {
    FilterType::Pointer a, b;
    auto                outA = Mark(reference, method, 10.0, false, &a);
    auto                outB = Mark(rotated, method, 10.0, false, &b);
    // Sample each result at the voxel centres of the other grid; count agreement on the voxels that either
    // marks, exactly (nearest voxel) and within a voxel (the label occurs among the nearest voxel's 26
    // neighbours).
    const auto compare = [](const LabelImageType * from, const LabelImageType * to, double & exact) {
      std::size_t                                            considered = 0, same = 0, near = 0;
      itk::ImageRegionConstIteratorWithIndex<LabelImageType> it(from, from->GetBufferedRegion());
      for (; !it.IsAtEnd(); ++it)
      {
        PointType p;
        from->TransformIndexToPhysicalPoint(it.GetIndex(), p);
        const unsigned char       mine = it.Get();
        LabelImageType::IndexType index;
        const bool                inside = to->TransformPhysicalPointToIndex(p, index);
        const unsigned char       theirs = inside ? to->GetPixel(index) : 0;
        if (mine == 0 && theirs == 0)
        {
          continue;
        }
        ++considered;
        same += (mine == theirs);
        bool found = (mine == theirs);
        for (int dk = -1; dk <= 1 && !found; ++dk)
          for (int dj = -1; dj <= 1 && !found; ++dj)
            for (int di = -1; di <= 1 && !found; ++di)
            {
              const LabelImageType::IndexType q = { { index[0] + di, index[1] + dj, index[2] + dk } };
              found = to->GetLargestPossibleRegion().IsInside(q) ? to->GetPixel(q) == mine : mine == 0;
            }
        near += found;
      }
      exact = static_cast<double>(same) / static_cast<double>(considered);
      return static_cast<double>(near) / static_cast<double>(considered);
    };
    double       exactAB = 0.0, exactBA = 0.0;
    const double nearAB = compare(outA, outB, exactAB);
    const double nearBA = compare(outB, outA, exactBA);
    const double innerA = a->GetInnerVolume(), innerB = b->GetInnerVolume();
    const double objectA = a->GetObjectVolume(), objectB = b->GetObjectVolume();
    std::cout << method << ": agreement within a voxel " << nearAB << " / " << nearBA << ", exact " << exactAB << " / "
              << exactBA << "; inner volume " << innerA << " vs " << innerB << " mm^3, object volume " << objectA
              << " vs " << objectB << " mm^3" << std::endl;
    EXPECT_GT(nearAB, 0.97);
    EXPECT_GT(nearBA, 0.97);
    EXPECT_GT(exactAB, 0.85);
    EXPECT_GT(exactBA, 0.85);
    EXPECT_NEAR(objectA, objectB, 0.03 * objectA);
    if (method == InnerRegion::Fill)
    {
      EXPECT_EQ(a->GetNumberOfInnerVoxels(), 0u);
      EXPECT_EQ(b->GetNumberOfInnerVoxels(), 0u);
    }
    else
    {
      const double analytic = itk::Math::pi * (2.0 / 3.0 * 12 * 12 * 12 + 12 * 12 * cut - cut * cut * cut / 3.0);
      std::cout << "  analytic cavity " << analytic << " mm^3" << std::endl;
      EXPECT_NEAR(innerA, innerB, 0.03 * innerA);
      EXPECT_NEAR(innerB, analytic, 0.05 * analytic);

      // Deterministic: one work unit gives the same labels as many.
      auto single = FilterType::New();
      single->SetInput(rotated);
      single->SetInnerRegionMethod(InnerRegion::Hull);
      single->SetNumberOfWorkUnits(1);
      single->Update();
      std::size_t differences = 0;
      for (std::size_t v = 0; v < rotated->GetBufferedRegion().GetNumberOfPixels(); ++v)
      {
        differences += (single->GetOutput()->GetBufferPointer()[v] != outB->GetBufferPointer()[v]);
      }
      EXPECT_EQ(differences, 0u);
    }
  }
}

TEST(RegionMarkingFilter, FillTreatsTheImageBorderAsOutside)
{
  DirectionType identity;
  identity.SetIdentity();
  // A box with walls 2 voxels thick, open at the bottom where it meets the image border (k = 0).
  auto image = MakeImage({ 24, 24, 24 }, { 1.0, 1.0, 1.0 }, { 0.0, 0.0, 0.0 }, identity);
  for (int k = 0; k < 20; ++k)
    for (int j = 4; j < 20; ++j)
      for (int i = 4; i < 20; ++i)
      {
        const bool wall = i < 6 || i >= 18 || j < 6 || j >= 18 || k >= 18;
        image->SetPixel({ { i, j, k } }, wall ? 1 : 0);
      }
  FilterType::Pointer filter;
  Mark(image, InnerRegion::Fill, 0.0, false, &filter);
  std::cout << "open at the border: inner voxels " << filter->GetNumberOfInnerVoxels() << std::endl;
  EXPECT_EQ(filter->GetNumberOfInnerVoxels(), 0u);

  // Closing the bottom (a wall at k = 0, 1) makes the 12 x 12 x 16 inside a cavity.
  for (int k = 0; k < 2; ++k)
    for (int j = 4; j < 20; ++j)
      for (int i = 4; i < 20; ++i)
        image->SetPixel({ { i, j, k } }, 1);
  Mark(image, InnerRegion::Fill, 0.0, false, &filter);
  std::cout << "closed: inner voxels " << filter->GetNumberOfInnerVoxels() << std::endl;
  EXPECT_EQ(filter->GetNumberOfInnerVoxels(), 12u * 12u * 16u);

  // An object that is the image's outer layer encloses everything else.
  auto frame = MakeImage({ 10, 12, 14 }, { 1.0, 1.0, 1.0 }, { 0.0, 0.0, 0.0 }, identity);
  itk::ImageRegionIteratorWithIndex<LabelImageType> it(frame, frame->GetBufferedRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto & idx = it.GetIndex();
    const bool   border = idx[0] == 0 || idx[1] == 0 || idx[2] == 0 || idx[0] == 9 || idx[1] == 11 || idx[2] == 13;
    it.Set(border ? 1 : 0);
  }
  auto output = Mark(frame, InnerRegion::Fill, 0.0, false, &filter);
  std::cout << "frame: inner voxels " << filter->GetNumberOfInnerVoxels() << std::endl;
  EXPECT_EQ(filter->GetNumberOfInnerVoxels(), 8u * 10u * 12u);
  // With one voxel of the layer missing, the inside reaches the border: nothing is inner.
  frame->SetPixel({ { 0, 5, 5 } }, 0);
  Mark(frame, InnerRegion::Fill, 0.0, false, &filter);
  EXPECT_EQ(filter->GetNumberOfInnerVoxels(), 0u);
}

TEST(RegionMarkingFilter, MoreThan255ComponentsAreCountedWith32BitLabels)
{
  DirectionType identity;
  identity.SetIdentity();
  auto image = MakeImage({ 44, 40, 30 }, { 1.0, 1.0, 1.0 }, { 0.0, 0.0, 0.0 }, identity);
  // 400 cubes on a 10 x 8 x 5 lattice (pitch 4 voxels): even cubes 2x2x2 (8 mm^3), odd ones 2x2x3 (12 mm^3).
  std::size_t cube = 0, voxels = 0;
  for (int c = 0; c < 5; ++c)
    for (int b = 0; b < 8; ++b)
      for (int a = 0; a < 10; ++a, ++cube)
      {
        const int depth = (cube % 2 == 0) ? 2 : 3;
        for (int k = 0; k < depth; ++k)
          for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 2; ++i, ++voxels)
              image->SetPixel({ { 1 + 4 * a + i, 1 + 4 * b + j, 1 + 5 * c + k } }, 1);
      }
  FilterType::Pointer filter;
  Mark(image, InnerRegion::None, 0.0, false, &filter);
  std::cout << "components " << filter->GetNumberOfObjectComponents() << ", voxels "
            << filter->GetNumberOfObjectVoxels() << std::endl;
  EXPECT_EQ(filter->GetNumberOfObjectComponents(), 400u);
  EXPECT_EQ(filter->GetNumberOfObjectVoxels(), voxels);
  Mark(image, InnerRegion::None, 10.0, false, &filter);
  std::cout << "10 mm^3: kept " << filter->GetNumberOfObjectComponents() << ", removed "
            << filter->GetNumberOfRemovedObjectComponents() << std::endl;
  EXPECT_EQ(filter->GetNumberOfObjectComponents(), 200u);
  EXPECT_EQ(filter->GetNumberOfRemovedObjectComponents(), 200u);
  EXPECT_EQ(filter->GetNumberOfObjectVoxels(), 200u * 12u);
  EXPECT_EQ(filter->GetNumberOfRemovedObjectVoxels(), 200u * 8u);
  // Each cube is hollow-free, and 26-connectivity does not merge cubes 2 voxels apart.
  Mark(image, InnerRegion::None, 10.0, true, &filter);
  EXPECT_EQ(filter->GetNumberOfObjectComponents(), 200u);
}

// The labels a message names: every one when there are few, else their count and full range, whatever order
// they appear in (an atlas whose small labels lie in its last slices); never a list cut off after a comma.
TEST(RegionMarkingFilter, LabelMessagesNameEveryLabelOrTheirCountAndRange)
{
  DirectionType identity;
  identity.SetIdentity();
  const auto messageOf = [](const FloatImageType * image, double label) {
    try
    {
      itk::SMSMScanSegmentation(image, label, "Test");
    }
    catch (const itk::ExceptionObject & e)
    {
      return std::string(e.GetDescription());
    }
    return std::string();
  };
  // Labels 100..199 in the first slices, then 1..9 in the last: the small labels come last in memory order.
  auto atlas = MakeImage<FloatImageType>({ 20, 20, 20 }, { 1.0, 1.0, 1.0 }, { 0.0, 0.0, 0.0 }, identity);
  for (int l = 0; l < 100; ++l)
  {
    atlas->SetPixel({ { l % 20, l / 20, 0 } }, static_cast<float>(100 + l));
  }
  for (int l = 1; l <= 9; ++l)
  {
    atlas->SetPixel({ { l, 0, 19 } }, static_cast<float>(l));
  }
  for (const double label : { 0.0, 99.0 })
  {
    const std::string message = messageOf(atlas, label);
    std::cout << "message: " << message << std::endl;
    EXPECT_NE(message.find("109 labels, from 1 to 199"), std::string::npos) << message;
    EXPECT_EQ(message.find(", ."), std::string::npos) << message;
    EXPECT_EQ(message.find("..."), std::string::npos) << message;
    EXPECT_EQ(message.find(",;"), std::string::npos) << message;
  }
  // Few labels: all of them, the last one seen included.
  auto few = MakeImage<FloatImageType>({ 8, 8, 8 }, { 1.0, 1.0, 1.0 }, { 0.0, 0.0, 0.0 }, identity);
  few->SetPixel({ { 7, 7, 7 } }, 2.0f);
  for (int l = 0; l < 5; ++l)
  {
    few->SetPixel({ { l, 0, 0 } }, static_cast<float>(40 + l));
  }
  const std::string fewMessage = messageOf(few, 3.0);
  EXPECT_NE(fewMessage.find("label 3 is not in the segmentation, which has 6 labels (2, 40, 41, 42, 43, 44)"),
            std::string::npos)
    << fewMessage;
  // A CT or an intensity image given as a segmentation: more distinct values than any atlas; the range is exact.
  auto ct = MakeImage<FloatImageType>({ 80, 80, 2 }, { 1.0, 1.0, 1.0 }, { 0.0, 0.0, 0.0 }, identity);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 80; ++j)
      for (int i = 0; i < 80; ++i)
        ct->SetPixel({ { i, j, k } }, static_cast<float>(-1000 + i + 80 * j + 6400 * k));
  const std::string ctMessage = messageOf(ct, 0.0);
  EXPECT_NE(ctMessage.find("more than 4096 distinct values, from -1000 to 11799"), std::string::npos) << ctMessage;
}

TEST(RegionMarkingFilter, BadInputThrowsClearMessages)
{
  DirectionType identity;
  identity.SetIdentity();
  const auto expectThrowWith = [](const std::function<void()> & f, const std::vector<std::string> & words) {
    try
    {
      f();
      ADD_FAILURE() << "no exception";
    }
    catch (const itk::ExceptionObject & e)
    {
      const std::string message = e.GetDescription();
      std::cout << "message: " << message << std::endl;
      for (const auto & w : words)
      {
        EXPECT_NE(message.find(w), std::string::npos) << "missing '" << w << "' in: " << message;
      }
    }
  };

  auto empty = MakeImage({ 8, 8, 8 }, { 1.0, 1.0, 1.0 }, { 0.0, 0.0, 0.0 }, identity);
  EXPECT_THROW(Mark(empty, InnerRegion::None, 0.0), itk::ExceptionObject);
  expectThrowWith([&] { Mark(empty, InnerRegion::None, 0.0); }, { "segmentation is empty" });

  auto labels = MakeImage({ 8, 8, 8 }, { 1.0, 1.0, 1.0 }, { 0.0, 0.0, 0.0 }, identity);
  labels->SetPixel({ { 1, 1, 1 } }, 1);
  labels->SetPixel({ { 3, 3, 3 } }, 2);
  labels->SetPixel({ { 5, 5, 5 } }, 3);
  EXPECT_THROW(Mark(labels, InnerRegion::None, 0.0), itk::ExceptionObject);
  expectThrowWith([&] { Mark(labels, InnerRegion::None, 0.0); }, { "3 labels (1, 2, 3)", "SetInputObjectLabel" });
  const auto withLabel = [&](double label) {
    auto filter = FilterType::New();
    filter->SetInput(labels);
    filter->SetInputObjectLabel(label);
    filter->SetMinimumComponentVolume(0.0);
    filter->Update();
    return filter;
  };
  expectThrowWith([&] { withLabel(5); }, { "label 5 is not in the segmentation", "1, 2, 3" });
  EXPECT_THROW(withLabel(5), itk::ExceptionObject);
  auto chosen = withLabel(2);
  EXPECT_EQ(chosen->GetNumberOfObjectVoxels(), 1u);
  EXPECT_EQ(chosen->GetOutput()->GetPixel({ { 3, 3, 3 } }), 1);
  EXPECT_EQ(chosen->GetOutput()->GetPixel({ { 1, 1, 1 } }), 0);

  // Everything smaller than the minimum volume: nothing would be left.
  expectThrowWith([&] { Mark(chosen->GetOutput(), InnerRegion::None, 10.0); }, { "minimum component volume" });

  // Float images: 0/1 work, 0.5 and NaN are rejected.
  using FloatFilter = itk::RegionMarkingFilter<FloatImageType>;
  auto floats = MakeImage<FloatImageType>({ 8, 8, 8 }, { 1.0, 1.0, 1.0 }, { 0.0, 0.0, 0.0 }, identity);
  for (int k = 2; k < 6; ++k)
    for (int j = 2; j < 6; ++j)
      for (int i = 2; i < 6; ++i)
        floats->SetPixel({ { i, j, k } }, 1.0f);
  auto floatFilter = FloatFilter::New();
  floatFilter->SetInput(floats);
  floatFilter->SetMinimumComponentVolume(0.0);
  EXPECT_NO_THROW(floatFilter->Update());
  EXPECT_EQ(floatFilter->GetNumberOfObjectVoxels(), 64u);
  floats->SetPixel({ { 0, 0, 0 } }, 0.5f);
  floats->Modified();
  EXPECT_THROW(floatFilter->Update(), itk::ExceptionObject);
  expectThrowWith([&] { floatFilter->Update(); }, { "not a binary or label image", "0.5" });
  floats->SetPixel({ { 0, 0, 0 } }, std::numeric_limits<float>::quiet_NaN());
  floats->Modified();
  expectThrowWith([&] { floatFilter->Update(); }, { "NaN" });

  // The shared validation on its own.
  floats->SetPixel({ { 0, 0, 0 } }, 7.0f);
  const std::vector<double> values = itk::SMSMDistinctValues(floats.GetPointer(), 10);
  ASSERT_EQ(values.size(), 3u);
  EXPECT_EQ(values[0], 0.0);
  EXPECT_EQ(values[1], 1.0);
  EXPECT_EQ(values[2], 7.0);
  EXPECT_GT(itk::SMSMDistinctValues(floats.GetPointer(), 1).size(), 1u);
  auto mask = itk::SMSMExtractObjectMask<FloatImageType, LabelImageType>(floats, 7.0, "Test");
  EXPECT_EQ(mask->GetPixel({ { 0, 0, 0 } }), 1);
  EXPECT_EQ(mask->GetPixel({ { 3, 3, 3 } }), 0);
  expectThrowWith([&] { itk::SMSMExtractObjectMask<FloatImageType, LabelImageType>(floats, 0.0, "Test"); },
                  { "Test", "2 labels (1, 7)" });
  auto noVoxels = FloatImageType::New();
  expectThrowWith([&] { itk::SMSMExtractObjectMask<FloatImageType, LabelImageType>(noVoxels, 0.0, "Test"); },
                  { "empty" });

  // Enumeration strings.
  EXPECT_EQ(itk::InnerRegionFromString("Hull"), InnerRegion::Hull);
  EXPECT_EQ(itk::InnerRegionFromString("fill"), InnerRegion::Fill);
  EXPECT_EQ(itk::InnerRegionFromString("none"), InnerRegion::None);
  EXPECT_THROW(itk::InnerRegionFromString("convex"), itk::ExceptionObject);
}

TEST(SMSMConvexHull, CubeAndDegenerateSets)
{
  std::vector<std::array<double, 3>> points;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        points.push_back({ double(i), double(j), double(k) });
  const itk::SMSMConvexHull3D cube = itk::SMSMComputeConvexHull3D(points);
  std::cout << "cube: vertices " << cube.vertices.size() << ", triangles " << cube.triangles.size() << ", planes "
            << cube.planes.size() << std::endl;
  EXPECT_EQ(cube.dimension, 3);
  EXPECT_EQ(cube.planes.size(), 6u);
  for (const auto & p : cube.planes)
  {
    // Every plane is a face of [0, 2]^3: the centre (1, 1, 1) is 1 mm inside.
    EXPECT_NEAR(p[3] - (p[0] + p[1] + p[2]), 1.0, 1e-12);
  }
  points.resize(9); // the k = 0 layer: coplanar
  EXPECT_EQ(itk::SMSMComputeConvexHull3D(points).dimension, 2);
  EXPECT_TRUE(itk::SMSMComputeConvexHull3D(points).planes.empty());
  points.resize(3);
  EXPECT_EQ(itk::SMSMComputeConvexHull3D(points).dimension, 1);
  points.resize(1);
  EXPECT_EQ(itk::SMSMComputeConvexHull3D(points).dimension, 0);
  EXPECT_EQ(itk::SMSMComputeConvexHull3D({}).dimension, -1);
}

// The hull marking triangulates only the line ends that are not between their neighbours; the inner region must
// be exactly the one of the hull of all object voxel centres (brute force here), with the same facets, on a
// rotated anisotropic grid, and the labelled region must hold every labelled voxel. The shapes: a cut shell, a
// non-convex union of random balls (concave runs of line ends), and a thin rotated slab (lines of one voxel).
TEST(RegionMarkingFilter, HullOfLineEndsEqualsHullOfAllVoxels)
{
  std::mt19937                           random(11);
  std::uniform_real_distribution<double> coordinate(-12.0, 12.0);
  std::vector<std::array<double, 4>>     balls;
  for (int b = 0; b < 6; ++b)
  {
    balls.push_back({ coordinate(random), coordinate(random), coordinate(random), 3.0 + 0.3 * coordinate(random) });
  }
  const Shape blobs = [&](const PointType & p) -> unsigned char {
    for (const auto & b : balls)
    {
      const double d[3] = { p[0] - b[0], p[1] - b[1], p[2] - b[2] };
      if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= b[3] * b[3])
      {
        return 1;
      }
    }
    return 0;
  };
  const Shape slab = [](const PointType & p) -> unsigned char {
    return std::abs(0.6 * p[0] - 0.48 * p[1] + 0.64 * p[2]) <= 0.45 && Radius(p) < 15.0;
  };
  // Each shape with the fewest inner voxels it must have (a slab's hull holds hardly any voxel it does not).
  const std::vector<std::tuple<const char *, Shape, std::size_t>> shapes{ { "cut shell", ShellShape(4.0), 1000 },
                                                                          { "random balls", blobs, 1000 },
                                                                          { "thin slab", slab, 0 } };
  for (const auto & [name, shape, minimumInner] : shapes)
  {
    auto image = MakeImageAround(22.0, { 1.0, 0.8, 1.3 }, AxisRotation({ 2.0, -1.0, 3.0 }, 25.0));
    Voxelise(image.GetPointer(), shape);
    FilterType::Pointer filter;
    auto                output = Mark(image, InnerRegion::Hull, 0.0, false, &filter);

    std::vector<std::array<double, 3>>                points;
    itk::ImageRegionIteratorWithIndex<LabelImageType> it(image, image->GetBufferedRegion());
    for (; !it.IsAtEnd(); ++it)
    {
      if (it.Get() == 1)
      {
        PointType p;
        image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
        points.push_back({ p[0], p[1], p[2] });
      }
    }
    const itk::SMSMConvexHull3D hull = itk::SMSMComputeConvexHull3D(points);
    ASSERT_EQ(hull.dimension, 3) << name;
    ASSERT_EQ(hull.trianglePlanes.size(), hull.triangles.size()) << name;
    const double tolerance = 1e-6 * 0.8;
    const auto & labelled = filter->GetLabelledRegion();
    std::size_t  inner = 0, differences = 0, outsideLabelled = 0;
    for (itk::ImageRegionIteratorWithIndex<LabelImageType> out(output, output->GetBufferedRegion()); !out.IsAtEnd();
         ++out)
    {
      PointType p;
      output->TransformIndexToPhysicalPoint(out.GetIndex(), p);
      bool inside = true;
      for (const auto & plane : hull.planes)
      {
        inside = inside && plane[0] * p[0] + plane[1] * p[1] + plane[2] * p[2] <= plane[3] + tolerance;
      }
      const bool expectedInner = inside && image->GetPixel(out.GetIndex()) != 1;
      inner += expectedInner;
      differences += (expectedInner != (out.Get() == 2));
      outsideLabelled += (out.Get() != 0 && !labelled.IsInside(out.GetIndex()));
    }
    std::cout << name << ": object voxels " << points.size() << ", hull planes (all voxels) " << hull.planes.size()
              << ", (filter) " << filter->GetNumberOfHullPlanes() << "; inner voxels " << inner << ", differences "
              << differences << std::endl;
    EXPECT_GE(inner, minimumInner) << name;
    EXPECT_EQ(differences, 0u) << name;
    EXPECT_EQ(outsideLabelled, 0u) << name;
  }
}

// The hull of a triangular prism of three rods along the first axis: its inner region is the three voxels
// between the rods in every cross-section, 3 x length voxels, on a short and on a long grid (the rods lie in the
// hull's facets, which the marking must not leak through).
TEST(RegionMarkingFilter, HullOfAPrismOnShortAndVeryLongGrids)
{
  for (const unsigned int length : { 1000u, 1u << 16 })
  {
    auto image =
      MakeImage({ { length + 2, 5, 5 } }, { { 0.5, 1.0, 1.0 } }, { { 0.0, 0.0, 0.0 } }, DirectionType::GetIdentity());
    unsigned char * buffer = image->GetBufferPointer();
    const auto      at = [&](unsigned int x, unsigned int y, unsigned int z) -> unsigned char & {
      return buffer[x + (length + 2) * (y + 5 * z)];
    };
    for (unsigned int x = 1; x <= length; ++x)
    {
      at(x, 1, 1) = 1; // the rods at (y, z) = (1, 1), (3, 1) and (1, 3)
      at(x, 3, 1) = 1;
      at(x, 1, 3) = 1;
    }
    FilterType::Pointer filter;
    auto                output = Mark(image, InnerRegion::Hull, 0.0, false, &filter);
    EXPECT_EQ(filter->GetNumberOfObjectVoxels(), 3u * length) << length;
    EXPECT_EQ(filter->GetNumberOfInnerVoxels(), 3u * length) << length;
    // The inner voxels: (2, 1), (1, 2) and (2, 2) of every cross-section with the rods.
    for (const unsigned int x : { 1u, length / 2, length })
    {
      const unsigned char * b = output->GetBufferPointer();
      const auto            label = [&](unsigned int y, unsigned int z) { return b[x + (length + 2) * (y + 5 * z)]; };
      EXPECT_EQ(label(2, 1), FilterType::InnerLabel) << length << " x " << x;
      EXPECT_EQ(label(1, 2), FilterType::InnerLabel) << length << " x " << x;
      EXPECT_EQ(label(2, 2), FilterType::InnerLabel) << length << " x " << x;
      EXPECT_EQ(label(3, 3), 0) << length << " x " << x;
    }
  }
}
