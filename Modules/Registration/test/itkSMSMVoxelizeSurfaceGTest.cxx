/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMVoxelizeSurface.h"

#include "smsmRegistrationTestModels.h"

#include <gtest/gtest.h>

#include <iostream>

namespace
{
using namespace smsmtest;

itk::SMSMVoxelGrid
GridOf(const ImageType * image)
{
  itk::SMSMVoxelGrid grid;
  for (unsigned int a = 0; a < 3; ++a)
  {
    grid.size[a] = image->GetLargestPossibleRegion().GetSize(a);
    grid.origin[a] = image->GetOrigin()[a];
  }
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      grid.physicalToIndex[3 * r + c] = image->GetInverseDirection()[r][c] / image->GetSpacing()[r];
    }
  }
  return grid;
}

/** Dice of a mask against an indicator function of physical points. */
template <typename TInside>
double
Dice(const ImageType * image, const std::vector<unsigned char> & mask, TInside inside)
{
  std::size_t both = 0, a = 0, b = 0, v = 0;
  for (itk::ImageRegionConstIteratorWithIndex<ImageType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd();
       ++it, ++v)
  {
    ImageType::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const bool truth = inside(p);
    both += (truth && mask[v]) ? 1 : 0;
    a += truth ? 1 : 0;
    b += mask[v] ? 1 : 0;
  }
  return 2.0 * both / static_cast<double>(a + b);
}
} // namespace

TEST(SMSMVoxelizeSurface, IcosphereMatchesBall)
{
  const double R = 12.0;
  const V3     centre{ 1.3, -0.7, 0.4 };
  const auto   model = MakeBallModel(R, centre, 3, 100.0, 25.0, false);
  EXPECT_GT(model->CheckSurface().enclosedVolume, 0.0); // outward faces
  for (const bool anisotropic : { false, true })
  {
    const auto image =
      anisotropic ? MakeGrid(40, 0.8, 1.1, 1.5, centre, 33.0, { 1, -1, 2 }) : MakeGrid(32, 1.0, 1.0, 1.0, centre);
    std::vector<unsigned char> mask;
    itk::SMSMVoxelizeModel(*model, GridOf(image), mask);
    const double dice = Dice(image, mask, [&](const ImageType::PointType & p) {
      return std::hypot(p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]) <= R;
    });
    std::cout << (anisotropic ? "anisotropic rotated grid" : "isotropic grid") << ": Dice " << dice << std::endl;
    EXPECT_GE(dice, 0.97);
  }
}

TEST(SMSMVoxelizeSurface, TwoSpheresAndNestedShell)
{
  std::vector<V3>                           vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
  // Two disjoint spheres and, inside the first, a smaller one: parity leaves a hollow shell.
  const V3 c1{ -9, 0, 0 }, c2{ 10, 1, 0 };
  for (const auto & sphere : { std::make_pair(c1, 8.0), std::make_pair(c2, 6.0), std::make_pair(c1, 4.0) })
  {
    std::vector<V3>                           v;
    std::vector<std::array<std::uint32_t, 3>> f;
    MakeIcosphere(sphere.second, 3, sphere.first, v, f);
    const auto offset = static_cast<std::uint32_t>(vertices.size());
    vertices.insert(vertices.end(), v.begin(), v.end());
    for (auto t : f)
    {
      faces.push_back({ t[0] + offset, t[1] + offset, t[2] + offset });
    }
  }
  const auto                 image = MakeGrid(48, 1.0, 1.0, 1.0, { 0, 0, 0 }, 10.0, { 0, 1, 0 });
  std::vector<unsigned char> mask;
  itk::SMSMVoxelizeSurface(vertices, faces, GridOf(image), mask);
  const double dice = Dice(image, mask, [&](const ImageType::PointType & p) {
    const double r1 = std::hypot(p[0] - c1[0], p[1] - c1[1], p[2] - c1[2]);
    const double r2 = std::hypot(p[0] - c2[0], p[1] - c2[1], p[2] - c2[2]);
    return (r1 <= 8.0 && r1 > 4.0) || r2 <= 6.0;
  });
  std::cout << "two spheres, one hollow: Dice " << dice << std::endl;
  EXPECT_GE(dice, 0.95);
  // The hollow centre is empty.
  ImageType::IndexType index;
  ImageType::PointType p;
  for (unsigned int a = 0; a < 3; ++a)
  {
    p[a] = c1[a];
  }
  ASSERT_TRUE(image->TransformPhysicalPointToIndex(p, index));
  EXPECT_EQ(mask[index[0] + 48 * (index[1] + 48 * index[2])], 0);
}

TEST(SMSMVoxelizeSurface, ErrorsAndEmpty)
{
  auto model = ModelType::New();
  model->AddMass(ModelType::Mass{});
  const auto                 image = MakeGrid(8, 1.0, 1.0, 1.0, { 0, 0, 0 });
  std::vector<unsigned char> mask;
  EXPECT_THROW(itk::SMSMVoxelizeModel(*model, GridOf(image), mask), itk::ExceptionObject);
  // A surface entirely outside the grid gives an empty mask.
  const auto ball = MakeBallModel(3.0, { 100, 0, 0 }, 1, 100.0, 25.0, false);
  itk::SMSMVoxelizeModel(*ball, GridOf(image), mask);
  std::size_t count = 0;
  for (auto m : mask)
  {
    count += m;
  }
  EXPECT_EQ(count, 0u);
  EXPECT_EQ(mask.size(), 512u);
}
