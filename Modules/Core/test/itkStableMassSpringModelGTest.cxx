/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "detail/itkSMSMPointLocator.h"
#include "itkSMSMTestModels.h"
#include "itkStableMassSpringModel.h"

#include "gtest/gtest.h"

#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>

namespace
{
using ModelType = itk::StableMassSpringModel;
using itk::SMSMTest::MakeOctahedronModel;
using itk::SMSMTest::Point3;

/** Expects Validate() to throw with a message containing every one of `parts`. */
void
ExpectInvalid(const ModelType * model, const std::vector<std::string> & parts)
{
  try
  {
    model->Validate();
    ADD_FAILURE() << "Validate() accepted a model with a defect (" << parts.front() << ")";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string what = e.GetDescription();
    std::cout << what << std::endl;
    for (const std::string & part : parts)
    {
      EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' missing in: " << what;
    }
  }
}

ModelType::Pointer
Copy(const ModelType * model)
{
  auto copy = ModelType::New();
  copy->DeepCopy(model);
  return copy;
}

ModelType::Spring
RawSpring(ModelType::MassIndexType a, ModelType::MassIndexType b, double length = 1.0)
{
  ModelType::Spring s;
  s.first = a;
  s.second = b;
  s.restLength = length;
  s.restDirection[0] = 1.0;
  return s;
}
} // namespace

TEST(StableMassSpringModel, AnchorTakesTheCurrentShape)
{
  auto model = MakeOctahedronModel(10.0);
  for (ModelType::Spring & s : model->GetSprings())
  {
    s.restLength = 123.0;
    s.restDirection.Fill(0.0);
  }
  model->GetMasses()[0].position[0] += 2.5;
  model->Anchor();
  for (std::size_t i = 0; i < model->GetNumberOfSprings(); ++i)
  {
    const ModelType::Spring &   s = model->GetSpring(i);
    const ModelType::VectorType d = model->GetMass(s.second).position - model->GetMass(s.first).position;
    EXPECT_NEAR(s.restLength, d.GetNorm(), 1e-12) << "spring " << i;
    for (unsigned int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(s.restDirection[k], d[k] / d.GetNorm(), 1e-12) << "spring " << i;
    }
  }
  EXPECT_NO_THROW(model->Validate());
  // Coinciding masses cannot be anchored.
  model->GetMasses()[0].position = model->GetMasses()[2].position;
  EXPECT_THROW(model->Anchor(), itk::ExceptionObject);
}

TEST(StableMassSpringModel, ValidateNamesEachDefect)
{
  const auto good = MakeOctahedronModel(10.0);
  ASSERT_NO_THROW(good->Validate());
  ASSERT_EQ(good->GetNumberOfSprings(), 18u);
  ASSERT_EQ(good->GetNumberOfFaces(), 8u);
  ASSERT_EQ(good->GetNumberOfMasses(), 7u);
  {
    auto m = Copy(good);
    m->AddSpring(RawSpring(0, 99));
    ExpectInvalid(m, { "spring 18", "does not exist" });
  }
  {
    auto m = Copy(good);
    m->AddSpring(RawSpring(3, 3));
    ExpectInvalid(m, { "spring 18", "itself" });
  }
  {
    // Spring 0 joins masses 0 and 2; a duplicate in the same and in the opposite order.
    const ModelType::Spring first = good->GetSpring(0);
    for (const bool swap : { false, true })
    {
      auto              m = Copy(good);
      ModelType::Spring s = first;
      if (swap)
      {
        std::swap(s.first, s.second);
        s.restDirection = -s.restDirection;
      }
      m->AddSpring(s);
      ExpectInvalid(m, { "spring 18", "duplicates spring 0" });
    }
  }
  {
    auto            m = Copy(good);
    ModelType::Mass twin = m->GetMass(0);
    const auto      t = m->AddMass(twin);
    m->AddSpring(t, 0); // zero length: rest length 0
    ExpectInvalid(m, { "spring 18", "rest length 0" });
  }
  {
    auto m = Copy(good);
    m->AddFace(0, 0, 2);
    ExpectInvalid(m, { "face 8", "repeats a mass" });
  }
  {
    auto            m = Copy(good);
    ModelType::Mass a = m->GetMass(0);
    ModelType::Mass b = a;
    ModelType::Mass c = a;
    b.position[1] += 1.0;
    c.position[1] += 2.0; // collinear
    const auto ia = m->AddMass(a);
    const auto ib = m->AddMass(b);
    const auto ic = m->AddMass(c);
    m->AddFace(ia, ib, ic);
    ExpectInvalid(m, { "face 8", "area is zero" });
  }
  {
    auto m = Copy(good);
    m->AddFace(0, 2, 6); // mass 6 is the volumetric core
    ExpectInvalid(m, { "face 8", "spans several sensor groups" });
  }
  {
    auto m = Copy(good);
    m->GetMasses()[4].group = 7;
    ExpectInvalid(m, { "mass 4", "group 7" });
  }
  {
    auto m = Copy(good);
    m->GetMasses()[3].position[1] = std::numeric_limits<double>::quiet_NaN();
    ExpectInvalid(m, { "mass 3", "non-finite" });
  }
  {
    auto m = Copy(good);
    m->AddFace(0, 2, 99);
    ExpectInvalid(m, { "face 8", "does not exist" });
  }
}

TEST(StableMassSpringModel, StatisticsOfAHandBuiltModel)
{
  const auto                  model = MakeOctahedronModel(10.0);
  const ModelType::Statistics stats = model->ComputeStatistics();
  std::cout << "sensors " << stats.sensors << ", springs " << stats.springs << ", mean degree " << stats.meanDegree
            << std::endl;
  EXPECT_EQ(stats.sensors, 7u);
  EXPECT_EQ(stats.springs, 18u);
  EXPECT_EQ(stats.faces, 8u);
  EXPECT_EQ(stats.groups, 2u);
  EXPECT_EQ(stats.interGroupSprings, 6u);
  EXPECT_DOUBLE_EQ(stats.meanDegree, 2.0 * 18 / 7);
  ASSERT_EQ(stats.perGroup.size(), 2u);
  const auto & surface = stats.perGroup[0];
  EXPECT_EQ(surface.name, "surface");
  EXPECT_EQ(surface.sensors, 6u);
  EXPECT_EQ(surface.springs, 12u);
  EXPECT_EQ(surface.links, 6u);
  EXPECT_EQ(surface.faces, 8u);
  EXPECT_DOUBLE_EQ(surface.meanDegree, 5.0); // 4 edges + 1 link per vertex
  const auto & core = stats.perGroup[1];
  EXPECT_EQ(core.sensors, 1u);
  EXPECT_EQ(core.springs, 0u);
  EXPECT_EQ(core.links, 6u);
  EXPECT_EQ(core.faces, 0u);
  EXPECT_DOUBLE_EQ(core.meanDegree, 6.0);
}

TEST(StableMassSpringModel, CheckSurfaceOfClosedAndOpenSurfaces)
{
  const double r = 10.0;
  const auto   model = MakeOctahedronModel(r);
  const auto   check = model->CheckSurface();
  std::cout << "octahedron volume " << check.enclosedVolume << " (exact " << 4.0 / 3.0 * r * r * r << ")" << std::endl;
  EXPECT_TRUE(check.closed);
  EXPECT_TRUE(check.manifold);
  EXPECT_TRUE(check.consistentlyOriented);
  EXPECT_EQ(check.eulerCharacteristic, 2);
  EXPECT_EQ(check.components, 1u);
  EXPECT_EQ(check.boundaryEdges, 0u);
  EXPECT_NEAR(check.enclosedVolume, 4.0 / 3.0 * r * r * r, 1e-9);
  EXPECT_TRUE(model->CheckSurface(0).closed);
  EXPECT_EQ(model->CheckSurface(1).components, 0u); // the core has no faces

  // A tetrahedron with outward faces.
  auto                   tet = ModelType::New();
  ModelType::SensorGroup g;
  g.kind = ModelType::GroupKind::Surface;
  tet->AddGroup(g);
  for (const auto & p : { Point3(0, 0, 0), Point3(2, 0, 0), Point3(0, 2, 0), Point3(0, 0, 2) })
  {
    ModelType::Mass m;
    m.position = p;
    tet->AddMass(m);
  }
  tet->AddFace(0, 2, 1);
  tet->AddFace(0, 1, 3);
  tet->AddFace(0, 3, 2);
  tet->AddFace(1, 2, 3);
  const auto tcheck = tet->CheckSurface();
  EXPECT_TRUE(tcheck.closed && tcheck.manifold && tcheck.consistentlyOriented);
  EXPECT_EQ(tcheck.eulerCharacteristic, 2);
  EXPECT_NEAR(tcheck.enclosedVolume, 8.0 / 6.0, 1e-12);

  // Open: remove a face.
  auto open = Copy(model);
  open->GetFaces().pop_back();
  const auto ocheck = open->CheckSurface();
  EXPECT_FALSE(ocheck.closed);
  EXPECT_EQ(ocheck.boundaryEdges, 3u);
  EXPECT_EQ(ocheck.eulerCharacteristic, 1);
  EXPECT_TRUE(ocheck.manifold);

  // Flipped face: still closed, no longer consistently oriented.
  auto flipped = Copy(model);
  std::swap(flipped->GetFaces()[2].b, flipped->GetFaces()[2].c);
  const auto fcheck = flipped->CheckSurface();
  EXPECT_TRUE(fcheck.closed);
  EXPECT_FALSE(fcheck.consistentlyOriented);
  // Fully inverted: negative volume.
  auto inverted = Copy(model);
  for (auto & f : inverted->GetFaces())
  {
    std::swap(f.b, f.c);
  }
  EXPECT_NEAR(inverted->CheckSurface().enclosedVolume, -4.0 / 3.0 * r * r * r, 1e-9);
  EXPECT_TRUE(inverted->CheckSurface().consistentlyOriented);
  // Two octahedra: two components, Euler characteristic 4.
  auto two = Copy(model);
  two->Append(*MakeOctahedronModel(3.0, Point3(50, 0, 0)));
  EXPECT_EQ(two->CheckSurface().components, 2u);
  EXPECT_EQ(two->CheckSurface().eulerCharacteristic, 4);
}

TEST(StableMassSpringModel, AppendShiftsIndices)
{
  auto       a = MakeOctahedronModel(10.0);
  const auto b = MakeOctahedronModel(5.0, Point3(40, 0, 0));
  const auto offset = a->Append(*b);
  EXPECT_EQ(offset, 7u);
  EXPECT_EQ(a->GetNumberOfMasses(), 14u);
  EXPECT_EQ(a->GetNumberOfGroups(), 4u);
  EXPECT_EQ(a->GetNumberOfSprings(), 36u);
  EXPECT_EQ(a->GetNumberOfFaces(), 16u);
  for (std::size_t i = 0; i < b->GetNumberOfSprings(); ++i)
  {
    EXPECT_EQ(a->GetSpring(18 + i).first, b->GetSpring(i).first + 7);
    EXPECT_EQ(a->GetSpring(18 + i).second, b->GetSpring(i).second + 7);
  }
  for (std::size_t i = 0; i < b->GetNumberOfFaces(); ++i)
  {
    EXPECT_EQ(a->GetFace(8 + i).a, b->GetFace(i).a + 7);
    EXPECT_EQ(a->GetFace(8 + i).c, b->GetFace(i).c + 7);
  }
  for (ModelType::MassIndexType i = 0; i < b->GetNumberOfMasses(); ++i)
  {
    EXPECT_EQ(a->GetMass(7 + i).group, b->GetMass(i).group + 2);
    EXPECT_EQ(a->GetMass(7 + i).position, b->GetMass(i).position);
  }
  EXPECT_EQ(a->GetGroupMasses(2).size(), 6u);
  EXPECT_NO_THROW(a->Validate());
  EXPECT_EQ(a->ComputeStatistics().interGroupSprings, 12u);
}

TEST(SMSMPointLocator, MatchesBruteForce)
{
  std::mt19937                                  random(20240601);
  std::uniform_real_distribution<double>        inside(0.0, 50.0);
  std::uniform_real_distribution<double>        around(-30.0, 80.0);
  std::vector<itk::SMSMPointLocator::PointType> points(600);
  for (auto & p : points)
  {
    p = Point3(inside(random), inside(random), inside(random));
  }
  // Exact duplicates, for ties.
  points[17] = points[5];
  points[401] = points[5];
  itk::SMSMPointLocator locator;
  locator.Build(points, 4.0);
  std::size_t checkedRadius = 0;
  for (int q = 0; q < 300; ++q)
  {
    const auto                                    p = Point3(around(random), around(random), around(random));
    const double                                  radius = 1.0 + 0.05 * q;
    std::vector<itk::SMSMPointLocator::IndexType> expected;
    double                                        bestD2 = std::numeric_limits<double>::infinity();
    itk::SMSMPointLocator::IndexType              best = itk::SMSMPointLocator::InvalidIndex;
    itk::SMSMPointLocator::IndexType              bestOdd = itk::SMSMPointLocator::InvalidIndex;
    double                                        bestOddD2 = bestD2;
    for (std::size_t i = 0; i < points.size(); ++i)
    {
      const double d2 = p.SquaredEuclideanDistanceTo(points[i]);
      if (d2 <= radius * radius)
      {
        expected.push_back(static_cast<itk::SMSMPointLocator::IndexType>(i));
      }
      if (d2 < bestD2)
      {
        bestD2 = d2;
        best = static_cast<itk::SMSMPointLocator::IndexType>(i);
      }
      if (i % 2 == 1 && d2 < bestOddD2)
      {
        bestOddD2 = d2;
        bestOdd = static_cast<itk::SMSMPointLocator::IndexType>(i);
      }
    }
    EXPECT_EQ(locator.FindWithinRadius(p, radius), expected) << "query " << q;
    checkedRadius += expected.size();
    EXPECT_EQ(locator.FindClosest(p), best) << "query " << q << " at " << p;
    EXPECT_EQ(locator.FindClosest(p, [](itk::SMSMPointLocator::IndexType i) { return i % 2 == 1; }), bestOdd)
      << "query " << q;
  }
  std::cout << "radius queries found " << checkedRadius << " points in total" << std::endl;
  EXPECT_GT(checkedRadius, 100u);
  // Ties go to the lowest index: three points at the same place.
  EXPECT_EQ(locator.FindClosest(points[5]), 5u);
  EXPECT_EQ(locator.FindClosest(points[401]), 5u);
  EXPECT_EQ(locator.FindClosest(points[5], [](itk::SMSMPointLocator::IndexType i) { return i != 5; }), 17u);
  // Far outside the grid box.
  const auto                       far = Point3(1e4, -1e4, 3e3);
  itk::SMSMPointLocator::IndexType best = 0;
  for (std::size_t i = 1; i < points.size(); ++i)
  {
    if (far.SquaredEuclideanDistanceTo(points[i]) < far.SquaredEuclideanDistanceTo(points[best]))
    {
      best = static_cast<itk::SMSMPointLocator::IndexType>(i);
    }
  }
  EXPECT_EQ(locator.FindClosest(far), best);
  EXPECT_TRUE(locator.FindWithinRadius(far, 10.0).empty());
  EXPECT_EQ(locator.FindClosest(far, [](itk::SMSMPointLocator::IndexType) { return false; }),
            itk::SMSMPointLocator::InvalidIndex);
  itk::SMSMPointLocator empty;
  empty.Build({}, 1.0);
  EXPECT_EQ(empty.FindClosest(far), itk::SMSMPointLocator::InvalidIndex);
  EXPECT_THROW(locator.Build(points, 0.0), itk::ExceptionObject);
}

TEST(StableMassSpringModel, PlacementImageIsCopiedAppendedAndCleared)
{
  using ModelType = itk::StableMassSpringModel;
  ModelType::PlacementImage placement;
  placement.size = { { 3, 3, 2 } };
  placement.spacing.Fill(4.0);
  placement.intensities.assign(placement.GetNumberOfVoxels(), 1.5f);
  placement.mask.assign(placement.GetNumberOfVoxels(), 0);
  placement.mask[4] = 1;
  auto model = ModelType::New();
  EXPECT_FALSE(model->HasPlacementImage());
  model->SetPlacementImage(placement);
  EXPECT_TRUE(model->HasPlacementImage());
  EXPECT_NO_THROW(model->Validate());

  auto copy = ModelType::New();
  copy->DeepCopy(model);
  EXPECT_TRUE(copy->HasPlacementImage());
  EXPECT_EQ(copy->GetPlacementImage().intensities, placement.intensities);

  // Append keeps this model's placement image, or takes the other's when it has none.
  auto appended = ModelType::New();
  appended->Append(*model);
  EXPECT_TRUE(appended->HasPlacementImage());
  auto other = ModelType::New();
  auto second = placement;
  second.intensities.assign(second.GetNumberOfVoxels(), 7.0f);
  other->SetPlacementImage(second);
  appended->Append(*other);
  EXPECT_EQ(appended->GetPlacementImage().intensities[0], 1.5f);

  // Bad ones are refused with the reason.
  auto bad = placement;
  bad.size[2] = 1;
  EXPECT_THROW(model->SetPlacementImage(bad), itk::ExceptionObject);
  bad = placement;
  bad.mask[0] = 2;
  EXPECT_THROW(model->SetPlacementImage(bad), itk::ExceptionObject);
  EXPECT_TRUE(model->HasPlacementImage()) << "a refused image leaves the old one";

  model->RemovePlacementImage();
  EXPECT_FALSE(model->HasPlacementImage());
  copy->Initialize();
  EXPECT_FALSE(copy->HasPlacementImage());
  std::ostringstream text;
  appended->Print(text);
  EXPECT_NE(text.str().find("PlacementImage: 3 x 3 x 2"), std::string::npos);
}
