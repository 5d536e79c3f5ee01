/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Small hand-made models shared by the tests (header only, test code).
#ifndef itkSMSMTestModels_h
#define itkSMSMTestModels_h

#include "itkStableMassSpringModel.h"

#include <numeric>
#include <vector>

namespace itk
{
namespace SMSMTest
{

inline StableMassSpringModel::PointType
Point3(double x, double y, double z)
{
  StableMassSpringModel::PointType p;
  p[0] = x;
  p[1] = y;
  p[2] = z;
  return p;
}

/** Adds a closed octahedron surface group (6 masses on the axes at `radius` from `centre`, 8 outward faces,
 * 12 edge springs) and returns the index of its first mass. */
inline StableMassSpringModel::MassIndexType
AddOctahedron(StableMassSpringModel &                  model,
              const StableMassSpringModel::PointType & centre,
              double                                   radius,
              const std::string &                      name = "surface")
{
  using ModelType = StableMassSpringModel;
  ModelType::SensorGroup group;
  group.name = name;
  group.kind = ModelType::GroupKind::Surface;
  group.sourceLabel = 1;
  group.parameters["targetFaces"] = "8";
  const ModelType::GroupIndexType g = model.AddGroup(group);
  const auto                      first = static_cast<ModelType::MassIndexType>(model.GetNumberOfMasses());
  // 0:+x 1:-x 2:+y 3:-y 4:+z 5:-z
  for (unsigned int axis = 0; axis < 3; ++axis)
  {
    for (int sign : { 1, -1 })
    {
      ModelType::Mass m;
      m.position = centre;
      m.position[axis] += sign * radius;
      m.group = g;
      m.sensorKind = ModelType::SensorKind::Contour;
      m.polarity = 1;
      m.normal.Fill(0.0);
      m.normal[axis] = sign;
      model.AddMass(m);
    }
  }
  for (int sx : { 1, -1 })
  {
    for (int sy : { 1, -1 })
    {
      for (int sz : { 1, -1 })
      {
        const ModelType::MassIndexType x = first + (sx > 0 ? 0 : 1);
        const ModelType::MassIndexType y = first + (sy > 0 ? 2 : 3);
        const ModelType::MassIndexType z = first + (sz > 0 ? 4 : 5);
        if (sx * sy * sz > 0)
        {
          model.AddFace(x, y, z);
        }
        else
        {
          model.AddFace(x, z, y);
        }
      }
    }
  }
  for (ModelType::MassIndexType a = 0; a < 6; ++a)
  {
    for (ModelType::MassIndexType b = a + 1; b < 6; ++b)
    {
      if (a / 2 != b / 2) // not opposite vertices
      {
        model.AddSpring(first + a, first + b);
      }
    }
  }
  return first;
}

/** An octahedron surface group ("surface") around a volumetric group ("core") of one centre mass, joined by six
 * links; anchored, with generation parameters and the mass torsion frame. */
inline StableMassSpringModel::Pointer
MakeOctahedronModel(double radius = 10.0, const StableMassSpringModel::PointType & centre = Point3(1.0, 2.0, 3.0))
{
  using ModelType = StableMassSpringModel;
  auto                           model = ModelType::New();
  const ModelType::MassIndexType first = AddOctahedron(*model, centre, radius);
  ModelType::SensorGroup         core;
  core.name = "core";
  core.kind = ModelType::GroupKind::Volumetric;
  core.sourceLabel = 2;
  core.parameters["sensorSpacing"] = "5.5";
  core.parameters["note"] = "with spaces, = signs and \"quotes\"";
  const ModelType::GroupIndexType g = model->AddGroup(core);
  ModelType::Mass                 m;
  m.position = centre;
  m.group = g;
  m.sensorKind = ModelType::SensorKind::Intensity;
  m.targetIntensity = 123.25;
  m.intensityTolerance = 17.5;
  m.mass = 2.0;
  m.fixed = true;
  const ModelType::MassIndexType c = model->AddMass(m);
  for (ModelType::MassIndexType k = 0; k < 6; ++k)
  {
    model->AddSpring(c, first + k, 0.5);
  }
  model->Anchor();
  model->SetTorsionFrame(ModelType::TorsionFrame::Mass);
  model->SetGenerationParameter("sensorSpacing", "5.5");
  model->SetGenerationParameter("input", "octahedron");
  return model;
}

/** Number of connected components of a model's spring graph (1 for a connected model). */
inline std::size_t
CountSpringComponents(const StableMassSpringModel & model)
{
  std::vector<std::size_t> parent(model.GetNumberOfMasses());
  std::iota(parent.begin(), parent.end(), std::size_t{ 0 });
  auto find = [&parent](std::size_t x) {
    while (parent[x] != x)
    {
      x = parent[x] = parent[parent[x]];
    }
    return x;
  };
  for (const auto & s : model.GetSprings())
  {
    parent[find(s.first)] = find(s.second);
  }
  std::size_t components = 0;
  for (std::size_t i = 0; i < parent.size(); ++i)
  {
    components += find(i) == i;
  }
  return components;
}

} // namespace SMSMTest
} // namespace itk

#endif
