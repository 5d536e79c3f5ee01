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

TEST(SMSMRefineSurface, CoarseSphereMovesOntoTheSphere)
{
  // A coarse icosphere (42 vertices, edges of about 0.6 R) has flat faces that cut deep inside the
  // sphere; curved refinement keeps the vertices and puts the new ones close to the sphere.
  const double                              R = 10.0;
  const V3                                  centre{ 0.5, -1.0, 2.0 };
  std::vector<V3>                           vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
  MakeIcosphere(R, 1, centre, vertices, faces);
  const std::vector<V3> original = vertices;
  auto                  radialError = [&](const std::vector<V3> & v, std::size_t first) {
    double worst = 0.0;
    for (std::size_t i = first; i < v.size(); ++i)
    {
      worst = std::max(worst, std::abs(std::hypot(v[i][0] - centre[0], v[i][1] - centre[1], v[i][2] - centre[2]) - R));
    }
    return worst;
  };
  // Flat midpoints for comparison: the error the flat faces make.
  double flatError = 0.0;
  for (const auto & t : faces)
  {
    for (unsigned int s = 0; s < 3; ++s)
    {
      const V3 & a = vertices[t[s]];
      const V3 & b = vertices[t[(s + 1) % 3]];
      const V3   m{ 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2]) };
      flatError = std::max(flatError, std::abs(std::hypot(m[0] - centre[0], m[1] - centre[1], m[2] - centre[2]) - R));
    }
  }
  itk::SMSMRefineSurface(vertices, faces, 2);
  const double refinedError = radialError(vertices, original.size());
  std::cout << "coarse icosphere R " << R << ": flat edge midpoints off the sphere by up to " << flatError
            << " mm, refined vertices (2 rounds) by up to " << refinedError << " mm" << std::endl;
  EXPECT_EQ(faces.size(), 80u * 16u);
  EXPECT_EQ(vertices.size(), 42u + 120u + 480u);
  for (std::size_t i = 0; i < original.size(); ++i)
  {
    EXPECT_EQ(vertices[i], original[i]) << "vertex " << i << " moved";
  }
  EXPECT_GT(flatError, 0.04 * R);
  EXPECT_LT(refinedError, 0.25 * flatError);

  // The voxelised volume follows: flat faces lose volume, refined ones recover most of it.
  const auto image = MakeGrid(40, 0.7, 0.7, 0.7, centre, 20.0, { 1, 2, 3 });
  auto       ballDice = [&](const std::vector<V3> & v, const std::vector<std::array<std::uint32_t, 3>> & f) {
    std::vector<unsigned char> mask;
    itk::SMSMVoxelizeSurface(v, f, GridOf(image), mask);
    return Dice(image, mask, [&](const ImageType::PointType & p) {
      return std::hypot(p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]) <= R;
    });
  };
  std::vector<V3>                           flatVertices;
  std::vector<std::array<std::uint32_t, 3>> flatFaces;
  MakeIcosphere(R, 1, centre, flatVertices, flatFaces);
  const double flatDice = ballDice(flatVertices, flatFaces);
  const double refinedDice = ballDice(vertices, faces);
  std::cout << "ball Dice: flat faces " << flatDice << ", refined " << refinedDice << std::endl;
  EXPECT_GT(refinedDice, flatDice + 0.02);
  EXPECT_GT(refinedDice, 0.98);
}

TEST(SMSMRefineSurface, FlatPartsStayFlatAndZeroLevelsIsIdentity)
{
  // Zero rounds change nothing.
  std::vector<V3>                           vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
  MakeIcosphere(1.0, 0, { 0, 0, 0 }, vertices, faces);
  auto sameVertices = vertices;
  auto sameFaces = faces;
  itk::SMSMRefineSurface(sameVertices, sameFaces, 0);
  EXPECT_EQ(sameVertices, vertices);
  EXPECT_EQ(sameFaces, faces);

  // A sheared plane grid (open surface): every new vertex lies in the plane z = 3.
  std::vector<V3>                           plane;
  std::vector<std::array<std::uint32_t, 3>> planeFaces;
  const unsigned int                        n = 6;
  for (unsigned int j = 0; j <= n; ++j)
  {
    for (unsigned int i = 0; i <= n; ++i)
    {
      plane.push_back({ 1.5 * i + 0.1 * j, 1.3 * j, 3.0 });
    }
  }
  for (unsigned int j = 0; j < n; ++j)
  {
    for (unsigned int i = 0; i < n; ++i)
    {
      const std::uint32_t a = j * (n + 1) + i;
      planeFaces.push_back({ a, a + 1, a + n + 2 });
      planeFaces.push_back({ a, a + n + 2, a + n + 1 });
    }
  }
  itk::SMSMRefineSurface(plane, planeFaces, 3);
  double worst = 0.0;
  for (const V3 & v : plane)
  {
    worst = std::max(worst, std::abs(v[2] - 3.0));
  }
  std::cout << "plane refined 3 rounds: " << plane.size() << " vertices, largest offset from the plane " << worst
            << std::endl;
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ(planeFaces.size(), 2u * n * n * 64u);

  std::vector<std::array<std::uint32_t, 3>> bad{ { 0, 1, 99 } };
  std::vector<V3>                           few(3, V3{ 0, 0, 0 });
  EXPECT_THROW(itk::SMSMRefineSurface(few, bad, 1), itk::ExceptionObject);
}
