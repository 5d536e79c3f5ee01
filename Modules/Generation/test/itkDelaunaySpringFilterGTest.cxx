/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkDelaunaySpringFilter.h"
#include "detail/itkSMSMDelaunay.h"
#include "itkSensorCentroidThinningFilter.h"

#include "smsmTestShapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numeric>

namespace
{
using namespace smsmTest;
using ThinningFilterType = itk::SensorCentroidThinningFilter<LabelImageType, FloatImageType>;
using SpringFilterType = itk::DelaunaySpringFilter<LabelImageType>;
using ModelType = itk::StableMassSpringModel;

ModelType::Pointer
Thin(const LabelImageType * image, double radius)
{
  auto filter = ThinningFilterType::New();
  filter->SetInput(image);
  filter->SetRegionLabel(1);
  filter->SetNeighbourhoodRadius(radius);
  filter->Update();
  ModelType::Pointer model = filter->GetOutput();
  model->DisconnectPipeline();
  return model;
}

ModelType::Pointer
Link(const ModelType *      model,
     const LabelImageType * region,
     unsigned int           workUnits = 0,
     SpringFilterType *     configured = nullptr)
{
  SpringFilterType::Pointer filter = configured;
  if (filter.IsNull())
  {
    filter = SpringFilterType::New();
  }
  filter->SetInput(model);
  if (region != nullptr)
  {
    filter->SetRegionImage(region);
  }
  if (workUnits > 0)
  {
    filter->SetNumberOfWorkUnits(workUnits);
  }
  filter->Update();
  ModelType::Pointer output = filter->GetOutput();
  output->DisconnectPipeline();
  return output;
}

/** Number of connected components of the spring graph. */
std::size_t
Components(const ModelType * model)
{
  std::vector<std::size_t> parent(model->GetNumberOfMasses());
  std::iota(parent.begin(), parent.end(), std::size_t{ 0 });
  const auto find = [&](std::size_t i) {
    while (parent[i] != i)
    {
      i = parent[i] = parent[parent[i]];
    }
    return i;
  };
  std::size_t components = parent.size();
  for (const auto & spring : model->GetSprings())
  {
    const std::size_t a = find(spring.first);
    const std::size_t b = find(spring.second);
    if (a != b)
    {
      parent[std::max(a, b)] = std::min(a, b);
      --components;
    }
  }
  return components;
}

/** Springs with a point (sampled every `step` mm) outside the region. */
std::size_t
SpringsLeavingRegion(const ModelType * model, const LabelImageType * region, double step)
{
  std::size_t leaving = 0;
  for (const auto & spring : model->GetSprings())
  {
    const PointType & a = model->GetMass(spring.first).position;
    const PointType & b = model->GetMass(spring.second).position;
    const auto        samples = static_cast<std::size_t>(std::ceil(a.EuclideanDistanceTo(b) / step));
    for (std::size_t k = 0; k <= samples; ++k)
    {
      PointType p;
      for (unsigned int d = 0; d < 3; ++d)
      {
        p[d] = a[d] + (b[d] - a[d]) * static_cast<double>(k) / static_cast<double>(std::max<std::size_t>(1, samples));
      }
      if (LabelAt(region, p) != 1)
      {
        ++leaving;
        break;
      }
    }
  }
  return leaving;
}

ModelType::Pointer
HandBuilt(const std::vector<PointType> & points)
{
  auto                   model = ModelType::New();
  ModelType::SensorGroup group;
  group.name = "hand";
  model->AddGroup(group);
  for (const auto & p : points)
  {
    ModelType::Mass mass;
    mass.position = p;
    model->AddMass(mass);
  }
  return model;
}

LabelImageType::Pointer
MakeHorseshoe()
{
  // Bend radius 6 mm, tube radius 4 mm: a gap of 2 x (6 - 4) = 4 mm between the arms, narrower than the
  // sensor spacing, so Delaunay edges across it are not longer than the local springs.
  auto image =
    MakeImage<LabelImageType>({ 29, 46, 13 }, { 1.0, 1.0, 1.0 }, MakePoint(-14, -32, -6), DirectionType::GetIdentity());
  Voxelise(image, [](const PointType & p) { return InHorseshoe(p, MakePoint(0, 0, 0), 6.0, 4.0, 26.0) ? 1 : 0; });
  return image;
}
} // namespace

TEST(SMSMDelaunayEdges, SmallAndDegenerateSets)
{
  EXPECT_TRUE(itk::SMSMDelaunayEdges({}).empty());
  EXPECT_TRUE(itk::SMSMDelaunayEdges({ MakePoint(1, 2, 3) }).empty());
  auto edges = itk::SMSMDelaunayEdges({ MakePoint(0, 0, 0), MakePoint(1, 0, 0) });
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0], std::make_pair(0u, 1u));
  // A tetrahedron: 6 edges.
  edges = itk::SMSMDelaunayEdges({ MakePoint(0, 0, 0), MakePoint(1, 0, 0), MakePoint(0, 1, 0), MakePoint(0, 0, 1) });
  EXPECT_EQ(edges.size(), 6u);
  // Collinear: the chain only, whatever the input order.
  edges = itk::SMSMDelaunayEdges({ MakePoint(3, 0, 0), MakePoint(0, 0, 0), MakePoint(4, 0, 0), MakePoint(1, 0, 0) });
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> chain{ { 0, 2 }, { 0, 3 }, { 1, 3 } };
  EXPECT_EQ(edges, chain);
  // A coplanar 3x3 grid: a 2D triangulation with 3n - 3 - h = 27 - 3 - 8 = 16 edges.
  std::vector<PointType> plate;
  for (int y = 0; y < 3; ++y)
  {
    for (int x = 0; x < 3; ++x)
    {
      plate.push_back(MakePoint(x, y, 5));
    }
  }
  EXPECT_EQ(itk::SMSMDelaunayEdges(plate).size(), 16u);
  // Duplicates are skipped without crashing; the edges are sorted pairs i < j.
  edges = itk::SMSMDelaunayEdges({ MakePoint(0, 0, 0), MakePoint(1, 0, 0), MakePoint(0, 0, 0), MakePoint(0, 1, 0) });
  EXPECT_EQ(edges.size(), 3u);
  for (const auto & e : edges)
  {
    EXPECT_LT(e.first, e.second);
  }
  EXPECT_TRUE(std::is_sorted(edges.begin(), edges.end()));
  EXPECT_THROW(itk::SMSMDelaunayEdges({ MakePoint(0, 0, 0), MakePoint(std::nan(""), 0, 0) }), itk::ExceptionObject);
}

// 1, 2, 3 sensors, collinear and coplanar hand-built sets: valid springs, no exception.
TEST(DelaunaySpringFilter, SmallHandBuiltModels)
{
  auto one = Link(HandBuilt({ MakePoint(0, 0, 0) }), nullptr);
  EXPECT_EQ(one->GetNumberOfSprings(), 0u);
  one->Validate();

  auto two = Link(HandBuilt({ MakePoint(0, 0, 0), MakePoint(3, 4, 0) }), nullptr);
  ASSERT_EQ(two->GetNumberOfSprings(), 1u);
  EXPECT_DOUBLE_EQ(two->GetSpring(0).restLength, 5.0);
  two->Validate();

  // An obtuse triangle: its long edge exceeds 1.8 x the local spacing, but the minimum degree restores it.
  auto three = Link(HandBuilt({ MakePoint(0, 0, 0), MakePoint(10, 0, 0), MakePoint(5, 1, 0) }), nullptr);
  EXPECT_EQ(three->GetNumberOfSprings(), 3u);
  three->Validate();

  auto collinear = Link(HandBuilt({ MakePoint(0, 0, 0), MakePoint(2, 0, 0), MakePoint(4, 0, 0) }), nullptr);
  EXPECT_EQ(collinear->GetNumberOfSprings(), 2u);
  collinear->Validate();

  std::vector<PointType> grid;
  for (int y = 0; y < 4; ++y)
  {
    for (int x = 0; x < 4; ++x)
    {
      grid.push_back(MakePoint(2.0 * x, 2.0 * y, 0));
    }
  }
  auto plate = Link(HandBuilt(grid), nullptr);
  plate->Validate();
  EXPECT_EQ(Components(plate), 1u);
  for (const auto & spring : plate->GetSprings())
  {
    EXPECT_LE(spring.restLength, 2.0 * std::sqrt(2.0) + 1e-9);
    EXPECT_TRUE(std::isfinite(spring.restDirection[0]));
  }
  std::cout << "4x4 coplanar grid: " << plate->GetNumberOfSprings() << " springs" << std::endl;
}

// A horseshoe: no spring leaves the region, the group is connected.
TEST(DelaunaySpringFilter, HorseshoeSpringsStayInside)
{
  auto region = MakeHorseshoe();
  auto sensors = Thin(region, 5.0);
  auto filter = SpringFilterType::New();
  auto model = Link(sensors, region, 0, filter);
  model->Validate();
  const auto statistics = model->ComputeStatistics();
  const auto leaving = SpringsLeavingRegion(model, region, 0.1);
  std::cout << "horseshoe: " << model->GetNumberOfMasses() << " sensors, " << model->GetNumberOfSprings()
            << " springs (Delaunay " << filter->GetNumberOfDelaunayEdges() << ", pruned long "
            << filter->GetNumberOfLongEdgesPruned() << ", pruned outside " << filter->GetNumberOfOutsideEdgesPruned()
            << ", restored " << filter->GetNumberOfEdgesRestored() << ", added for degree "
            << filter->GetNumberOfEdgesAddedForDegree() << "), mean degree " << statistics.meanDegree
            << ", leaving the region " << leaving << ", components " << Components(model) << std::endl;
  EXPECT_EQ(leaving, 0u);
  EXPECT_EQ(Components(model), 1u);
  EXPECT_GT(filter->GetNumberOfOutsideEdgesPruned(), 0u);
  EXPECT_GE(statistics.meanDegree, 3.0);

  // Without the region image, springs cross the gap between the arms.
  auto       unpruned = Link(sensors, nullptr);
  const auto unprunedLeaving = SpringsLeavingRegion(unpruned, region, 0.1);
  std::cout << "without the region image: " << unprunedLeaving << " springs leave the region" << std::endl;
  EXPECT_GT(unprunedLeaving, 0u);
}

// Thin shapes from thinning: a plate one voxel thick and a rod two voxels thick.
TEST(DelaunaySpringFilter, ThinPlateAndRod)
{
  auto plateRegion =
    MakeImage<LabelImageType>({ 50, 40, 7 }, { 1.0, 1.0, 1.0 }, MakePoint(0, 0, 0), DirectionType::GetIdentity());
  Voxelise(plateRegion, [](const PointType & p) {
    return InBox(p, MakePoint(25, 20, 3), { 20.0, 15.0, 0.4 }) ? 1 : 0;
  });
  auto rodRegion =
    MakeImage<LabelImageType>({ 72, 8, 8 }, { 1.0, 1.0, 1.0 }, MakePoint(0, 0, 0), DirectionType::GetIdentity());
  Voxelise(rodRegion, [](const PointType & p) {
    return InBox(p, MakePoint(35.5, 3.5, 3.5), { 29.9, 0.9, 0.9 }) ? 1 : 0;
  });
  for (const auto * region : { plateRegion.GetPointer(), rodRegion.GetPointer() })
  {
    auto sensors = Thin(region, 5.0);
    auto model = Link(sensors, region);
    EXPECT_NO_THROW(model->Validate());
    for (const auto & spring : model->GetSprings())
    {
      EXPECT_TRUE(std::isfinite(spring.restLength) && spring.restLength > 0.0);
    }
    std::cout << (region == plateRegion.GetPointer() ? "plate" : "rod") << ": " << model->GetNumberOfMasses()
              << " sensors, " << model->GetNumberOfSprings() << " springs, mean degree "
              << model->ComputeStatistics().meanDegree << std::endl;
    EXPECT_EQ(Components(model), 1u);
    EXPECT_EQ(SpringsLeavingRegion(model, region, 0.1), 0u);
    EXPECT_GE(model->GetNumberOfSprings(), model->GetNumberOfMasses() - 1);
  }
}

// Separate blobs: joined into one connected group anyway (restored edges across the background).
TEST(DelaunaySpringFilter, SeparateBlobsAreJoined)
{
  auto region =
    MakeImage<LabelImageType>({ 64, 40, 24 }, { 1.0, 1.0, 1.0 }, MakePoint(0, 0, 0), DirectionType::GetIdentity());
  const std::vector<PointType> centres{ MakePoint(10, 10, 12), MakePoint(42, 12, 12), MakePoint(25, 30, 12) };
  const std::vector<double>    radii{ 7.0, 8.0, 6.0 };
  Voxelise(region, [&](const PointType & p) { return InBlobs(p, centres, radii) ? 1 : 0; });
  auto sensors = Thin(region, 4.0);
  auto filter = SpringFilterType::New();
  auto model = Link(sensors, region, 0, filter);
  model->Validate();
  std::cout << "blobs: " << model->GetNumberOfMasses() << " sensors, " << model->GetNumberOfSprings()
            << " springs, restored " << filter->GetNumberOfEdgesRestored() << ", leaving "
            << SpringsLeavingRegion(model, region, 0.1) << std::endl;
  EXPECT_EQ(Components(model), 1u);
  EXPECT_EQ(filter->GetNumberOfEdgesRestored(), 2u);
  EXPECT_EQ(SpringsLeavingRegion(model, region, 0.1), 2u);
}

// An ellipsoid on a rotated anisotropic grid: local springs, bit-identical for any thread count.
TEST(DelaunaySpringFilter, EllipsoidLocalAndThreadIndependent)
{
  auto region = MakeImageAround<LabelImageType>(
    MakePoint(0, 0, 0), { 33.0, 25.0, 19.0 }, { 0.9, 1.3, 1.6 }, RotationMatrix(20.0, -15.0, 30.0));
  Voxelise(region, [](const PointType & p) {
    return InEllipsoid(p, MakePoint(0, 0, 0), { 30.0, 22.0, 16.0 }) ? 1 : 0;
  });
  const double                    radius = 5.0;
  auto                            sensors = Thin(region, radius);
  std::vector<ModelType::Pointer> models;
  for (const unsigned int threads : { 1u, 2u, 4u })
  {
    models.push_back(Link(sensors, region, threads));
  }
  for (std::size_t m = 1; m < models.size(); ++m)
  {
    ASSERT_EQ(models[m]->GetNumberOfSprings(), models[0]->GetNumberOfSprings());
    for (std::size_t s = 0; s < models[0]->GetNumberOfSprings(); ++s)
    {
      EXPECT_EQ(models[m]->GetSpring(s).first, models[0]->GetSpring(s).first);
      EXPECT_EQ(models[m]->GetSpring(s).second, models[0]->GetSpring(s).second);
      EXPECT_EQ(models[m]->GetSpring(s).restLength, models[0]->GetSpring(s).restLength);
    }
    for (std::size_t i = 0; i < models[0]->GetNumberOfMasses(); ++i)
    {
      EXPECT_TRUE(models[m]->GetMass(i).position == models[0]->GetMass(i).position);
    }
  }
  const auto & model = models[0];
  model->Validate();
  std::vector<double> lengths;
  for (const auto & spring : model->GetSprings())
  {
    lengths.push_back(spring.restLength);
  }
  const auto statistics = model->ComputeStatistics();
  std::cout << "ellipsoid: " << model->GetNumberOfMasses() << " sensors, " << model->GetNumberOfSprings()
            << " springs, mean degree " << statistics.meanDegree << ", spring length median " << Quantile(lengths, 0.5)
            << " max " << Quantile(lengths, 1.0) << " mm" << std::endl;
  EXPECT_EQ(Components(model), 1u);
  EXPECT_GE(statistics.meanDegree, 6.0);
  EXPECT_LE(statistics.meanDegree, 16.0);
  EXPECT_LE(Quantile(lengths, 1.0), 2.5 * radius);
  const auto & parameters = model->GetGroup(0).parameters;
  for (const char * key : { "PruneFactor",
                            "MaximumSpringLength",
                            "MinimumDegree",
                            "Stiffness",
                            "DelaunayEdges",
                            "PrunedLong",
                            "PrunedOutside",
                            "Springs",
                            "NeighbourhoodRadius" })
  {
    EXPECT_EQ(parameters.count(key), 1u) << key;
  }
  EXPECT_EQ(parameters.at("SpringRegionLabel"), "1");
}

TEST(DelaunaySpringFilter, AbsoluteLengthAndStiffness)
{
  std::vector<PointType> points;
  for (int x = 0; x < 6; ++x)
  {
    points.push_back(MakePoint(3.0 * x, 0.1 * (x % 2), 0.05 * (x % 3)));
  }
  auto filter = SpringFilterType::New();
  filter->SetMaximumSpringLength(3.5);
  filter->SetStiffness(2.5);
  auto model = Link(HandBuilt(points), nullptr, 0, filter);
  model->Validate();
  EXPECT_EQ(model->GetNumberOfSprings(), 5u);
  for (const auto & spring : model->GetSprings())
  {
    EXPECT_LE(spring.restLength, 3.5);
    EXPECT_EQ(spring.stiffness, 2.5);
  }
}

TEST(DelaunaySpringFilter, BadInputThrows)
{
  {
    auto filter = SpringFilterType::New();
    EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  }
  {
    auto filter = SpringFilterType::New();
    filter->SetInput(HandBuilt({ MakePoint(0, 0, 0), MakePoint(1, 0, 0), MakePoint(0, 0, 0) }));
    try
    {
      filter->Update();
      FAIL() << "no exception for coincident masses";
    }
    catch (const itk::ExceptionObject & e)
    {
      std::cout << e.GetDescription() << std::endl;
      EXPECT_NE(std::string(e.GetDescription()).find("Masses 0 and 2"), std::string::npos);
    }
  }
  {
    auto model = HandBuilt({ MakePoint(0, 0, 0), MakePoint(1, 0, 0) });
    model->AddSpring(0, 1);
    auto filter = SpringFilterType::New();
    filter->SetInput(model);
    EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  }
  {
    auto                   model = HandBuilt({ MakePoint(0, 0, 0) });
    ModelType::SensorGroup second;
    second.name = "second";
    model->AddGroup(second);
    auto filter = SpringFilterType::New();
    filter->SetInput(model);
    EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  }
  {
    auto filter = SpringFilterType::New();
    filter->SetInput(HandBuilt({}));
    EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  }
  {
    // The sensors are not in the given region.
    auto region = MakeHorseshoe();
    auto filter = SpringFilterType::New();
    filter->SetInput(HandBuilt({ MakePoint(100, 0, 0), MakePoint(101, 0, 0) }));
    filter->SetRegionImage(region);
    filter->SetRegionLabel(1);
    EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  }
}

TEST(DelaunaySpringFilter, SetGetAndPrint)
{
  auto filter = SpringFilterType::New();
  EXPECT_EQ(filter->GetPruneFactor(), 1.8);
  EXPECT_EQ(filter->GetMinimumDegree(), 3u);
  EXPECT_EQ(filter->GetStiffness(), 1.0);
  EXPECT_FALSE(filter->GetRegionLabelSet());
  filter->SetPruneFactor(0.5);
  EXPECT_EQ(filter->GetPruneFactor(), 1.0);
  filter->SetStiffness(-1.0);
  EXPECT_EQ(filter->GetStiffness(), 0.0);
  filter->SetRegionLabel(2);
  EXPECT_TRUE(filter->GetRegionLabelSet());
  EXPECT_EQ(filter->GetRegionLabel(), 2);
  std::ostringstream os;
  filter->Print(os);
  EXPECT_NE(os.str().find("PruneFactor: 1"), std::string::npos);
}
