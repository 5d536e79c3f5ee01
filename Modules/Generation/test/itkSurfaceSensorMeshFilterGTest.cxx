/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "detail/itkSMSMSurfaceMesh.h"
#include "itkSurfaceSensorMeshFilter.h"
#include "smsmTestShapes.h"

#include "gtest/gtest.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <functional>
#include <iostream>

namespace
{
using smsmTest::LabelImageType;
using smsmTest::PointType;
using FloatImageType = itk::Image<float, 3>;
using FilterType = itk::SurfaceSensorMeshFilter<LabelImageType, FloatImageType>;
using ModelType = itk::StableMassSpringModel;
/** A signed distance to the true boundary in mm (negative inside). */
using SignedDistance = std::function<double(const PointType &)>;

constexpr double pi = 3.14159265358979323846;

double
Length(const PointType & p, const PointType & c)
{
  return (p - c).GetNorm();
}

SignedDistance
Sphere(const PointType & c, double r)
{
  return [c, r](const PointType & p) { return Length(p, c) - r; };
}

/** Torus around the z axis through c: major radius R, minor radius r. */
SignedDistance
Torus(const PointType & c, double R, double r)
{
  return [c, R, r](const PointType & p) {
    const double x = p[0] - c[0];
    const double y = p[1] - c[1];
    const double z = p[2] - c[2];
    const double rho = std::sqrt(x * x + y * y) - R;
    return std::sqrt(rho * rho + z * z) - r;
  };
}

/** Lower half (z <= c_z) of a spherical shell between radii ri and ro: an open cup (exact distance). */
SignedDistance
Cup(const PointType & c, double ri, double ro)
{
  return [c, ri, ro](const PointType & p) {
    const double x = p[0] - c[0];
    const double y = p[1] - c[1];
    const double z = p[2] - c[2];
    const double q = std::sqrt(x * x + y * y + z * z);
    const double rm = 0.5 * (ri + ro);
    const double t = 0.5 * (ro - ri);
    if (z <= 0.0)
    {
      const double shell = std::abs(q - rm) - t;
      return shell <= 0.0 ? std::max(shell, z) : shell;
    }
    const double rho = std::sqrt(x * x + y * y);
    const double dx = std::max({ ri - rho, 0.0, rho - ro });
    return std::sqrt(dx * dx + z * z);
  };
}

SignedDistance
Union(const SignedDistance & a, const SignedDistance & b)
{
  return [a, b](const PointType & p) { return std::min(a(p), b(p)); };
}

LabelImageType::Pointer
Voxelise(LabelImageType::Pointer image, const SignedDistance & shape, unsigned char label = 1)
{
  smsmTest::Voxelise(image,
                     [&shape, label](const PointType & p) -> unsigned char { return shape(p) <= 0.0 ? label : 0; });
  return image;
}

LabelImageType::Pointer
ImageAround(const PointType &               centre,
            double                          halfExtent,
            const std::array<double, 3> &   spacing,
            const smsmTest::DirectionType & direction = smsmTest::DirectionType::GetIdentity())
{
  return smsmTest::MakeImageAround(centre, { { halfExtent, halfExtent, halfExtent } }, spacing, direction);
}

itk::SMSMTriangleMesh
MeshOf(const ModelType * model)
{
  itk::SMSMTriangleMesh mesh;
  for (const auto & m : model->GetMasses())
  {
    mesh.points.push_back({ m.position[0], m.position[1], m.position[2] });
  }
  for (const auto & f : model->GetFaces())
  {
    mesh.triangles.push_back({ f.a, f.b, f.c });
  }
  return mesh;
}

struct Measured
{
  ModelType::Pointer         model;
  itk::SMSMTriangleMeshCheck check;
  ModelType::SurfaceCheck    modelCheck;
  double                     maxDistance{ 0.0 };
  double                     meanDistance{ 0.0 };
  double                     maxEdge{ 0.0 };
  double                     seconds{ 0.0 };
};

/** Runs the filter and measures everything the tests assert on. */
Measured
RunFilter(FilterType * filter, const SignedDistance & truth, const std::string & name)
{
  Measured   result;
  const auto start = std::chrono::steady_clock::now();
  filter->Update();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.model = filter->GetOutput();
  const ModelType * model = result.model;
  EXPECT_NO_THROW(model->Validate());
  result.check = itk::SMSMCheckTriangleMesh(MeshOf(model), true);
  result.modelCheck = model->CheckSurface();
  double sum = 0.0;
  for (const auto & m : model->GetMasses())
  {
    const double d = std::abs(truth(m.position));
    result.maxDistance = std::max(result.maxDistance, d);
    sum += d;
  }
  result.meanDistance = sum / static_cast<double>(model->GetNumberOfMasses());
  for (const auto & s : model->GetSprings())
  {
    result.maxEdge = std::max(result.maxEdge, s.restLength);
  }
  const auto & group = model->GetGroup(0);
  std::cout << name << ": " << model->GetNumberOfMasses() << " masses, " << model->GetNumberOfSprings() << " springs, "
            << model->GetNumberOfFaces() << " faces (dense " << group.parameters.at("dense-faces") << ", decimated "
            << group.parameters.at("decimated-faces") << ", downsampling "
            << group.parameters.at("downsampling-factors") << ", attempts " << group.parameters.at("attempts")
            << "), components " << result.check.components << ", Euler";
  for (long e : result.check.componentEulerCharacteristics)
  {
    std::cout << ' ' << e;
  }
  std::cout << ", volume " << result.check.volume << " mm^3, vertex distance to the true boundary max "
            << result.maxDistance << " mean " << result.meanDistance << " mm, edge length mean "
            << result.check.meanEdgeLength << " max " << result.check.maximumEdgeLength << " mm, " << result.seconds
            << " s" << std::endl;
  std::cout << "  timings: " << filter->GetTimings() << std::endl;
  if (group.parameters.count("notes"))
  {
    std::cout << "  notes: " << group.parameters.at("notes") << std::endl;
  }
  return result;
}

/** The checks every surface must pass. */
void
ExpectValidSurface(const Measured & m, std::size_t components, const std::vector<long> & euler)
{
  const ModelType * model = m.model;
  ASSERT_EQ(model->GetNumberOfGroups(), 1U);
  EXPECT_EQ(model->GetGroup(0).kind, ModelType::GroupKind::Surface);
  EXPECT_TRUE(m.check.closed);
  EXPECT_TRUE(m.check.manifold);
  EXPECT_TRUE(m.check.consistentlyOriented);
  EXPECT_TRUE(m.check.selfIntersectionTested);
  EXPECT_FALSE(m.check.selfIntersecting);
  EXPECT_EQ(m.check.degenerateTriangles, 0U);
  EXPECT_EQ(m.check.components, components);
  std::vector<long> measured = m.check.componentEulerCharacteristics;
  std::sort(measured.begin(), measured.end());
  std::vector<long> expected = euler;
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(measured, expected);
  for (double v : m.check.componentVolumes)
  {
    EXPECT_GT(v, 0.0) << "every component must enclose a positive volume (outward normals)";
  }
  // The model's own surface check agrees.
  EXPECT_TRUE(m.modelCheck.closed);
  EXPECT_TRUE(m.modelCheck.manifold);
  EXPECT_TRUE(m.modelCheck.consistentlyOriented);
  EXPECT_EQ(m.modelCheck.components, components);
  long eulerSum = 0;
  for (long e : euler)
  {
    eulerSum += e;
  }
  EXPECT_EQ(m.modelCheck.eulerCharacteristic, eulerSum);
  EXPECT_NEAR(m.modelCheck.enclosedVolume, m.check.volume, 1e-6 * std::abs(m.check.volume));
  // Sensors: contour sensors with unit outward normals; springs = mesh edges.
  for (const auto & mass : model->GetMasses())
  {
    EXPECT_EQ(mass.sensorKind, ModelType::SensorKind::Contour);
    EXPECT_NEAR(mass.normal.GetNorm(), 1.0, 1e-9);
  }
  EXPECT_EQ(model->GetNumberOfSprings(), m.check.edges);
  EXPECT_EQ(2 * model->GetNumberOfSprings(), 3 * model->GetNumberOfFaces());
}

/** Vertex normals point outward: moving a little along the normal leaves the shape. */
void
ExpectOutwardNormals(const ModelType * model, const SignedDistance & truth, double step)
{
  std::size_t outward = 0;
  for (const auto & m : model->GetMasses())
  {
    PointType out = m.position + m.normal * step;
    PointType in = m.position - m.normal * step;
    outward += truth(out) > truth(in) ? 1 : 0;
  }
  const double fraction = static_cast<double>(outward) / static_cast<double>(model->GetNumberOfMasses());
  std::cout << "  fraction of normals pointing outward: " << fraction << std::endl;
  EXPECT_GT(fraction, 0.99);
}

} // namespace

TEST(SurfaceSensorMeshFilter, Sphere)
{
  const PointType c = smsmTest::MakePoint(1.0, -2.0, 3.0);
  const double    r = 20.0;
  auto            truth = Sphere(c, r);
  auto            image = Voxelise(ImageAround(c, 26.0, { { 1.0, 1.0, 1.0 } }), truth);
  const double    volume = 4.0 / 3.0 * pi * r * r * r;
  for (bool downsampling : { true, false })
  {
    auto filter = FilterType::New();
    filter->SetInput(image);
    filter->SetTargetEdgeLength(5.0);
    filter->SetAllowDownsampling(downsampling);
    const Measured m =
      RunFilter(filter, truth, std::string("sphere r=20, edge 5, downsampling ") + (downsampling ? "on" : "off"));
    ExpectValidSurface(m, 1, { 2 });
    std::cout << "  analytic volume " << volume << ", relative error " << (m.check.volume - volume) / volume
              << std::endl;
    EXPECT_NEAR(m.check.volume, volume, 0.05 * volume);
    // Bound: one voxel at full resolution, 1.5 voxels when a 2x downsampled mask was meshed.
    EXPECT_LT(m.maxDistance, downsampling ? 1.5 : 1.0);
    EXPECT_LT(m.meanDistance, 0.5);
    ExpectOutwardNormals(m.model, truth, 0.5);
    // Default maximum edge length: 1.5 x the target edge.
    EXPECT_LE(m.check.maximumEdgeLength, 1.5 * 5.0 + 1e-9);
    EXPECT_NEAR(m.check.meanEdgeLength, 5.0, 1.0);
    const auto & group = m.model->GetGroup(0);
    EXPECT_EQ(group.name, "surface-1");
    EXPECT_EQ(group.sourceLabel, 1);
    EXPECT_EQ(group.parameters.at("faces"), std::to_string(m.model->GetNumberOfFaces()));
    EXPECT_EQ(group.parameters.at("downsampling-factors"), downsampling ? "2x2x2" : "1x1x1");
    EXPECT_EQ(filter->GetComputedPolarity(), 1);
  }
}

TEST(SurfaceSensorMeshFilter, TorusKeepsGenusOne)
{
  const PointType c = smsmTest::MakePoint(0.0, 0.0, 0.0);
  auto            truth = Torus(c, 18.0, 7.0);
  auto            image = Voxelise(ImageAround(c, 28.0, { { 1.0, 1.0, 1.0 } }), truth);
  for (double edge : { 4.0, 8.0, 12.0 })
  {
    auto filter = FilterType::New();
    filter->SetInput(image);
    filter->SetTargetEdgeLength(edge);
    const Measured m = RunFilter(filter, truth, "torus R=18 r=7, edge " + std::to_string(edge));
    ExpectValidSurface(m, 1, { 0 });
    const double volume = 2.0 * pi * pi * 18.0 * 7.0 * 7.0;
    std::cout << "  analytic volume " << volume << ", relative error " << (m.check.volume - volume) / volume
              << std::endl;
    EXPECT_NEAR(m.check.volume, volume, (edge > 10.0 ? 0.15 : 0.08) * volume);
    // Bound: 1.5 voxels, or a quarter of the target edge for coarse targets (chords of the 7 mm tube).
    EXPECT_LT(m.maxDistance, std::max(1.5, 0.25 * edge));
  }
}

TEST(SurfaceSensorMeshFilter, TwoSeparateBlobs)
{
  const PointType a = smsmTest::MakePoint(-14.0, 0.0, 0.0);
  const PointType b = smsmTest::MakePoint(15.0, 2.0, 0.0);
  auto            truth = Union(Sphere(a, 10.0), Sphere(b, 8.0));
  auto            image = Voxelise(
    smsmTest::MakeImageAround(smsmTest::MakePoint(0.0, 0.0, 0.0), { { 30.0, 16.0, 16.0 } }, { { 1.0, 1.0, 1.0 } }),
    truth);
  auto filter = FilterType::New();
  filter->SetInput(image);
  filter->SetTargetEdgeLength(4.0);
  const Measured m = RunFilter(filter, truth, "two blobs r=10, r=8, edge 4");
  ExpectValidSurface(m, 2, { 2, 2 });
  const double volume = 4.0 / 3.0 * pi * (1000.0 + 512.0);
  EXPECT_NEAR(m.check.volume, volume, 0.08 * volume);
  EXPECT_LT(m.maxDistance, 1.0);
}

TEST(SurfaceSensorMeshFilter, OpenCupIsClosedGenusZero)
{
  const PointType c = smsmTest::MakePoint(0.0, 0.0, 0.0);
  const double    ri = 14.0;
  const double    ro = 20.0;
  auto            truth = Cup(c, ri, ro);
  auto            image = Voxelise(ImageAround(c, 24.0, { { 1.0, 1.0, 1.0 } }), truth);
  auto            filter = FilterType::New();
  filter->SetInput(image);
  filter->SetTargetEdgeLength(4.0);
  const Measured m = RunFilter(filter, truth, "cup ri=14 ro=20, edge 4");
  ExpectValidSurface(m, 1, { 2 });
  const double volume = 2.0 / 3.0 * pi * (ro * ro * ro - ri * ri * ri);
  std::cout << "  analytic volume " << volume << ", relative error " << (m.check.volume - volume) / volume << std::endl;
  EXPECT_NEAR(m.check.volume, volume, 0.10 * volume);
  // The rim has sharp edges that smoothing and simplification round off.
  EXPECT_LT(m.maxDistance, 1.5);
  EXPECT_LT(m.meanDistance, 0.4);
}

TEST(SurfaceSensorMeshFilter, MaskTouchingTheBorderGivesAClosedSurface)
{
  // A sphere cut by the image border: the region is the sphere inside the image's voxel domain.
  const double    r = 15.0;
  auto            image = smsmTest::MakeImage({ { 40, 40, 40 } },
                                   { { 1.0, 1.0, 1.0 } },
                                   smsmTest::MakePoint(0.0, 0.0, 0.0),
                                   smsmTest::DirectionType::GetIdentity());
  const PointType c = smsmTest::MakePoint(5.0, 20.0, 20.0);
  Voxelise(image, Sphere(c, r));
  // The voxel domain ends at x = -0.5.
  auto truth = [c, r](const PointType & p) { return std::max(Length(p, c) - r, -0.5 - p[0]); };
  auto filter = FilterType::New();
  filter->SetInput(image);
  filter->SetTargetEdgeLength(4.0);
  const Measured m = RunFilter(filter, truth, "sphere cut by the border, edge 4");
  ExpectValidSurface(m, 1, { 2 });
  const double h = r - 5.5;
  const double volume = 4.0 / 3.0 * pi * r * r * r - pi * h * h * (3.0 * r - h) / 3.0;
  std::cout << "  analytic volume " << volume << ", relative error " << (m.check.volume - volume) / volume << std::endl;
  EXPECT_NEAR(m.check.volume, volume, 0.10 * volume);
  EXPECT_LT(m.maxDistance, 1.5);
}

TEST(SurfaceSensorMeshFilter, SphereOnAnisotropicRotatedGrids)
{
  const PointType         c = smsmTest::MakePoint(10.0, 20.0, -5.0);
  const double            r = 18.0;
  auto                    truth = Sphere(c, r);
  const double            volume = 4.0 / 3.0 * pi * r * r * r;
  smsmTest::DirectionType mirrored = smsmTest::RotationMatrix(10.0, -20.0, 35.0);
  for (unsigned int k = 0; k < 3; ++k)
  {
    mirrored(k, 1) = -mirrored(k, 1); // determinant -1
  }
  const std::vector<std::pair<std::string, smsmTest::DirectionType>> directions{
    { "rotated", smsmTest::RotationMatrix(30.0, 15.0, -40.0) }, { "mirrored", mirrored }
  };
  for (const auto & entry : directions)
  {
    auto image = Voxelise(ImageAround(c, 22.0, { { 0.8, 1.0, 1.4 } }, entry.second), truth);
    auto filter = FilterType::New();
    filter->SetInput(image);
    filter->SetTargetEdgeLength(5.0);
    const Measured m = RunFilter(filter, truth, "sphere r=18 on a " + entry.first + " 0.8 x 1.0 x 1.4 grid, edge 5");
    ExpectValidSurface(m, 1, { 2 });
    std::cout << "  relative volume error " << (m.check.volume - volume) / volume << std::endl;
    EXPECT_NEAR(m.check.volume, volume, 0.05 * volume);
    EXPECT_LT(m.maxDistance, 1.5); // about one voxel of the coarsest axis
    ExpectOutwardNormals(m.model, truth, 0.5);
  }
}

TEST(SurfaceSensorMeshFilter, MaximumEdgeLengthSplitsTriangles)
{
  const PointType c = smsmTest::MakePoint(0.0, 0.0, 0.0);
  // A box has large flat faces that simplification reduces to a few large triangles.
  auto truth = [c](const PointType & p) {
    double       d = -1e9;
    const double half[3] = { 16.0, 11.0, 7.0 };
    for (unsigned int k = 0; k < 3; ++k)
    {
      d = std::max(d, std::abs(p[k] - c[k]) - half[k]);
    }
    return d;
  };
  auto image = Voxelise(ImageAround(c, 20.0, { { 1.0, 1.0, 1.0 } }), truth);
  auto coarse = FilterType::New();
  coarse->SetInput(image);
  coarse->SetTargetNumberOfFaces(60);
  coarse->SetMaximumEdgeLength(1000.0);
  const Measured unsplit = RunFilter(coarse, truth, "box, 60 faces, no splitting");
  ExpectValidSurface(unsplit, 1, { 2 });
  EXPECT_GT(unsplit.maxEdge, 10.0);
  for (double maximum : { 6.0, 3.0 })
  {
    auto filter = FilterType::New();
    filter->SetInput(image);
    filter->SetTargetNumberOfFaces(60);
    filter->SetMaximumEdgeLength(maximum);
    const Measured m = RunFilter(filter, truth, "box, 60 faces, maximum edge " + std::to_string(maximum));
    ExpectValidSurface(m, 1, { 2 });
    EXPECT_LE(m.maxEdge, maximum * (1.0 + 1e-12));
    EXPECT_LE(m.check.maximumEdgeLength, maximum * (1.0 + 1e-12));
    EXPECT_GT(m.model->GetNumberOfFaces(), unsplit.model->GetNumberOfFaces());
    // Splitting does not change the geometry.
    EXPECT_NEAR(m.check.volume, unsplit.check.volume, 1e-6 * unsplit.check.volume);
  }
}

TEST(SurfaceSensorMeshFilter, FaceCountTargetIsMet)
{
  const PointType c = smsmTest::MakePoint(0.0, 0.0, 0.0);
  auto            truth = Sphere(c, 22.0);
  auto            image = Voxelise(ImageAround(c, 26.0, { { 1.0, 1.0, 1.0 } }), truth);
  for (itk::SizeValueType target : { 200U, 800U, 2000U })
  {
    auto filter = FilterType::New();
    filter->SetInput(image);
    filter->SetTargetNumberOfFaces(target);
    const Measured m = RunFilter(filter, truth, "sphere r=22, target " + std::to_string(target) + " faces");
    ExpectValidSurface(m, 1, { 2 });
    const double faces = static_cast<double>(m.model->GetNumberOfFaces());
    std::cout << "  faces / target = " << faces / target << std::endl;
    EXPECT_NEAR(faces, static_cast<double>(target), 0.15 * target);
  }
}

TEST(SurfaceSensorMeshFilter, Deterministic)
{
  const PointType    c = smsmTest::MakePoint(0.0, 0.0, 0.0);
  auto               truth = Union(Torus(c, 15.0, 6.0), Sphere(smsmTest::MakePoint(0.0, 0.0, 0.0), 5.0));
  auto               image = Voxelise(ImageAround(c, 24.0, { { 1.0, 1.0, 1.0 } }), truth);
  ModelType::Pointer models[2];
  for (auto & model : models)
  {
    auto filter = FilterType::New();
    filter->SetInput(image);
    filter->SetTargetEdgeLength(5.0);
    filter->Update();
    model = filter->GetOutput();
  }
  ASSERT_EQ(models[0]->GetNumberOfMasses(), models[1]->GetNumberOfMasses());
  ASSERT_EQ(models[0]->GetNumberOfFaces(), models[1]->GetNumberOfFaces());
  ASSERT_EQ(models[0]->GetNumberOfSprings(), models[1]->GetNumberOfSprings());
  std::cout << "torus + sphere: " << models[0]->GetNumberOfMasses() << " masses, identical in two runs" << std::endl;
  for (std::size_t i = 0; i < models[0]->GetNumberOfMasses(); ++i)
  {
    EXPECT_EQ(models[0]->GetMass(i).position, models[1]->GetMass(i).position);
    EXPECT_EQ(models[0]->GetMass(i).normal, models[1]->GetMass(i).normal);
  }
  for (std::size_t f = 0; f < models[0]->GetNumberOfFaces(); ++f)
  {
    EXPECT_EQ(models[0]->GetFace(f).a, models[1]->GetFace(f).a);
    EXPECT_EQ(models[0]->GetFace(f).b, models[1]->GetFace(f).b);
    EXPECT_EQ(models[0]->GetFace(f).c, models[1]->GetFace(f).c);
  }
  for (std::size_t s = 0; s < models[0]->GetNumberOfSprings(); ++s)
  {
    EXPECT_EQ(models[0]->GetSpring(s).first, models[1]->GetSpring(s).first);
    EXPECT_EQ(models[0]->GetSpring(s).second, models[1]->GetSpring(s).second);
  }
}

TEST(SurfaceSensorMeshFilter, PolarityFromTheIntensityImage)
{
  const PointType c = smsmTest::MakePoint(0.0, 0.0, 0.0);
  auto            truth = Sphere(c, 10.0);
  auto            image = Voxelise(ImageAround(c, 14.0, { { 1.0, 1.0, 1.0 } }), truth, 3);
  for (double inside : { 200.0, 20.0 })
  {
    auto intensity = smsmTest::MakeImageAround<FloatImageType>(c, { { 16.0, 16.0, 16.0 } }, { { 0.7, 0.7, 0.7 } });
    itk::ImageRegionIteratorWithIndex<FloatImageType> it(intensity, intensity->GetBufferedRegion());
    for (; !it.IsAtEnd(); ++it)
    {
      PointType p;
      intensity->TransformIndexToPhysicalPoint(it.GetIndex(), p);
      it.Set(truth(p) <= 0.0 ? static_cast<float>(inside) : 100.0F);
    }
    auto filter = FilterType::New();
    filter->SetInput(image);
    filter->SetRegionLabel(3);
    filter->SetIntensityImage(intensity);
    filter->SetStiffness(2.5);
    filter->SetGroupName("wall");
    filter->Update();
    const int expected = inside > 100.0 ? 1 : -1;
    std::cout << "object intensity " << inside << " vs 100 outside: polarity " << filter->GetComputedPolarity() << " ("
              << filter->GetOutput()->GetGroup(0).parameters.at("polarity-source") << ")" << std::endl;
    EXPECT_EQ(filter->GetComputedPolarity(), expected);
    const ModelType * model = filter->GetOutput();
    EXPECT_EQ(model->GetGroup(0).name, "wall");
    EXPECT_EQ(model->GetGroup(0).sourceLabel, 3);
    for (const auto & mass : model->GetMasses())
    {
      EXPECT_EQ(mass.polarity, expected);
    }
    for (const auto & spring : model->GetSprings())
    {
      EXPECT_EQ(spring.stiffness, 2.5);
    }
    // A given polarity wins over the image.
    filter->SetPolarity(-expected);
    filter->Update();
    EXPECT_EQ(filter->GetOutput()->GetMass(0).polarity, -expected);
  }
}

// A region of many slices (a capsule 90 mm long on a 1 mm grid: over 63 slices, so the polarity's layers come
// from a sample of the slices): the means of the band and the shell are those of the noisy image's two sides.
TEST(SurfaceSensorMeshFilter, PolarityOfATallRegionFromSampledSlices)
{
  const PointType      c = smsmTest::MakePoint(0.0, 0.0, 0.0);
  const SignedDistance capsule = [](const PointType & p) {
    const double z = std::max(0.0, std::abs(p[2]) - 38.0);
    return std::sqrt(p[0] * p[0] + p[1] * p[1] + z * z) - 7.0;
  };
  auto image = smsmTest::MakeImageAround<LabelImageType>(c, { { 10.0, 10.0, 48.0 } }, { { 1.0, 1.0, 1.0 } });
  Voxelise(image, capsule, 1);
  for (const double inside : { 180.0, 40.0 })
  {
    auto intensity = FloatImageType::New();
    intensity->CopyInformation(image);
    intensity->SetRegions(image->GetLargestPossibleRegion());
    intensity->Allocate();
    std::size_t k = 0;
    for (itk::ImageRegionIteratorWithIndex<FloatImageType> it(intensity, intensity->GetBufferedRegion()); !it.IsAtEnd();
         ++it, ++k)
    {
      const double noise = static_cast<double>((k * 2654435761u) % 21) - 10.0; // mean 0
      it.Set(static_cast<float>((image->GetPixel(it.GetIndex()) == 1 ? inside : 100.0) + noise));
    }
    auto filter = FilterType::New();
    filter->SetInput(image);
    filter->SetIntensityImage(intensity);
    filter->SetTargetEdgeLength(4.0);
    filter->Update();
    const std::string source = filter->GetOutput()->GetGroup(0).parameters.at("polarity-source");
    std::cout << source << std::endl;
    EXPECT_EQ(filter->GetComputedPolarity(), inside > 100.0 ? 1 : -1);
    double meanInside = 0.0, meanOutside = 0.0;
    ASSERT_EQ(std::sscanf(source.c_str(), "image (mean inside %lf, outside %lf)", &meanInside, &meanOutside), 2);
    EXPECT_NEAR(meanInside, inside, 1.5);
    EXPECT_NEAR(meanOutside, 100.0, 1.5);
  }
}

TEST(SurfaceSensorMeshFilter, BadInputThrows)
{
  const PointType c = smsmTest::MakePoint(0.0, 0.0, 0.0);
  auto            image = Voxelise(ImageAround(c, 10.0, { { 1.0, 1.0, 1.0 } }), Sphere(c, 6.0));
  auto            expectThrow = [&image](const std::function<void(FilterType *)> & configure, const char * what) {
    auto filter = FilterType::New();
    filter->SetInput(image);
    configure(filter);
    try
    {
      filter->Update();
      ADD_FAILURE() << what << ": no exception";
    }
    catch (const itk::ExceptionObject & e)
    {
      std::cout << what << ": " << e.GetDescription() << std::endl;
    }
  };
  expectThrow([](FilterType * f) { f->SetRegionLabel(7); }, "label not present");
  expectThrow([](FilterType * f) { f->SetTargetEdgeLength(0.0); }, "zero target edge");
  expectThrow([](FilterType * f) { f->SetTargetEdgeLength(-3.0); }, "negative target edge");
  expectThrow([](FilterType * f) { f->SetTargetEdgeLength(std::nan("")); }, "NaN target edge");
  expectThrow([](FilterType * f) { f->SetTargetEdgeLength(std::numeric_limits<double>::infinity()); },
              "infinite target edge");
  expectThrow([](FilterType * f) { f->SetMaximumEdgeLength(-1.0); }, "negative maximum edge");
  expectThrow([](FilterType * f) { f->SetMaximumEdgeLength(std::nan("")); }, "NaN maximum edge");
  expectThrow([](FilterType * f) { f->SetStiffness(std::nan("")); }, "NaN stiffness");

  auto empty =
    smsmTest::MakeImage({ { 10, 10, 10 } }, { { 1.0, 1.0, 1.0 } }, c, smsmTest::DirectionType::GetIdentity());
  auto filter = FilterType::New();
  filter->SetInput(empty);
  EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  auto noInput = FilterType::New();
  EXPECT_THROW(noInput->Update(), itk::ExceptionObject);
}

TEST(SurfaceSensorMeshFilter, LargeVolumesWithCoarseTargets)
{
  // Timing is printed, not asserted (the machine is shared).
  for (unsigned int n : { 128U, 256U })
  {
    const double    c0 = 0.5 * (n - 1.0);
    const PointType c = smsmTest::MakePoint(c0, c0, c0);
    const double    r = 0.4 * n;
    auto            image = smsmTest::MakeImage({ { n, n, n } },
                                     { { 1.0, 1.0, 1.0 } },
                                     smsmTest::MakePoint(0.0, 0.0, 0.0),
                                     smsmTest::DirectionType::GetIdentity());
    auto            truth = Sphere(c, r);
    Voxelise(image, truth);
    auto filter = FilterType::New();
    filter->SetInput(image);
    filter->SetTargetEdgeLength(0.2 * r);
    const Measured m = RunFilter(filter, truth, "sphere in " + std::to_string(n) + "^3, edge r/5");
    ExpectValidSurface(m, 1, { 2 });
    const double volume = 4.0 / 3.0 * pi * r * r * r;
    EXPECT_NEAR(m.check.volume, volume, 0.05 * volume);
    EXPECT_LT(m.maxDistance, 0.06 * r);
  }
}

TEST(SurfaceSensorMeshFilter, CheckTriangleMeshDetectsDefects)
{
  // A tetrahedron, outward.
  itk::SMSMTriangleMesh tetra;
  tetra.points = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
  tetra.triangles = { { 0, 2, 1 }, { 0, 1, 3 }, { 0, 3, 2 }, { 1, 2, 3 } };
  auto check = itk::SMSMCheckTriangleMesh(tetra, true);
  EXPECT_TRUE(check.IsValidClosedSurface());
  EXPECT_EQ(check.componentEulerCharacteristics, std::vector<long>{ 2 });
  EXPECT_NEAR(check.volume, 1.0 / 6.0, 1e-12);
  // Flipped face: not consistently oriented.
  auto flipped = tetra;
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  EXPECT_FALSE(itk::SMSMCheckTriangleMesh(flipped, false).consistentlyOriented);
  // Missing face: open.
  auto open = tetra;
  open.triangles.pop_back();
  check = itk::SMSMCheckTriangleMesh(open, false);
  EXPECT_FALSE(check.closed);
  EXPECT_EQ(check.boundaryEdges, 3U);
  // Two tetrahedra through each other: self-intersecting.
  auto both = tetra;
  for (const auto & p : tetra.points)
  {
    both.points.push_back({ p[0] + 0.3, p[1] + 0.3, p[2] + 0.2 });
  }
  for (const auto & t : tetra.triangles)
  {
    both.triangles.push_back({ t[0] + 4, t[1] + 4, t[2] + 4 });
  }
  check = itk::SMSMCheckTriangleMesh(both, true);
  EXPECT_EQ(check.components, 2U);
  EXPECT_TRUE(check.selfIntersectionTested);
  EXPECT_TRUE(check.selfIntersecting);
  // Mask topology: a solid cube has Euler characteristic 1, a ring 0.
  std::vector<std::uint8_t> ring(5 * 5 * 3, 0);
  for (std::size_t y = 1; y < 4; ++y)
  {
    for (std::size_t x = 1; x < 4; ++x)
    {
      if (!(x == 2 && y == 2))
      {
        ring[5 * 5 + 5 * y + x] = 1;
      }
    }
  }
  std::size_t components = 0;
  long        euler = 0;
  itk::SMSMMaskTopology(ring.data(), { { 5, 5, 3 } }, components, euler);
  EXPECT_EQ(components, 1U);
  EXPECT_EQ(euler, 0);
}

// SMSMMaskTopology against a plain reference (each voxel counted on its own, components by flood fill) on
// random masks of several densities and shapes, values 0 and non-zero (any non-zero value is foreground).
TEST(SurfaceSensorMeshFilter, MaskTopologyMatchesAPlainCount)
{
  std::mt19937 random(5);
  for (int trial = 0; trial < 60; ++trial)
  {
    const std::array<std::size_t, 3> size{ { 1 + static_cast<std::size_t>(random() % 40),
                                             1 + static_cast<std::size_t>(random() % 9),
                                             1 + static_cast<std::size_t>(random() % 7) } };
    const std::size_t                nx = size[0], ny = size[1], nz = size[2];
    const double                     density = 0.1 + 0.8 * static_cast<double>(trial % 9) / 8.0;
    std::bernoulli_distribution      on(density);
    std::vector<std::uint8_t>        mask(nx * ny * nz);
    for (auto & m : mask)
    {
      m = on(random) ? static_cast<std::uint8_t>(1 + random() % 3) : 0;
    }
    const auto at = [&](std::size_t x, std::size_t y, std::size_t z) -> bool {
      return x < nx && y < ny && z < nz && mask[x + nx * (y + ny * z)] != 0;
    };
    long v = 0, e = 0, f = 0, c = 0;
    for (std::size_t z = 0; z < nz; ++z)
      for (std::size_t y = 0; y < ny; ++y)
        for (std::size_t x = 0; x < nx; ++x)
        {
          if (!at(x, y, z))
            continue;
          ++v;
          e += at(x + 1, y, z) + at(x, y + 1, z) + at(x, y, z + 1);
          f += (at(x + 1, y, z) && at(x, y + 1, z) && at(x + 1, y + 1, z)) +
               (at(x + 1, y, z) && at(x, y, z + 1) && at(x + 1, y, z + 1)) +
               (at(x, y + 1, z) && at(x, y, z + 1) && at(x, y + 1, z + 1));
          c += at(x + 1, y, z) && at(x, y + 1, z) && at(x, y, z + 1) && at(x + 1, y + 1, z) && at(x + 1, y, z + 1) &&
               at(x, y + 1, z + 1) && at(x + 1, y + 1, z + 1);
        }
    std::vector<char> seen(mask.size(), 0);
    std::size_t       expectedComponents = 0;
    for (std::size_t i = 0; i < mask.size(); ++i)
    {
      if (mask[i] == 0 || seen[i])
        continue;
      ++expectedComponents;
      std::vector<std::size_t> stack{ i };
      seen[i] = 1;
      while (!stack.empty())
      {
        const std::size_t j = stack.back();
        stack.pop_back();
        const std::size_t                        x = j % nx, y = (j / nx) % ny, z = j / (nx * ny);
        const std::array<std::array<long, 3>, 6> steps{
          { { -1, 0, 0 }, { 1, 0, 0 }, { 0, -1, 0 }, { 0, 1, 0 }, { 0, 0, -1 }, { 0, 0, 1 } }
        };
        for (const auto & s : steps)
        {
          const std::size_t a = x + static_cast<std::size_t>(s[0]), b = y + static_cast<std::size_t>(s[1]),
                            d = z + static_cast<std::size_t>(s[2]);
          if (at(a, b, d) && !seen[a + nx * (b + ny * d)])
          {
            seen[a + nx * (b + ny * d)] = 1;
            stack.push_back(a + nx * (b + ny * d));
          }
        }
      }
    }
    std::size_t components = 0;
    long        euler = 0;
    itk::SMSMMaskTopology(mask.data(), size, components, euler);
    EXPECT_EQ(euler, v - e + f - c) << "trial " << trial;
    EXPECT_EQ(components, expectedComponents) << "trial " << trial;
  }
}

TEST(SurfaceSensorMeshFilter, DenseSurfaceHasTheTopologyOfTheMask)
{
  // Random masks (fixed seed): the unsimplified, unsmoothed surface is a closed manifold with the 6-connected
  // components of the mask. (Its Euler characteristic follows VTK's marching-cubes case table, which differs
  // from the (6,26) count in ambiguous configurations; both are printed.)
  std::uint32_t state = 12345U;
  auto          next = [&state]() {
    state = state * 1664525U + 1013904223U;
    return state >> 8;
  };
  itk::SMSMSurfaceMeshParameters parameters;
  parameters.targetNumberOfFaces = 1000000000;
  parameters.maximumEdgeLength = 1000.0;
  parameters.smoothingIterations = 0;
  parameters.allowDownsampling = false;
  const std::array<double, 9> identity{ { 1, 0, 0, 0, 1, 0, 0, 0, 1 } };
  const std::array<double, 3> origin{ { 0, 0, 0 } };
  for (double density : { 0.2, 0.4, 0.6 })
  {
    const std::array<std::size_t, 3> size{ { 14, 13, 12 } };
    std::vector<std::uint8_t>        mask(size[0] * size[1] * size[2]);
    for (auto & v : mask)
    {
      v = (next() % 1000U) < density * 1000.0 ? 1 : 0;
    }
    std::size_t components = 0;
    long        euler = 0;
    itk::SMSMMaskTopology(mask.data(), size, components, euler);
    const auto result = itk::SMSMComputeSurfaceMesh(mask.data(), size, identity, origin, parameters);
    long       surfaceEuler = 0;
    for (long e : result.check.componentEulerCharacteristics)
    {
      surfaceEuler += e;
    }
    std::cout << "random mask, density " << density << ": mask components " << components << ", (6,26) Euler " << euler
              << "; surface " << result.finalFaces << " faces, components " << result.check.components << ", Euler "
              << surfaceEuler << std::endl;
    EXPECT_TRUE(result.check.IsValidClosedSurface());
    EXPECT_EQ(result.check.components, components);
    EXPECT_EQ(result.finalFaces, result.denseFaces);
  }
  // Smooth shapes have no ambiguous configurations: surface Euler = 2 x (6,26) Euler of the mask.
  const std::array<std::size_t, 3> size{ { 40, 40, 20 } };
  for (int shape = 0; shape < 2; ++shape)
  {
    std::vector<std::uint8_t> mask(size[0] * size[1] * size[2], 0);
    for (std::size_t z = 0; z < size[2]; ++z)
    {
      for (std::size_t y = 0; y < size[1]; ++y)
      {
        for (std::size_t x = 0; x < size[0]; ++x)
        {
          const double dx = x - 19.5;
          const double dy = y - 19.5;
          const double dz = z - 9.5;
          const double rho = std::sqrt(dx * dx + dy * dy);
          const bool   inside =
            shape == 0 ? (rho * rho + dz * dz < 81.0) : ((rho - 12.0) * (rho - 12.0) + dz * dz < 25.0);
          mask[(z * size[1] + y) * size[0] + x] = inside ? 1 : 0;
        }
      }
    }
    std::size_t components = 0;
    long        euler = 0;
    itk::SMSMMaskTopology(mask.data(), size, components, euler);
    const auto result = itk::SMSMComputeSurfaceMesh(mask.data(), size, identity, origin, parameters);
    std::cout << (shape == 0 ? "ball" : "torus") << ": mask (6,26) Euler " << euler << ", surface Euler "
              << result.check.componentEulerCharacteristics.at(0) << std::endl;
    EXPECT_EQ(components, 1U);
    EXPECT_EQ(euler, shape == 0 ? 1 : 0);
    EXPECT_EQ(result.check.componentEulerCharacteristics.at(0), 2 * euler);
  }
}

// A thin shell whose wall thickness varies from a fraction of a voxel to two voxels, so it has holes and walls
// thinner than the target edge: a plain simplification to the target makes the two sides of the wall cross. The
// surface must still be simplified (an error-bounded simplification, the dense surface kept only around the
// remaining crossings), not left at the dense marching-cubes surface.
TEST(SurfaceSensorMeshFilter, ThinWallsWithHolesAreSimplifiedNotLeftDense)
{
  struct Variant
  {
    std::size_t n;
    double      radius;
    double      period;
    double      edge;
  };
  for (const Variant & variant : { Variant{ 72, 28.0, 3.0, 12.0 }, Variant{ 64, 24.0, 4.0, 10.0 } })
  {
    const std::size_t                n = variant.n;
    const std::array<std::size_t, 3> size{ { n, n, n } };
    std::vector<std::uint8_t>        mask(n * n * n, 0);
    const double                     c = (static_cast<double>(n) - 1.0) / 2.0;
    std::size_t                      voxels = 0;
    for (std::size_t z = 0; z < n; ++z)
    {
      for (std::size_t y = 0; y < n; ++y)
      {
        for (std::size_t x = 0; x < n; ++x)
        {
          const double r = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
          const double thickness = 2.0 * (1.0 + 0.8 * std::sin(static_cast<double>(x) / variant.period) *
                                                  std::sin(static_cast<double>(y) / variant.period));
          const bool   inside = r > variant.radius && r < variant.radius + thickness;
          mask[(z * n + y) * n + x] = inside ? 1 : 0;
          voxels += inside ? 1 : 0;
        }
      }
    }
    itk::SMSMSurfaceMeshParameters parameters;
    parameters.targetEdgeLength = variant.edge;
    const std::array<double, 9> identity{ { 1, 0, 0, 0, 1, 0, 0, 0, 1 } };
    const std::array<double, 3> origin{ { 0, 0, 0 } };
    const auto                  result = itk::SMSMComputeSurfaceMesh(mask.data(), size, identity, origin, parameters);
    std::cout << "thin shell " << n << "^3, radius " << variant.radius << ", edge " << variant.edge << ": dense "
              << result.denseFaces << " faces, target " << result.targetFaces << ", final " << result.finalFaces
              << ", error bound " << result.errorBound << " mm, kept " << result.keptVertices << " dense vertices, "
              << result.check.components << " components; notes: " << result.notes << std::endl;
    EXPECT_TRUE(result.check.IsValidClosedSurface());
    EXPECT_TRUE(result.check.selfIntersectionTested);
    EXPECT_FALSE(result.check.selfIntersecting);
    EXPECT_GT(result.errorBound, 0.0); // every plain simplification crossed itself
    EXPECT_DOUBLE_EQ(result.errorBound, 0.25);
    EXPECT_LT(result.finalFaces, result.denseFaces / 2); // before: the dense surface itself
    // The simplified shell encloses the mask's volume (within 10%: the wall is one to four voxels thick).
    EXPECT_NEAR(result.check.volume, static_cast<double>(voxels), 0.1 * static_cast<double>(voxels));
  }
}
