/*=========================================================================
 *
 *  StableMassSpringModels: hand-built models and synthetic images for the registration tests.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef smsmRegistrationTestModels_h
#define smsmRegistrationTestModels_h

#include "itkImage.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "detail/itkSMSMRigidFit.h"
#include "itkStableMassSpringModel.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

namespace smsmtest
{
using ModelType = itk::StableMassSpringModel;
using ImageType = itk::Image<float, 3>;
using MaskType = itk::Image<unsigned char, 3>;
using V3 = itk::SMSMVector3;

/** A subdivided icosahedron on a sphere: vertices and outward (counter-clockwise seen from outside)
 * triangles. subdivisions 0: 12 vertices; 1: 42; 2: 162; 3: 642. */
inline void
MakeIcosphere(double                                      radius,
              unsigned int                                subdivisions,
              const V3 &                                  centre,
              std::vector<V3> &                           vertices,
              std::vector<std::array<std::uint32_t, 3>> & faces)
{
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  vertices = { { -1, t, 0 },  { 1, t, 0 },  { -1, -t, 0 }, { 1, -t, 0 }, { 0, -1, t },  { 0, 1, t },
               { 0, -1, -t }, { 0, 1, -t }, { t, 0, -1 },  { t, 0, 1 },  { -t, 0, -1 }, { -t, 0, 1 } };
  faces = { { 0, 11, 5 },  { 0, 5, 1 },  { 0, 1, 7 },  { 0, 7, 10 }, { 0, 10, 11 }, { 1, 5, 9 }, { 5, 11, 4 },
            { 11, 10, 2 }, { 10, 7, 6 }, { 7, 1, 8 },  { 3, 9, 4 },  { 3, 4, 2 },   { 3, 2, 6 }, { 3, 6, 8 },
            { 3, 8, 9 },   { 4, 9, 5 },  { 2, 4, 11 }, { 6, 2, 10 }, { 8, 6, 7 },   { 9, 8, 1 } };
  auto normalise = [](V3 & v) {
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    v = { v[0] / n, v[1] / n, v[2] / n };
  };
  for (V3 & v : vertices)
  {
    normalise(v);
  }
  for (unsigned int s = 0; s < subdivisions; ++s)
  {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
    auto                                                             midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      const auto it = midpoints.find(key);
      if (it != midpoints.end())
      {
        return it->second;
      }
      V3 m{ 0.5 * (vertices[a][0] + vertices[b][0]),
            0.5 * (vertices[a][1] + vertices[b][1]),
            0.5 * (vertices[a][2] + vertices[b][2]) };
      normalise(m);
      vertices.push_back(m);
      const auto index = static_cast<std::uint32_t>(vertices.size() - 1);
      midpoints[key] = index;
      return index;
    };
    std::vector<std::array<std::uint32_t, 3>> next;
    for (const auto & f : faces)
    {
      const std::uint32_t ab = midpoint(f[0], f[1]);
      const std::uint32_t bc = midpoint(f[1], f[2]);
      const std::uint32_t ca = midpoint(f[2], f[0]);
      next.push_back({ f[0], ab, ca });
      next.push_back({ f[1], bc, ab });
      next.push_back({ f[2], ca, bc });
      next.push_back({ ab, bc, ca });
    }
    faces = next;
  }
  for (V3 & v : vertices)
  {
    v = { centre[0] + radius * v[0], centre[1] + radius * v[1], centre[2] + radius * v[2] };
  }
}

/** A ball model: an icosphere surface group ("surface": contour sensors, polarity +1, edge springs,
 * faces) and a volumetric group ("interior": intensity sensors with the given target on a cubic lattice
 * inside 0.65 R, springs between lattice neighbours up to the diagonal), each surface mass linked to its
 * closest interior mass by a spring of stiffness linkStiffness; anchored. */
inline ModelType::Pointer
MakeBallModel(double       radius,
              const V3 &   centre = { 0, 0, 0 },
              unsigned int subdivisions = 2,
              double       insideIntensity = 100.0,
              double       tolerance = 25.0,
              bool         withInterior = true,
              double       linkStiffness = 0.25)
{
  auto                   model = ModelType::New();
  ModelType::SensorGroup surfaceGroup;
  surfaceGroup.name = "surface";
  surfaceGroup.kind = ModelType::GroupKind::Surface;
  surfaceGroup.sourceLabel = 1;
  const auto                                sg = model->AddGroup(surfaceGroup);
  std::vector<V3>                           vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
  MakeIcosphere(radius, subdivisions, centre, vertices, faces);
  for (const V3 & v : vertices)
  {
    ModelType::Mass m;
    m.position = ModelType::PointType(v.data());
    m.group = sg;
    m.sensorKind = ModelType::SensorKind::Contour;
    m.polarity = 1;
    for (unsigned int a = 0; a < 3; ++a)
    {
      m.normal[a] = (v[a] - centre[a]) / radius;
    }
    model->AddMass(m);
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, bool> edges;
  for (const auto & f : faces)
  {
    model->AddFace(f[0], f[1], f[2]);
    for (unsigned int e = 0; e < 3; ++e)
    {
      const std::uint32_t a = f[e];
      const std::uint32_t b = f[(e + 1) % 3];
      edges[std::make_pair(std::min(a, b), std::max(a, b))] = true;
    }
  }
  for (const auto & e : edges)
  {
    model->AddSpring(e.first.first, e.first.second, 1.0);
  }
  if (withInterior)
  {
    ModelType::SensorGroup interiorGroup;
    interiorGroup.name = "interior";
    interiorGroup.kind = ModelType::GroupKind::Volumetric;
    interiorGroup.sourceLabel = 1;
    const auto                 ig = model->AddGroup(interiorGroup);
    const double               h = radius / 3.0;
    const int                  k = 3;
    std::vector<std::uint32_t> interior;
    for (int z = -k; z <= k; ++z)
    {
      for (int y = -k; y <= k; ++y)
      {
        for (int x = -k; x <= k; ++x)
        {
          const V3 o{ x * h, y * h, z * h };
          if (std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]) <= 0.65 * radius)
          {
            ModelType::Mass m;
            m.position = ModelType::PointType(V3{ centre[0] + o[0], centre[1] + o[1], centre[2] + o[2] }.data());
            m.group = ig;
            m.sensorKind = ModelType::SensorKind::Intensity;
            m.targetIntensity = insideIntensity;
            m.intensityTolerance = tolerance;
            interior.push_back(model->AddMass(m));
          }
        }
      }
    }
    for (std::size_t i = 0; i < interior.size(); ++i)
    {
      for (std::size_t j = i + 1; j < interior.size(); ++j)
      {
        const double d = (model->GetMass(interior[i]).position - model->GetMass(interior[j]).position).GetNorm();
        if (d < 1.5 * h)
        {
          model->AddSpring(interior[i], interior[j], 1.0);
        }
      }
    }
    for (std::uint32_t s = 0; s < vertices.size(); ++s)
    {
      double        best = 1e300;
      std::uint32_t closest = interior.front();
      for (std::uint32_t i : interior)
      {
        const double d = (model->GetMass(i).position - model->GetMass(s).position).GetNorm();
        if (d < best)
        {
          best = d;
          closest = i;
        }
      }
      model->AddSpring(s, closest, linkStiffness);
    }
  }
  model->Anchor();
  model->SetTorsionFrame(ModelType::TorsionFrame::Model);
  return model;
}

/** A grid: size, spacing, origin, and a rotation (angle in degrees about a unit axis) as direction. */
inline ImageType::Pointer
MakeGrid(unsigned int size,
         double       spacingX,
         double       spacingY,
         double       spacingZ,
         const V3 &   centre,
         double       angleDegrees = 0.0,
         V3           axis = { 0, 0, 1 })
{
  auto                  image = ImageType::New();
  ImageType::RegionType region;
  region.SetSize({ { size, size, size } });
  image->SetRegions(region);
  ImageType::SpacingType spacing;
  spacing[0] = spacingX;
  spacing[1] = spacingY;
  spacing[2] = spacingZ;
  image->SetSpacing(spacing);
  const double an = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  axis = { axis[0] / an, axis[1] / an, axis[2] / an };
  const double             a = angleDegrees * M_PI / 180.0;
  const double             c = std::cos(a);
  const double             s = std::sin(a);
  ImageType::DirectionType d;
  for (unsigned int i = 0; i < 3; ++i)
  {
    for (unsigned int j = 0; j < 3; ++j)
    {
      d[i][j] = (i == j ? c : 0.0) + (1 - c) * axis[i] * axis[j];
    }
  }
  d[0][1] -= s * axis[2];
  d[0][2] += s * axis[1];
  d[1][0] += s * axis[2];
  d[1][2] -= s * axis[0];
  d[2][0] -= s * axis[1];
  d[2][1] += s * axis[0];
  image->SetDirection(d);
  // Origin such that the grid centre is at `centre`.
  ImageType::PointType origin;
  for (unsigned int i = 0; i < 3; ++i)
  {
    origin[i] = 0.0;
  }
  image->SetOrigin(origin);
  itk::ContinuousIndex<double, 3> mid;
  for (unsigned int i = 0; i < 3; ++i)
  {
    mid[i] = 0.5 * (size - 1);
  }
  ImageType::PointType p;
  image->TransformContinuousIndexToPhysicalPoint(mid, p);
  for (unsigned int i = 0; i < 3; ++i)
  {
    origin[i] = centre[i] - p[i];
  }
  image->SetOrigin(origin);
  image->Allocate();
  image->FillBuffer(0.0f);
  return image;
}

/** Fills an image with a blurred bright ball (erf edge profile of width blur mm) plus Gaussian noise. A
 * dark cone (cosine of the angle to darkAxis above darkCosine) removes a sector of the ball. */
inline void
FillBall(ImageType *  image,
         const V3 &   centre,
         double       radius,
         double       inside = 100.0,
         double       outside = 0.0,
         double       blur = 0.8,
         double       noise = 0.0,
         unsigned int seed = 1,
         double       darkCosine = 2.0,
         V3           darkAxis = { 0, 0, 1 })
{
  std::mt19937                     random(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (itk::ImageRegionIteratorWithIndex<ImageType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    ImageType::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const V3     d{ p[0] - centre[0], p[1] - centre[1], p[2] - centre[2] };
    const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double       value = outside + (inside - outside) * 0.5 * std::erfc((r - radius) / (std::sqrt(2.0) * blur));
    if (r > 0.0 && (d[0] * darkAxis[0] + d[1] * darkAxis[1] + d[2] * darkAxis[2]) / r > darkCosine)
    {
      value = outside;
    }
    if (noise > 0.0)
    {
      value += noise * gauss(random);
    }
    it.Set(static_cast<float>(value));
  }
}

/** Dice of a mask against the analytic ball (voxel centres inside radius). */
inline double
DiceWithBall(const MaskType * mask, const V3 & centre, double radius)
{
  std::size_t both = 0, a = 0, b = 0;
  for (itk::ImageRegionConstIteratorWithIndex<MaskType> it(mask, mask->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    MaskType::PointType p;
    mask->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const double r = std::hypot(p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]);
    const bool   truth = r <= radius;
    const bool   seg = it.Get() != 0;
    both += (truth && seg) ? 1 : 0;
    a += truth ? 1 : 0;
    b += seg ? 1 : 0;
  }
  return (a + b) == 0 ? 1.0 : 2.0 * both / static_cast<double>(a + b);
}

/** RMS distance between two point sets after the best rigid alignment of `a` onto `b` (Kabsch). */
inline double
RigidResidual(const std::vector<V3> & a, const std::vector<V3> & b, double * rotationAngleDegrees = nullptr)
{
  const double n = static_cast<double>(a.size());
  V3           ca{ 0, 0, 0 }, cb{ 0, 0, 0 };
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    for (unsigned int k = 0; k < 3; ++k)
    {
      ca[k] += a[i][k] / n;
      cb[k] += b[i][k] / n;
    }
  }
  itk::SMSMMatrix3 H{};
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int c = 0; c < 3; ++c)
      {
        H[3 * r + c] += (b[i][r] - cb[r]) * (a[i][c] - ca[c]);
      }
    }
  }
  const itk::SMSMMatrix3 R = itk::SMSMNearestRotation(H);
  if (rotationAngleDegrees != nullptr)
  {
    const double cosine = std::clamp(0.5 * (R[0] + R[4] + R[8] - 1.0), -1.0, 1.0);
    *rotationAngleDegrees = std::acos(cosine) * 180.0 / M_PI;
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    const V3 d{ a[i][0] - ca[0], a[i][1] - ca[1], a[i][2] - ca[2] };
    for (unsigned int r = 0; r < 3; ++r)
    {
      const double x = R[3 * r] * d[0] + R[3 * r + 1] * d[1] + R[3 * r + 2] * d[2] + cb[r];
      sum += (x - b[i][r]) * (x - b[i][r]);
    }
  }
  return std::sqrt(sum / n);
}

inline std::vector<V3>
Positions(const ModelType * model)
{
  std::vector<V3> p;
  for (const auto & m : model->GetMasses())
  {
    p.push_back({ m.position[0], m.position[1], m.position[2] });
  }
  return p;
}

} // namespace smsmtest

#endif
