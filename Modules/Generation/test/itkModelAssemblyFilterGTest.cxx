/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkModelAssemblyFilter.h"

#include "itkSMSMTestModels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numeric>

namespace
{
using ModelType = itk::StableMassSpringModel;

/** Lattice points (spacing h, centred on the origin) with rMin <= |p| < rMax, springs between lattice neighbours. */
ModelType::Pointer
MakeLatticeGroup(const std::string & name, int label, double rMin, double rMax, double h)
{
  auto                   model = ModelType::New();
  ModelType::SensorGroup group;
  group.name = name;
  group.kind = ModelType::GroupKind::Volumetric;
  group.sourceLabel = label;
  model->AddGroup(group);
  const int n = static_cast<int>(std::ceil(rMax / h));
  for (int z = -n; z <= n; ++z)
  {
    for (int y = -n; y <= n; ++y)
    {
      for (int x = -n; x <= n; ++x)
      {
        ModelType::Mass m;
        m.position[0] = x * h + 0.1 * h; // break the symmetry so closest-sensor ties are rare
        m.position[1] = y * h;
        m.position[2] = z * h;
        const double r = m.position.GetVectorFromOrigin().GetNorm();
        if (r >= rMin && r < rMax)
        {
          model->AddMass(m);
        }
      }
    }
  }
  const auto & masses = model->GetMasses();
  for (ModelType::MassIndexType i = 0; i < masses.size(); ++i)
  {
    for (ModelType::MassIndexType j = i + 1; j < masses.size(); ++j)
    {
      if (masses[i].position.EuclideanDistanceTo(masses[j].position) < 1.01 * h)
      {
        model->AddSpring(i, j);
      }
    }
  }
  model->Anchor();
  return model;
}

/** Points on a sphere (Fibonacci spiral), as a surface group with springs between successive points. */
ModelType::Pointer
MakeSphereSurfaceGroup(const std::string & name, int label, double radius, unsigned int count)
{
  auto                   model = ModelType::New();
  ModelType::SensorGroup group;
  group.name = name;
  group.kind = ModelType::GroupKind::Surface;
  group.sourceLabel = label;
  model->AddGroup(group);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (unsigned int i = 0; i < count; ++i)
  {
    const double    z = 1.0 - 2.0 * (i + 0.5) / count;
    const double    r = std::sqrt(1.0 - z * z);
    ModelType::Mass m;
    m.sensorKind = ModelType::SensorKind::Contour;
    m.position[0] = radius * r * std::cos(golden * i);
    m.position[1] = radius * r * std::sin(golden * i);
    m.position[2] = radius * z;
    model->AddMass(m);
    if (i > 0)
    {
      model->AddSpring(i - 1, i);
    }
  }
  model->Anchor();
  return model;
}

} // namespace

TEST(ModelAssemblyFilter, VentricleLikeAssembly)
{
  const double h = 4.0;
  auto         pool = MakeLatticeGroup("pool", 2, 0.0, 10.0, h);
  auto         wall = MakeLatticeGroup("wall", 1, 12.0, 20.0, h);
  auto         surface = MakeSphereSurfaceGroup("wall-surface", 1, 21.0, 120);
  auto         assembly = itk::ModelAssemblyFilter::New();
  // Surface first: group order must not matter for the surface-to-volume matching.
  assembly->AddInput(surface);
  assembly->AddInput(wall);
  assembly->AddInput(pool);
  assembly->Update();
  const ModelType * model = assembly->GetOutput();
  ASSERT_NO_THROW(model->Validate());
  ASSERT_EQ(model->GetNumberOfGroups(), 3u);
  EXPECT_EQ(model->GetNumberOfMasses(),
            pool->GetNumberOfMasses() + wall->GetNumberOfMasses() + surface->GetNumberOfMasses());
  const auto stats = model->ComputeStatistics();
  std::cout << "masses " << stats.sensors << ", springs " << stats.springs << ", mean degree " << stats.meanDegree
            << ", volumetric links " << assembly->GetNumberOfVolumetricLinks() << ", surface links "
            << assembly->GetNumberOfSurfaceLinks() << std::endl;

  const ModelType::GroupIndexType surfaceGroup = model->FindGroup("wall-surface");
  const ModelType::GroupIndexType wallGroup = model->FindGroup("wall");
  const ModelType::GroupIndexType poolGroup = model->FindGroup("pool");
  std::vector<int>                surfaceLinks(model->GetNumberOfMasses(), 0);
  double                          longestVolumetricLink = 0.0;
  for (std::size_t s = 0; s < model->GetNumberOfSprings(); ++s)
  {
    const auto & spring = model->GetSpring(s);
    const auto   groups = model->GetSpringGroups(s);
    if (groups.first == groups.second)
    {
      continue;
    }
    const auto & a = model->GetMass(spring.first);
    const auto & b = model->GetMass(spring.second);
    if (groups.first == surfaceGroup || groups.second == surfaceGroup)
    {
      // Surface links go to the wall (same source label), never to the pool.
      const auto other = groups.first == surfaceGroup ? groups.second : groups.first;
      EXPECT_EQ(other, wallGroup);
      ++surfaceLinks[groups.first == surfaceGroup ? spring.first : spring.second];
      continue;
    }
    // Border links join the facing parts: the pool's outer layer and the wall's inner layer.
    const auto & poolMass = a.group == poolGroup ? a : b;
    const auto & wallMass = a.group == poolGroup ? b : a;
    EXPECT_GT(poolMass.position.GetVectorFromOrigin().GetNorm(), 10.0 - 1.5 * h);
    EXPECT_LT(wallMass.position.GetVectorFromOrigin().GetNorm(), 12.0 + 1.5 * h);
    longestVolumetricLink = std::max(longestVolumetricLink, a.position.EuclideanDistanceTo(b.position));
  }
  std::cout << "longest volumetric link " << longestVolumetricLink << " mm" << std::endl;
  EXPECT_GT(assembly->GetNumberOfVolumetricLinks(), 10u);
  EXPECT_LE(longestVolumetricLink, 2.5 * h * 1.0001);
  for (ModelType::MassIndexType i = 0; i < model->GetNumberOfMasses(); ++i)
  {
    if (model->GetMass(i).group == surfaceGroup)
    {
      EXPECT_EQ(surfaceLinks[i], 1) << "surface mass " << i;
    }
  }
  EXPECT_EQ(assembly->GetNumberOfSurfaceLinks(), surface->GetNumberOfMasses());
  EXPECT_EQ(itk::SMSMTest::CountSpringComponents(*model), 1u);
  // The rest state is the assembled shape.
  for (const auto & spring : model->GetSprings())
  {
    const auto d = model->GetMass(spring.second).position - model->GetMass(spring.first).position;
    EXPECT_DOUBLE_EQ(spring.restLength, d.GetNorm());
    EXPECT_LT((spring.restDirection - d / d.GetNorm()).GetNorm(), 1e-12);
  }
}

TEST(ModelAssemblyFilter, DistantGroupsAreNotLinked)
{
  auto a = MakeLatticeGroup("a", 1, 0.0, 8.0, 4.0);
  auto b = MakeLatticeGroup("b", 2, 0.0, 8.0, 4.0);
  for (auto & m : b->GetMasses())
  {
    m.position[0] += 100.0;
  }
  b->Anchor();
  auto assembly = itk::ModelAssemblyFilter::New();
  assembly->AddInput(a);
  assembly->AddInput(b);
  assembly->Update();
  EXPECT_EQ(assembly->GetNumberOfVolumetricLinks(), 0u);
  EXPECT_EQ(assembly->GetOutput()->ComputeStatistics().interGroupSprings, 0u);
  // With an explicit adjacency distance that reaches, they are joined.
  assembly->SetAdjacencyDistance(200.0);
  assembly->Update();
  EXPECT_GT(assembly->GetNumberOfVolumetricLinks(), 0u);
}

TEST(ModelAssemblyFilter, Deterministic)
{
  auto pool = MakeLatticeGroup("pool", 2, 0.0, 10.0, 4.0);
  auto wall = MakeLatticeGroup("wall", 1, 12.0, 20.0, 4.0);
  auto run = [&]() {
    auto assembly = itk::ModelAssemblyFilter::New();
    assembly->AddInput(wall);
    assembly->AddInput(pool);
    assembly->Update();
    std::vector<std::pair<unsigned, unsigned>> springs;
    for (const auto & s : assembly->GetOutput()->GetSprings())
    {
      springs.emplace_back(s.first, s.second);
    }
    return springs;
  };
  EXPECT_EQ(run(), run());
}

TEST(ModelAssemblyFilter, BadInput)
{
  auto assembly = itk::ModelAssemblyFilter::New();
  EXPECT_THROW(assembly->Update(), itk::ExceptionObject);
  auto                   empty = ModelType::New();
  ModelType::SensorGroup g;
  g.name = "empty";
  empty->AddGroup(g);
  assembly->AddInput(empty);
  EXPECT_THROW(assembly->Update(), itk::ExceptionObject);
}
