/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkStableMassSpringModelGenerator.h"

#include "itkImageFileReader.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itksys/SystemTools.hxx"
#include "itkSMSMPhantom.h"
#include "detail/itkSMSMPointLocator.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include "itkSMSMTestModels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <numeric>

namespace
{
using ModelType = itk::StableMassSpringModel;
using LabelImageType = itk::SMSMPhantomLabelImageType;
using ImageType = itk::SMSMPhantomImageType;
using GeneratorType = itk::StableMassSpringModelGenerator<LabelImageType, ImageType>;


ModelType::Pointer
Generate(const itk::SMSMPhantom & phantom, const std::string & preset, GeneratorType::Pointer * keep = nullptr)
{
  auto generator = GeneratorType::New();
  generator->ApplyPreset(preset);
  generator->SetSegmentation(phantom.segmentation);
  generator->SetIntensityImage(phantom.image);
  generator->Update();
  ModelType::Pointer model = generator->GetOutput();
  std::cout << preset << " model: " << model->GetNumberOfMasses() << " sensors, " << model->GetNumberOfSprings()
            << " springs, " << model->GetNumberOfFaces() << " faces, mean degree "
            << model->ComputeStatistics().meanDegree << std::endl;
  for (const auto & g : model->ComputeStatistics().perGroup)
  {
    std::cout << "  " << g.name << ": " << g.sensors << " sensors, " << g.springs << " springs, " << g.links
              << " links, " << g.faces << " faces" << std::endl;
  }
  for (const auto & step : generator->GetStepTimes())
  {
    std::cout << "  " << step.first << ": " << step.second << " s" << std::endl;
  }
  if (keep != nullptr)
  {
    *keep = generator;
  }
  return model;
}

std::vector<ModelType::PointType>
GroupPositions(const ModelType & model, const std::string & name)
{
  std::vector<ModelType::PointType> points;
  const auto                        g = model.FindGroup(name);
  for (const auto & m : model.GetMasses())
  {
    if (m.group == g)
    {
      points.push_back(m.position);
    }
  }
  return points;
}

/** Mean distance from every point of a to the closest point of b. */
double
MeanClosestDistance(const std::vector<ModelType::PointType> & a, const std::vector<ModelType::PointType> & b)
{
  itk::SMSMPointLocator locator;
  locator.Build(b, 5.0);
  double sum = 0.0;
  for (const auto & p : a)
  {
    sum += p.EuclideanDistanceTo(b[locator.FindClosest(p)]);
  }
  return sum / a.size();
}
} // namespace

TEST(StableMassSpringModelGenerator, VentriclePhantomModelOfThePapersOrder)
{
  itk::SMSMPhantomParameters parameters;
  parameters.kind = itk::SMSMPhantomKind::Ventricle;
  parameters.size = { { 64, 64, 64 } };
  parameters.spacing = { { 1.6, 1.6, 1.6 } };
  const auto             phantom = itk::MakeSMSMPhantom(parameters);
  GeneratorType::Pointer generator;
  auto                   model = Generate(phantom, "ventricle", &generator);
  ASSERT_NO_THROW(model->Validate());
  const auto stats = model->ComputeStatistics();
  ASSERT_EQ(stats.groups, 3u);
  // The paper's ventricle model: 153 sensors, 630 springs, 124 faces, mean degree 8.7. The preset's surface
  // follows the wall until its rest shape is faithful to the sample (fidelity >= 0.95), which takes more faces.
  EXPECT_GT(stats.sensors, 80u);
  EXPECT_LT(stats.sensors, 1200u);
  EXPECT_GT(stats.faces, 60u);
  EXPECT_LT(stats.faces, 2000u);
  EXPECT_GE(generator->GetFidelity(), 0.95);
  EXPECT_GT(stats.meanDegree, 4.0);
  EXPECT_LT(stats.meanDegree, 14.0);
  EXPECT_EQ(itk::SMSMTest::CountSpringComponents(*model), 1u);
  const auto surface = model->CheckSurface();
  EXPECT_TRUE(surface.closed);
  EXPECT_TRUE(surface.manifold);
  EXPECT_TRUE(surface.consistentlyOriented);
  EXPECT_GT(surface.enclosedVolume, 0.0);
  // Wall and blood pool volumetric, wall surface, linked to each other.
  const auto wall = model->FindGroup("wall");
  const auto pool = model->FindGroup("blood-pool");
  const auto wallSurface = model->FindGroup("wall-surface");
  EXPECT_EQ(model->GetGroup(wall).kind, ModelType::GroupKind::Volumetric);
  EXPECT_EQ(model->GetGroup(pool).kind, ModelType::GroupKind::Volumetric);
  EXPECT_EQ(model->GetGroup(wallSurface).kind, ModelType::GroupKind::Surface);
  EXPECT_GT(stats.perGroup[pool].links, 0u);
  EXPECT_EQ(stats.perGroup[wallSurface].links, stats.perGroup[wallSurface].sensors);
  // Sampled target intensities: the wall is bright, the blood pool dark.
  double wallTarget = 0.0;
  double poolTarget = 0.0;
  for (const auto & m : model->GetMasses())
  {
    wallTarget += m.group == wall ? m.targetIntensity / stats.perGroup[wall].sensors : 0.0;
    poolTarget += m.group == pool ? m.targetIntensity / stats.perGroup[pool].sensors : 0.0;
  }
  std::cout << "mean target intensity: wall " << wallTarget << ", blood pool " << poolTarget << std::endl;
  EXPECT_GT(wallTarget, poolTarget + 20.0);

  // Generation parameters are stored in the model file.
  const std::string file = ::testing::TempDir() + "/generator-ventricle.vtp";
  itk::WriteStableMassSpringModel(model, file);
  auto read = itk::ReadStableMassSpringModel(file);
  EXPECT_EQ(read->GetGenerationParameters().at("generator.preset"), "ventricle");
  EXPECT_EQ(read->GetGenerationParameters().at("generator.inner_region"), "hull");
  EXPECT_EQ(read->GetNumberOfSprings(), model->GetNumberOfSprings());
  std::remove(file.c_str());
}

TEST(StableMassSpringModelGenerator, CartilageHornsKeepSensorsAndFaces)
{
  itk::SMSMPhantomParameters parameters;
  parameters.kind = itk::SMSMPhantomKind::Cartilage;
  parameters.size = { { 96, 96, 96 } };
  parameters.spacing = { { 0.8, 0.8, 0.8 } };
  const auto phantom = itk::MakeSMSMPhantom(parameters);
  auto       model = Generate(phantom, "cartilage");
  ASSERT_NO_THROW(model->Validate());
  ASSERT_EQ(model->GetNumberOfGroups(), 2u);
  const auto volumetric = GroupPositions(*model, "cartilage");
  const auto surface = GroupPositions(*model, "cartilage-surface");
  const auto landmarks = itk::SMSMPhantomLandmarks(phantom);
  ASSERT_EQ(landmarks.size(), 6u);
  // Landmarks 1-4 are the tips of the upper and lower horns; each horn keeps volumetric sensors near its tip
  // and surface vertices at its tip.
  itk::SMSMPointLocator volumetricLocator;
  volumetricLocator.Build(volumetric, 4.0);
  itk::SMSMPointLocator surfaceLocator;
  surfaceLocator.Build(surface, 4.0);
  for (unsigned int k = 1; k <= 4; ++k)
  {
    const auto & tip = landmarks[k];
    const double dv = tip.EuclideanDistanceTo(volumetric[volumetricLocator.FindClosest(tip)]);
    const double ds = tip.EuclideanDistanceTo(surface[surfaceLocator.FindClosest(tip)]);
    std::cout << "horn tip " << k << ": closest volumetric sensor " << dv << " mm, closest surface vertex " << ds
              << " mm" << std::endl;
    EXPECT_LT(dv, 6.0) << "horn " << k;
    EXPECT_LT(ds, 3.0) << "horn " << k;
  }
  EXPECT_TRUE(model->CheckSurface().closed);
  EXPECT_EQ(itk::SMSMTest::CountSpringComponents(*model), 1u);
}

TEST(StableMassSpringModelGenerator, SameModelOnAnisotropicRotatedGrid)
{
  itk::SMSMPhantomParameters iso;
  iso.kind = itk::SMSMPhantomKind::Ventricle;
  iso.size = { { 72, 72, 72 } };
  iso.spacing = { { 1.4, 1.4, 1.4 } };
  iso.noise = 0.0;
  itk::SMSMPhantomParameters aniso = iso;
  aniso.size = { { 84, 72, 56 } };
  aniso.spacing = { { 1.2, 1.4, 1.8 } };
  // Grid direction: a 25-degree rotation about a tilted axis.
  itk::Vector<double, 3> axis;
  axis[0] = 1.0;
  axis[1] = 2.0;
  axis[2] = 0.5;
  axis.Normalize();
  const double c = std::cos(25.0 * M_PI / 180.0);
  const double s = std::sin(25.0 * M_PI / 180.0);
  for (unsigned int i = 0; i < 3; ++i)
  {
    for (unsigned int j = 0; j < 3; ++j)
    {
      aniso.gridDirection[i][j] = (i == j ? c : 0.0) + (1.0 - c) * axis[i] * axis[j];
    }
  }
  aniso.gridDirection[0][1] -= s * axis[2];
  aniso.gridDirection[1][0] += s * axis[2];
  aniso.gridDirection[0][2] += s * axis[1];
  aniso.gridDirection[2][0] -= s * axis[1];
  aniso.gridDirection[1][2] -= s * axis[0];
  aniso.gridDirection[2][1] += s * axis[0];
  auto a = Generate(itk::MakeSMSMPhantom(iso), "ventricle");
  auto b = Generate(itk::MakeSMSMPhantom(aniso), "ventricle");
  for (const char * group : { "wall", "blood-pool", "wall-surface" })
  {
    const auto   pa = GroupPositions(*a, group);
    const auto   pb = GroupPositions(*b, group);
    const double countRatio = static_cast<double>(pb.size()) / pa.size();
    const double distance = 0.5 * (MeanClosestDistance(pa, pb) + MeanClosestDistance(pb, pa));
    std::cout << group << ": " << pa.size() << " vs " << pb.size() << " sensors, mean closest distance " << distance
              << " mm" << std::endl;
    if (std::string(group) != "wall-surface")
    {
      // The volumetric sensors: the same clusters. (The surface's edge length is refined until its fidelity on
      // the sample grid reaches 0.95, which may take one refinement more on one grid than on the other.)
      EXPECT_NEAR(countRatio, 1.0, 0.2) << group;
    }
    // Within half the sensor spacing (9 mm): the same clusters, shifted by the other grid.
    EXPECT_LT(distance, 4.5) << group;
  }
  const double va = a->CheckSurface().enclosedVolume;
  const double vb = b->CheckSurface().enclosedVolume;
  std::cout << "enclosed volume " << va << " vs " << vb << " mm^3" << std::endl;
  // The same physical surface on both grids, within the few percent that decimation on another grid moves it.
  EXPECT_NEAR(vb / va, 1.0, 0.05);
}

TEST(StableMassSpringModelGenerator, BadInput)
{
  auto generator = GeneratorType::New();
  EXPECT_THROW(generator->ApplyPreset("liver"), itk::ExceptionObject);
  EXPECT_THROW(generator->Update(), itk::ExceptionObject);
  // An empty segmentation.
  auto empty = LabelImageType::New();
  empty->SetRegions(LabelImageType::SizeType{ { 16, 16, 16 } });
  empty->Allocate(true);
  generator->SetSegmentation(empty);
  EXPECT_THROW(generator->Update(), itk::ExceptionObject);
  // An intensity image on another grid.
  itk::SMSMPhantomParameters parameters;
  parameters.size = { { 40, 40, 40 } };
  parameters.spacing = { { 2.5, 2.5, 2.5 } };
  const auto phantom = itk::MakeSMSMPhantom(parameters);
  auto       other = ImageType::New();
  other->SetRegions(ImageType::SizeType{ { 16, 16, 16 } });
  other->Allocate(true);
  generator->SetSegmentation(phantom.segmentation);
  generator->SetIntensityImage(other);
  EXPECT_THROW(generator->Update(), itk::ExceptionObject);
}

// The face budget bounds the automatic surface detail of a large object and leaves a small one unchanged; the
// generator reports the surface's real mean edge and the estimated cost of a segmentation.
TEST(StableMassSpringModelGenerator, SurfaceFaceBudgetBoundsTheAutomaticDetail)
{
  itk::SMSMPhantomParameters parameters;
  parameters.kind = itk::SMSMPhantomKind::Cartilage;
  parameters.size = { { 80, 80, 80 } };
  parameters.spacing = { { 0.9, 0.9, 0.9 } };
  const auto phantom = itk::MakeSMSMPhantom(parameters);
  auto       make = [&](itk::SizeValueType budget) {
    auto generator = GeneratorType::New();
    generator->SetSegmentation(phantom.segmentation);
    generator->SetIntensityImage(phantom.image);
    generator->StorePlacementImageOff();
    generator->SetSurfaceFaceBudget(budget);
    generator->Update();
    std::cout << "budget " << budget << ": edge " << generator->GetEffectiveSurfaceEdgeLength() << " mm (mean "
              << generator->GetSurfaceMeanEdgeLength() << " mm), " << generator->GetOutput()->GetNumberOfFaces()
              << " faces, " << generator->GetOutput()->GetNumberOfMasses() << " masses, fidelity "
              << generator->GetFidelity() << ", estimated " << generator->GetEstimatedSegmentationSeconds() << " s, "
              << generator->GetEstimatedSegmentationBytes() / 1e6 << " MB" << std::endl;
    return generator;
  };
  const auto unbounded = make(0);
  const auto standard = make(40000);
  // The phantom is far below the default budget: the same model.
  EXPECT_EQ(standard->GetEffectiveSurfaceEdgeLength(), unbounded->GetEffectiveSurfaceEdgeLength());
  EXPECT_EQ(standard->GetOutput()->GetNumberOfFaces(), unbounded->GetOutput()->GetNumberOfFaces());
  EXPECT_EQ(standard->GetOutput()->GetNumberOfMasses(), unbounded->GetOutput()->GetNumberOfMasses());
  const std::size_t faces = unbounded->GetOutput()->GetNumberOfFaces();
  ASSERT_GT(faces, 800U);
  // Budgets of a fraction of its faces lengthen the automatic edge (as the square root of the budget's ratio: the
  // area is the same) and coarsen the surface.
  const auto quarter = make(faces / 4);
  const auto sixteenth = make(faces / 16);
  EXPECT_GT(quarter->GetEffectiveSurfaceEdgeLength(), unbounded->GetEffectiveSurfaceEdgeLength());
  EXPECT_NEAR(sixteenth->GetEffectiveSurfaceEdgeLength() / quarter->GetEffectiveSurfaceEdgeLength(), 2.0, 0.01);
  EXPECT_LT(quarter->GetOutput()->GetNumberOfFaces(), faces);
  EXPECT_LT(sixteenth->GetOutput()->GetNumberOfFaces(), quarter->GetOutput()->GetNumberOfFaces() / 2);
  for (const auto & generator : { unbounded, quarter })
  {
    const ModelType * model = generator->GetOutput();
    double            sum = 0.0;
    for (const auto & f : model->GetFaces())
    {
      const auto & m = model->GetMasses();
      sum += m[f.a].position.EuclideanDistanceTo(m[f.b].position) +
             m[f.b].position.EuclideanDistanceTo(m[f.c].position) +
             m[f.c].position.EuclideanDistanceTo(m[f.a].position);
    }
    EXPECT_NEAR(generator->GetSurfaceMeanEdgeLength(), sum / (3.0 * model->GetNumberOfFaces()), 1e-9);
    EXPECT_NEAR(generator->GetEstimatedSegmentationSeconds(), 1.2e-3 * model->GetNumberOfMasses(), 1e-9);
    EXPECT_GT(generator->GetEstimatedSegmentationBytes(), 3.6e3 * model->GetNumberOfMasses());
    EXPECT_EQ(model->GetGenerationParameters().count("generator.surface_mean_edge_length_mm"), 1U);
    EXPECT_EQ(model->GetGenerationParameters().count("generator.estimated_segmentation_seconds"), 1U);
    EXPECT_EQ(model->GetGenerationParameters().at("generator.surface_face_budget"),
              std::to_string(generator->GetSurfaceFaceBudget()));
  }
}

// A structure whose walls lie closer than the automatic surface edge: the plain simplification at that edge crosses
// from one wall to the other, and the error-bounded one that replaces it is as coarse as its bound allows (which
// the fidelity does not see, but the segmentation does), so the generator shortens the automatic edge until the
// plain simplification holds. The case: INIA19's NeuroMaps label 55 flipped along its first index axis, the sample
// of the real-MRI benchmark's mirror protocol (Debian's mricron-data; skipped without it).
TEST(StableMassSpringModelGenerator, WallsCloserThanTheEdgeShortenTheAutomaticEdge)
{
  const std::string atlas = "/usr/share/mricron/templates/inia19-NeuroMaps.nii.gz";
  if (!itksys::SystemTools::FileExists(atlas, true))
  {
    GTEST_SKIP() << atlas << " is not installed (Debian's mricron-data)";
  }
  using AtlasType = itk::Image<unsigned short, 3>;
  auto reader = itk::ImageFileReader<AtlasType>::New();
  reader->SetFileName(atlas);
  reader->Update();
  const AtlasType * labels = reader->GetOutput();
  auto              sample = LabelImageType::New();
  sample->CopyInformation(labels);
  sample->SetRegions(labels->GetLargestPossibleRegion());
  sample->Allocate(true);
  const auto size = labels->GetLargestPossibleRegion().GetSize();
  for (itk::ImageRegionIteratorWithIndex<LabelImageType> it(sample, sample->GetLargestPossibleRegion()); !it.IsAtEnd();
       ++it)
  {
    auto index = it.GetIndex();
    index[0] = static_cast<itk::IndexValueType>(size[0]) - 1 - index[0];
    it.Set(labels->GetPixel(index) == 55 ? 1 : 0);
  }
  auto generator = GeneratorType::New();
  generator->SetSegmentation(sample);
  generator->StorePlacementImageOff();
  generator->Update();
  const ModelType * model = generator->GetOutput();
  const auto &      surface = model->GetGroup(1).parameters;
  const double      first = std::min(1.5 * generator->GetObjectThickness(), generator->GetEffectiveSensorSpacing());
  std::cout << "label 55: thickness " << generator->GetObjectThickness() << " mm, edge " << first << " -> "
            << generator->GetEffectiveSurfaceEdgeLength() << " mm (mean " << generator->GetSurfaceMeanEdgeLength()
            << " mm), " << model->GetNumberOfFaces() << " faces, error bound "
            << surface.at("simplification-error-bound") << " mm, fidelity " << generator->GetFidelity() << std::endl;
  // Before: the first edge (3.25 mm), a surface simplified with an error bound of a quarter voxel, 5,072 faces.
  EXPECT_LT(generator->GetEffectiveSurfaceEdgeLength(), 0.99 * first);
  EXPECT_EQ(std::stod(surface.at("simplification-error-bound")), 0.0);
  EXPECT_GT(model->GetNumberOfFaces(), 8000U);
  EXPECT_GE(generator->GetFidelity(), 0.95);
}
