/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSensorCentroidThinningFilter.h"

#include "smsmTestShapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numeric>
#include <random>

namespace
{
using namespace smsmTest;
using ThinningFilterType = itk::SensorCentroidThinningFilter<LabelImageType, FloatImageType>;
using ModelType = itk::StableMassSpringModel;

const std::array<double, 3> ellipsoidAxes{ 30.0, 22.0, 16.0 };

LabelImageType::Pointer
MakeEllipsoidImage(const std::array<double, 3> & spacing, const DirectionType & direction)
{
  auto image = MakeImageAround<LabelImageType>(MakePoint(0, 0, 0), { 33.0, 25.0, 19.0 }, spacing, direction);
  Voxelise(image, [](const PointType & p) { return InEllipsoid(p, MakePoint(0, 0, 0), ellipsoidAxes) ? 1 : 0; });
  return image;
}

ModelType::Pointer
Thin(const LabelImageType * image, double radius, unsigned int workUnits = 0, ThinningFilterType * configured = nullptr)
{
  ThinningFilterType::Pointer filter = configured;
  if (filter.IsNull())
  {
    filter = ThinningFilterType::New();
  }
  filter->SetInput(image);
  filter->SetRegionLabel(1);
  filter->SetNeighbourhoodRadius(radius);
  if (workUnits > 0)
  {
    filter->SetNumberOfWorkUnits(workUnits);
  }
  filter->Update();
  ModelType::Pointer model = filter->GetOutput();
  model->DisconnectPipeline();
  return model;
}

std::vector<PointType>
Positions(const ModelType * model)
{
  std::vector<PointType> points;
  for (const auto & mass : model->GetMasses())
  {
    points.push_back(mass.position);
  }
  return points;
}

std::size_t
CountOutside(const LabelImageType * image, const std::vector<PointType> & points)
{
  std::size_t outside = 0;
  for (const auto & p : points)
  {
    outside += (LabelAt(image, p) != 1);
  }
  return outside;
}
} // namespace

// The final density depends on the radius: count * radius^3 / volume stays constant; the sensors are evenly
// spread (nearest-neighbour distances) and all inside the region.
TEST(SensorCentroidThinningFilter, EllipsoidDensityScalesWithRadius)
{
  auto                image = MakeEllipsoidImage({ 1.0, 1.0, 1.0 }, DirectionType::GetIdentity());
  const double        volume = EllipsoidVolume(ellipsoidAxes);
  std::vector<double> normalised;
  for (const double radius : { 4.0, 6.0, 8.0 })
  {
    auto filter = ThinningFilterType::New();
    auto model = Thin(image, radius, 0, filter);
    model->Validate();
    const auto   points = Positions(model);
    const double density = static_cast<double>(points.size()) * radius * radius * radius / volume;
    normalised.push_back(density);
    const auto   nn = NearestNeighbourDistances(points);
    const double median = Quantile(nn, 0.5);
    const double p10 = Quantile(nn, 0.1);
    const double p90 = Quantile(nn, 0.9);
    std::cout << "radius " << radius << " mm: seeds " << filter->GetNumberOfSeeds() << ", iterations "
              << filter->GetNumberOfIterations() << (filter->GetConverged() ? " (converged)" : " (cap)") << ", sensors "
              << points.size() << ", count*r^3/V " << density << ", NN median " << median << " mm (p10 " << p10 / median
              << "x, p90 " << p90 / median << "x)" << std::endl;
    EXPECT_TRUE(filter->GetConverged());
    EXPECT_EQ(CountOutside(image, points), 0u);
    EXPECT_GE(p10, 0.6 * median);
    EXPECT_LE(p90, 1.4 * median);
    // Sensors are about a radius apart: closer ones would still attract each other.
    EXPECT_GT(median, 0.8 * radius);
    EXPECT_LT(median, 2.0 * radius);
  }
  const double mean = std::accumulate(normalised.begin(), normalised.end(), 0.0) / normalised.size();
  std::cout << "mean count*r^3/V " << mean << " (tolerance +-25%)" << std::endl;
  for (const double d : normalised)
  {
    EXPECT_NEAR(d, mean, 0.25 * mean);
  }
}

// The density depends mainly on the radius; the seed spacing changes it a little (measured about +20% for
// seeds at radius/6 and -11% at radius/2 against the default radius/4): tolerance +-25%.
TEST(SensorCentroidThinningFilter, DensityDependsWeaklyOnSeedSpacing)
{
  auto                image = MakeEllipsoidImage({ 1.0, 1.0, 1.0 }, DirectionType::GetIdentity());
  std::vector<double> counts;
  for (const double seedSpacing : { 0.0, 1.0, 3.0 })
  {
    auto filter = ThinningFilterType::New();
    filter->SetSeedSpacing(seedSpacing);
    auto model = Thin(image, 6.0, 0, filter);
    counts.push_back(static_cast<double>(model->GetNumberOfMasses()));
    std::cout << "seed spacing " << filter->GetEffectiveSeedSpacing() << " mm: seeds " << filter->GetNumberOfSeeds()
              << ", sensors " << model->GetNumberOfMasses() << std::endl;
  }
  for (const double c : counts)
  {
    EXPECT_NEAR(c, counts[0], 0.25 * counts[0]);
  }
}

// A rod 2 voxels thick keeps sensors along its whole length.
TEST(SensorCentroidThinningFilter, ThinRodKeepsItsLength)
{
  auto image =
    MakeImage<LabelImageType>({ 72, 8, 8 }, { 1.0, 1.0, 1.0 }, MakePoint(0, 0, 0), DirectionType::GetIdentity());
  // Voxel centres x = 6..65 (60 mm), y, z = 3..4 (2 voxels).
  const std::size_t voxels = Voxelise(image, [](const PointType & p) {
    return InBox(p, MakePoint(35.5, 3.5, 3.5), { 29.9, 0.9, 0.9 }) ? 1 : 0;
  });
  ASSERT_EQ(voxels, 60u * 4u);
  const double radius = 6.0;
  auto         model = Thin(image, radius);
  auto         points = Positions(model);
  ASSERT_GE(points.size(), 2u);
  std::vector<double> xs;
  for (const auto & p : points)
  {
    xs.push_back(p[0]);
  }
  std::sort(xs.begin(), xs.end());
  double gap = 0.0;
  for (std::size_t i = 1; i < xs.size(); ++i)
  {
    gap = std::max(gap, xs[i] - xs[i - 1]);
  }
  std::cout << "rod: sensors " << points.size() << ", first x " << xs.front() << ", last x " << xs.back()
            << ", largest gap " << gap << " mm" << std::endl;
  EXPECT_EQ(CountOutside(image, points), 0u);
  EXPECT_LE(xs.front(), 6.0 + radius);
  EXPECT_GE(xs.back(), 65.0 - radius);
  EXPECT_LE(gap, 2.0 * radius);
  EXPECT_GE(points.size(), 5u);
}

// Separate blobs all keep sensors, including a tiny one.
TEST(SensorCentroidThinningFilter, SeparateBlobsKeepSensors)
{
  auto image =
    MakeImage<LabelImageType>({ 64, 40, 24 }, { 1.0, 1.0, 1.0 }, MakePoint(0, 0, 0), DirectionType::GetIdentity());
  const std::vector<PointType> centres{
    MakePoint(10, 10, 12), MakePoint(40, 12, 12), MakePoint(25, 30, 12), MakePoint(56, 32, 12)
  };
  const std::vector<double> radii{ 6.0, 8.0, 5.0, 1.0 };
  Voxelise(image, [&](const PointType & p) { return InBlobs(p, centres, radii) ? 1 : 0; });
  auto model = Thin(image, 6.0);
  auto points = Positions(model);
  EXPECT_EQ(CountOutside(image, points), 0u);
  for (std::size_t b = 0; b < centres.size(); ++b)
  {
    std::size_t inBlob = 0;
    for (const auto & p : points)
    {
      inBlob += p.EuclideanDistanceTo(centres[b]) <= radii[b] + 0.5;
    }
    std::cout << "blob " << b << " (radius " << radii[b] << " mm): " << inBlob << " sensors" << std::endl;
    EXPECT_GE(inBlob, 1u);
  }
}

// A plate one voxel thick, tilted with respect to nothing: sensors stay in the plate.
TEST(SensorCentroidThinningFilter, OneVoxelPlate)
{
  auto image =
    MakeImage<LabelImageType>({ 50, 40, 7 }, { 1.0, 1.0, 1.0 }, MakePoint(0, 0, 0), DirectionType::GetIdentity());
  Voxelise(image, [](const PointType & p) { return InBox(p, MakePoint(25, 20, 3), { 20.0, 15.0, 0.4 }) ? 1 : 0; });
  auto model = Thin(image, 5.0);
  auto points = Positions(model);
  std::cout << "plate: sensors " << points.size() << std::endl;
  EXPECT_EQ(CountOutside(image, points), 0u);
  // About area / (spacing^2) sensors; at least a handful in each direction.
  EXPECT_GE(points.size(), 12u);
  for (const auto & p : points)
  {
    EXPECT_EQ(p[2], 3.0);
  }
}

// The same physical shape on an isotropic grid and on an anisotropic, rotated grid gives about the same
// sensors in physical space.
TEST(SensorCentroidThinningFilter, AnisotropicRotatedGridAgrees)
{
  const double radius = 5.0;
  auto         isotropic = MakeEllipsoidImage({ 1.0, 1.0, 1.0 }, DirectionType::GetIdentity());
  auto         rotated = MakeEllipsoidImage({ 0.9, 1.3, 1.6 }, RotationMatrix(20.0, -15.0, 30.0));
  auto         a = Positions(Thin(isotropic, radius));
  auto         b = Positions(Thin(rotated, radius));
  const double ab = MeanDistanceToSet(a, b);
  const double ba = MeanDistanceToSet(b, a);
  const double relative = std::abs(static_cast<double>(a.size()) - static_cast<double>(b.size())) / a.size();
  std::cout << "isotropic: " << a.size() << " sensors, anisotropic rotated: " << b.size() << " sensors (difference "
            << 100.0 * relative << "%), mean nearest distance " << ab << " / " << ba << " mm (radius " << radius
            << " mm)" << std::endl;
  EXPECT_LE(relative, 0.10);
  EXPECT_LT(ab, 0.5 * radius);
  EXPECT_LT(ba, 0.5 * radius);
  EXPECT_EQ(CountOutside(rotated, b), 0u);
  // The centre of mass of the sensors is the ellipsoid's centre on both grids.
  for (const auto * points : { &a, &b })
  {
    PointType centre = MakePoint(0, 0, 0);
    for (const auto & p : *points)
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        centre[d] += p[d] / points->size();
      }
    }
    EXPECT_LT(centre.EuclideanDistanceTo(MakePoint(0, 0, 0)), 0.2 * radius) << centre;
  }
}

// Bit-identical output for any number of threads.
TEST(SensorCentroidThinningFilter, SameResultForAnyThreadCount)
{
  auto image = MakeEllipsoidImage({ 0.9, 1.3, 1.6 }, RotationMatrix(20.0, -15.0, 30.0));
  auto intensity = FloatImageType::New();
  intensity->CopyInformation(image);
  intensity->SetRegions(image->GetLargestPossibleRegion());
  intensity->Allocate();
  std::size_t k = 0;
  for (itk::ImageRegionIteratorWithIndex<FloatImageType> it(intensity, intensity->GetBufferedRegion()); !it.IsAtEnd();
       ++it, ++k)
  {
    it.Set(static_cast<float>(100.0 * image->GetPixel(it.GetIndex()) + (k * 7919 % 23)));
  }
  std::vector<ModelType::Pointer> models;
  for (const unsigned int threads : { 1u, 2u, 5u })
  {
    auto filter = ThinningFilterType::New();
    filter->SetIntensityImage(intensity);
    models.push_back(Thin(image, 5.0, threads, filter));
  }
  for (std::size_t m = 1; m < models.size(); ++m)
  {
    ASSERT_EQ(models[m]->GetNumberOfMasses(), models[0]->GetNumberOfMasses());
    for (std::size_t i = 0; i < models[0]->GetNumberOfMasses(); ++i)
    {
      const auto & p = models[0]->GetMasses()[i];
      const auto & q = models[m]->GetMasses()[i];
      EXPECT_TRUE(p.position == q.position) << i;
      EXPECT_EQ(p.targetIntensity, q.targetIntensity) << i;
      EXPECT_EQ(p.intensityTolerance, q.intensityTolerance) << i;
    }
  }
  std::cout << "1, 2 and 5 threads: " << models[0]->GetNumberOfMasses() << " identical sensors" << std::endl;
}

// The automatic intensity tolerance of a large region comes from a sample of its voxels (at most 2^16): it
// matches 1.4826 x the median absolute deviation of all region voxels, computed here, within 2%.
TEST(SensorCentroidThinningFilter, SampledToleranceMatchesTheWholeRegion)
{
  auto image = MakeEllipsoidImage({ 0.5, 0.5, 0.5 }, DirectionType::GetIdentity());
  auto intensity = FloatImageType::New();
  intensity->CopyInformation(image);
  intensity->SetRegions(image->GetLargestPossibleRegion());
  intensity->Allocate();
  std::mt19937                     random(11);
  std::normal_distribution<double> noise(100.0, 10.0);
  std::vector<double>              inside;
  for (itk::ImageRegionIteratorWithIndex<FloatImageType> it(intensity, intensity->GetBufferedRegion()); !it.IsAtEnd();
       ++it)
  {
    const float v = static_cast<float>(noise(random));
    it.Set(v);
    if (image->GetPixel(it.GetIndex()) == 1)
    {
      inside.push_back(v);
    }
  }
  ASSERT_GT(inside.size(), std::size_t{ 1 } << 17) << "the region must be large enough to be sampled";
  const auto median = [](std::vector<double> values) {
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  };
  const double        centre = median(inside);
  std::vector<double> deviations;
  for (const double v : inside)
  {
    deviations.push_back(std::abs(v - centre));
  }
  const double exact = 1.4826 * median(deviations);

  auto sampled = ThinningFilterType::New();
  sampled->SetIntensityImage(intensity);
  Thin(image, 8.0, 0, sampled);
  std::cout << "automatic tolerance " << sampled->GetEffectiveIntensityTolerance() << ", of all " << inside.size()
            << " region voxels " << exact << std::endl;
  EXPECT_NEAR(sampled->GetEffectiveIntensityTolerance(), exact, 0.02 * exact);
}

// Target intensities: sampled (median of the neighbourhood), given, or none; the group records everything.
TEST(SensorCentroidThinningFilter, TargetIntensitiesAndGroup)
{
  auto image = MakeEllipsoidImage({ 1.0, 1.0, 1.0 }, DirectionType::GetIdentity());
  auto intensity = FloatImageType::New();
  intensity->CopyInformation(image);
  intensity->SetRegions(image->GetLargestPossibleRegion());
  intensity->Allocate();
  // Inside: 200 plus a deterministic noise in [-10, 10] with a few outliers of +1000; outside: 0.
  std::size_t k = 0;
  for (itk::ImageRegionIteratorWithIndex<FloatImageType> it(intensity, intensity->GetBufferedRegion()); !it.IsAtEnd();
       ++it, ++k)
  {
    const double noise = static_cast<double>((k * 2654435761u) % 21) - 10.0;
    const double outlier = (k % 97 == 0) ? 1000.0 : 0.0;
    it.Set(image->GetPixel(it.GetIndex()) == 1 ? static_cast<float>(200.0 + noise + outlier) : 0.0f);
  }

  auto sampled = ThinningFilterType::New();
  sampled->SetIntensityImage(intensity);
  auto   model = Thin(image, 8.0, 0, sampled);
  double maximumError = 0.0;
  for (const auto & mass : model->GetMasses())
  {
    maximumError = std::max(maximumError, std::abs(mass.targetIntensity - 200.0));
    EXPECT_EQ(mass.sensorKind, ModelType::SensorKind::Intensity);
    EXPECT_EQ(mass.group, 0u);
  }
  const double tolerance = model->GetMasses().front().intensityTolerance;
  std::cout << "sampled targets: largest |target - 200| = " << maximumError << ", automatic tolerance " << tolerance
            << std::endl;
  EXPECT_LE(maximumError, 6.0);
  // 1.4826 * MAD of a uniform spread over [-10, 10]: 1.4826 * 5 = 7.4.
  EXPECT_NEAR(tolerance, 7.4, 1.5);

  auto given = ThinningFilterType::New();
  given->SetIntensityImage(intensity);
  given->UseGivenTargetIntensityOn();
  given->SetTargetIntensity(255.0);
  given->SetIntensityTolerance(30.0);
  given->SetGroupName("wall");
  model = Thin(image, 8.0, 0, given);
  for (const auto & mass : model->GetMasses())
  {
    EXPECT_EQ(mass.targetIntensity, 255.0);
    EXPECT_EQ(mass.intensityTolerance, 30.0);
  }
  ASSERT_EQ(model->GetNumberOfGroups(), 1u);
  EXPECT_EQ(model->GetGroup(0).name, "wall");
  EXPECT_EQ(model->GetGroup(0).parameters.at("IntensitySource"), "given");

  auto none = ThinningFilterType::New();
  model = Thin(image, 8.0, 0, none);
  const auto & group = model->GetGroup(0);
  EXPECT_EQ(group.name, "volumetric-1");
  EXPECT_EQ(group.kind, ModelType::GroupKind::Volumetric);
  EXPECT_EQ(group.sourceLabel, 1);
  EXPECT_EQ(model->GetNumberOfSprings(), 0u);
  for (const char * key : { "NeighbourhoodRadius",
                            "SeedSpacing",
                            "MergeDistance",
                            "Tolerance",
                            "MaximumNumberOfIterations",
                            "MaximumNumberOfSeeds",
                            "IntensityTolerance",
                            "TargetIntensity",
                            "RegionLabel",
                            "Seeds",
                            "Iterations" })
  {
    EXPECT_EQ(group.parameters.count(key), 1u) << key;
  }
  EXPECT_EQ(group.parameters.at("NeighbourhoodRadius"), "8");
  EXPECT_EQ(group.parameters.at("SeedSpacing"), "2");
  EXPECT_EQ(group.parameters.at("IntensitySource"), "none");
  for (const auto & mass : model->GetMasses())
  {
    EXPECT_EQ(mass.targetIntensity, 0.0);
    EXPECT_EQ(mass.intensityTolerance, 1.0);
  }
  // Masses are sorted lexicographically by position.
  for (std::size_t i = 1; i < model->GetNumberOfMasses(); ++i)
  {
    const auto & p = model->GetMasses()[i - 1].position;
    const auto & q = model->GetMasses()[i].position;
    EXPECT_TRUE(std::lexicographical_compare(p.Begin(), p.End(), q.Begin(), q.End()));
  }
}

TEST(SensorCentroidThinningFilter, BadInputThrows)
{
  auto image = MakeEllipsoidImage({ 1.0, 1.0, 1.0 }, DirectionType::GetIdentity());
  {
    auto filter = ThinningFilterType::New();
    filter->SetInput(image);
    filter->SetRegionLabel(3);
    try
    {
      filter->Update();
      FAIL() << "no exception for a missing label";
    }
    catch (const itk::ExceptionObject & e)
    {
      const std::string message = e.GetDescription();
      std::cout << message << std::endl;
      EXPECT_NE(message.find("label 3 is not in the region image; labels present: 0, 1"), std::string::npos);
    }
  }
  for (const double radius : { 0.0, -2.0, std::nan("") })
  {
    auto filter = ThinningFilterType::New();
    filter->SetInput(image);
    filter->SetNeighbourhoodRadius(radius);
    EXPECT_THROW(filter->Update(), itk::ExceptionObject) << radius;
  }
  {
    auto filter = ThinningFilterType::New();
    filter->SetInput(image);
    filter->SetSeedSpacing(0.01);
    filter->SetMaximumNumberOfSeeds(10000);
    try
    {
      filter->Update();
      FAIL() << "no exception for too many seeds";
    }
    catch (const itk::ExceptionObject & e)
    {
      const std::string message = e.GetDescription();
      std::cout << message << std::endl;
      EXPECT_NE(message.find("MaximumNumberOfSeeds = 10000"), std::string::npos);
      EXPECT_NE(message.find("SetSeedSpacing("), std::string::npos);
    }
  }
  {
    // Too many seeds found during seeding (a thin shell defeats the up-front estimate).
    auto shell = MakeImage<LabelImageType>(
      { 60, 60, 60 }, { 1.0, 1.0, 1.0 }, MakePoint(-30, -30, -30), DirectionType::GetIdentity());
    Voxelise(shell, [](const PointType & p) {
      return InEllipsoidShell(p, MakePoint(0, 0, 0), { 28, 28, 28 }, 1.5) ? 1 : 0;
    });
    auto filter = ThinningFilterType::New();
    filter->SetInput(shell);
    filter->SetSeedSpacing(2.0);
    filter->SetMaximumNumberOfSeeds(1000);
    EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  }
  {
    auto intensity = FloatImageType::New();
    intensity->CopyInformation(image);
    auto spacing = image->GetSpacing();
    spacing[1] = 1.5;
    intensity->SetSpacing(spacing);
    intensity->SetRegions(image->GetLargestPossibleRegion());
    intensity->Allocate(true);
    auto filter = ThinningFilterType::New();
    filter->SetInput(image);
    filter->SetIntensityImage(intensity);
    EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  }
  {
    auto empty = LabelImageType::New();
    empty->SetRegions(LabelImageType::RegionType());
    empty->Allocate();
    auto filter = ThinningFilterType::New();
    filter->SetInput(empty);
    EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  }
  {
    auto filter = ThinningFilterType::New();
    EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  }
}

TEST(SensorCentroidThinningFilter, SetGetAndPrint)
{
  auto filter = ThinningFilterType::New();
  EXPECT_EQ(filter->GetNeighbourhoodRadius(), 8.0);
  EXPECT_EQ(filter->GetMaximumNumberOfIterations(), 100u);
  EXPECT_EQ(filter->GetMaximumNumberOfSeeds(), 4000000u);
  filter->SetSeedSpacing(-1.0);
  EXPECT_EQ(filter->GetSeedSpacing(), 0.0);
  filter->SetMaximumNumberOfIterations(0);
  EXPECT_EQ(filter->GetMaximumNumberOfIterations(), 1u);
  filter->SetMergeDistance(0.5);
  EXPECT_EQ(filter->GetMergeDistance(), 0.5);
  filter->SetTolerance(0.01);
  EXPECT_EQ(filter->GetTolerance(), 0.01);
  filter->SetIntensityTolerance(-3.0);
  EXPECT_EQ(filter->GetIntensityTolerance(), 0.0);
  std::ostringstream os;
  filter->Print(os);
  EXPECT_NE(os.str().find("NeighbourhoodRadius: 8"), std::string::npos);
  EXPECT_NE(os.str().find("MaximumNumberOfSeeds: 4000000"), std::string::npos);
}

// A search region holding every region voxel gives the same sensors; one that cuts the region off keeps the
// sensors within it (voxels outside count as outside the region).
TEST(SensorCentroidThinningFilter, SearchRegion)
{
  auto                      image = MakeEllipsoidImage({ 1.0, 1.2, 0.9 }, RotationMatrix(10.0, 20.0, -30.0));
  const auto                whole = image->GetLargestPossibleRegion();
  LabelImageType::IndexType lower = whole.GetUpperIndex();
  LabelImageType::IndexType upper = whole.GetIndex();
  for (itk::ImageRegionIteratorWithIndex<LabelImageType> it(image, whole); !it.IsAtEnd(); ++it)
  {
    if (it.Get() == 1)
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        lower[d] = std::min(lower[d], it.GetIndex()[d]);
        upper[d] = std::max(upper[d], it.GetIndex()[d]);
      }
    }
  }
  LabelImageType::RegionType box;
  box.SetIndex(lower);
  box.SetUpperIndex(upper);
  const auto reference = Thin(image, 6.0);
  auto       boxed = ThinningFilterType::New();
  boxed->SetSearchRegion(box);
  const auto withBox = Thin(image, 6.0, 0, boxed);
  const auto a = Positions(reference);
  const auto b = Positions(withBox);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    EXPECT_TRUE(a[i] == b[i]) << i;
  }
  // Half of the box along the first index axis.
  LabelImageType::RegionType half = box;
  half.SetSize(0, box.GetSize(0) / 2);
  auto cut = ThinningFilterType::New();
  cut->SetSearchRegion(half);
  const auto  halfSensors = Positions(Thin(image, 6.0, 0, cut));
  std::size_t outside = 0;
  for (const auto & p : halfSensors)
  {
    outside += !half.IsInside(image->TransformPhysicalPointToIndex(p));
  }
  std::cout << "box " << box.GetIndex() << " + " << box.GetSize() << ": " << b.size()
            << " sensors (same as without); half box: " << halfSensors.size() << " sensors, " << outside
            << " outside it" << std::endl;
  EXPECT_LT(halfSensors.size(), a.size() * 3 / 4);
  EXPECT_GT(halfSensors.size(), a.size() / 4);
  EXPECT_EQ(outside, 0u);
}

// The median of many values equals the middle of the sorted values, with duplicates and
// for odd and even counts.
TEST(SensorCentroidThinningFilter, MedianOfManyValues)
{
  for (const std::size_t count : { std::size_t{ 100001 }, std::size_t{ 100000 } })
  {
    std::vector<double> values(count);
    for (std::size_t i = 0; i < count; ++i)
    {
      values[i] =
        static_cast<double>((i * 7919) % 1013) * 0.37 - 50.0 + (i % 3 == 0 ? 1e-9 * static_cast<double>(i) : 0.0);
    }
    std::vector<double> sorted = values;
    std::sort(sorted.begin(), sorted.end());
    const double expected = count % 2 == 1 ? sorted[count / 2] : 0.5 * (sorted[count / 2 - 1] + sorted[count / 2]);
    const double median = itk::SMSMSensorThinning::Median(values);
    std::cout << count << " values: median " << median << std::endl;
    EXPECT_EQ(median, expected);
  }
}

// The medians of the robust intensity spread equal the middle of the sorted values on hard inputs: heavy ties,
// two distinct values split between the middle pair, a huge dynamic range, a tight cluster, and the absolute
// deviations from the median.
TEST(SensorCentroidThinningFilter, MedianOfHardValues)
{
  using itk::SMSMSensorThinning::Median;
  const auto reference = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  std::vector<std::vector<double>> inputs;
  for (const std::size_t count : { std::size_t{ 9000 }, std::size_t{ 9001 } })
  {
    std::vector<double> ties(count);
    std::vector<double> split(count);
    std::vector<double> range(count);
    std::vector<double> cluster(count);
    for (std::size_t i = 0; i < count; ++i)
    {
      ties[i] = static_cast<double>((i * 31) % 3);
      split[i] = i % 2 == 0 ? -1.5 : 2.25; // the middle pair of an even count is (-1.5, 2.25)
      const double sign = i % 2 == 0 ? 1.0 : -1.0;
      range[i] = sign * std::pow(10.0, static_cast<double>((i * 37) % 601) - 300.0);
      cluster[i] = i == 0 ? -1e6 : (i == 1 ? 1e6 : 1.0 + 1e-12 * static_cast<double>((i * 7919) % 4099));
    }
    if (count % 2 == 1)
    {
      split[0] = 2.25; // 4500 of each but one: the median is a value of the larger half
    }
    inputs.push_back(ties);
    inputs.push_back(split);
    inputs.push_back(range);
    inputs.push_back(cluster);
  }
  inputs.push_back({ 5.0 });
  inputs.push_back({ 5.0, -3.0 });
  for (const auto & values : inputs)
  {
    std::vector<double> work = values;
    const double        median = Median(work);
    EXPECT_EQ(median, reference(values)) << values.size() << " values from " << values.front();
    std::vector<double> deviations(values.size());
    for (std::size_t i = 0; i < values.size(); ++i)
    {
      deviations[i] = std::abs(values[i] - median);
    }
    const double expected = reference(deviations);
    EXPECT_EQ(Median(deviations), expected) << values.size() << " values from " << values.front();
    std::cout << values.size() << " values from " << values.front() << ": median " << median << ", MAD " << expected
              << std::endl;
  }
}
