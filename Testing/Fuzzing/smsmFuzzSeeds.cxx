/*=========================================================================
 *
 *  StableMassSpringModels: seed corpus for the model-file fuzzer
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Writes a small but complete model (a surface group with faces and contour sensors, a volumetric group
// with an intensity sensor, links between them) and an empty model with the library's writer, and checks
// that both read back. Testing/Fuzzing/Seeds/model holds the same two files, and the same model in VTK's other
// encodings, which the reader refuses.
// Usage: smsmFuzzSeeds OUTPUT_DIRECTORY
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include <iostream>
#include <string>

namespace
{
itk::StableMassSpringModel::Pointer
MakeModel()
{
  using ModelType = itk::StableMassSpringModel;
  auto                   model = ModelType::New();
  ModelType::SensorGroup surface;
  surface.name = "surface";
  surface.kind = ModelType::GroupKind::Surface;
  surface.sourceLabel = 1;
  surface.parameters["edgeLength"] = "4";
  const auto             s = model->AddGroup(surface);
  ModelType::SensorGroup volume;
  volume.name = "volume";
  volume.kind = ModelType::GroupKind::Volumetric;
  volume.sourceLabel = 2;
  volume.parameters["sensorSpacing"] = "3";
  const auto v = model->AddGroup(volume);

  const double corners[4][3] = { { 0, 0, 0 }, { 10, 0, 0 }, { 0, 10, 0 }, { 0, 0, 10 } };
  for (const auto & c : corners)
  {
    ModelType::Mass m;
    m.position[0] = c[0];
    m.position[1] = c[1];
    m.position[2] = c[2];
    m.group = s;
    m.sensorKind = ModelType::SensorKind::Contour;
    m.polarity = 1;
    model->AddMass(m);
  }
  ModelType::Mass centre;
  centre.position.Fill(2.5);
  centre.group = v;
  centre.targetIntensity = 100.0;
  centre.intensityTolerance = 15.0;
  const auto c = model->AddMass(centre);
  // Outward-oriented faces of the tetrahedron.
  model->AddFace(0, 2, 1);
  model->AddFace(0, 1, 3);
  model->AddFace(0, 3, 2);
  model->AddFace(1, 2, 3);
  const unsigned int edges[6][2] = { { 0, 1 }, { 0, 2 }, { 0, 3 }, { 1, 2 }, { 1, 3 }, { 2, 3 } };
  for (const auto & e : edges)
  {
    model->AddSpring(e[0], e[1], 1.0);
  }
  for (unsigned int i = 0; i < 4; ++i)
  {
    model->AddSpring(c, i, 0.5);
  }
  const auto normals = model->ComputeVertexNormals();
  for (unsigned int i = 0; i < 4; ++i)
  {
    model->GetMasses()[i].normal = normals[i];
  }
  model->SetTorsionFrame(ModelType::TorsionFrame::Mass);
  model->SetGenerationParameter("generator", "smsmFuzzSeeds");
  model->Anchor();
  model->Validate();
  return model;
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc != 2)
  {
    std::cerr << "Usage: " << argv[0] << " OUTPUT_DIRECTORY" << std::endl;
    return 2;
  }
  const std::string dir = argv[1];
  try
  {
    auto model = MakeModel();
    itk::WriteStableMassSpringModel(model, dir + "/model-binary-zlib.vtp");
    itk::WriteStableMassSpringModel(itk::StableMassSpringModel::New(), dir + "/model-empty.vtp");
    // Format version 3: the same model with a small placement image.
    itk::StableMassSpringModel::PlacementImage placement;
    placement.size = { { 4, 3, 2 } };
    placement.spacing.Fill(2.0);
    for (std::size_t i = 0; i < placement.GetNumberOfVoxels(); ++i)
    {
      placement.intensities.push_back(static_cast<float>(10 * i));
      placement.mask.push_back(i % 2 == 0 ? 1 : 0);
    }
    auto placed = MakeModel();
    placed->SetPlacementImage(placement);
    itk::WriteStableMassSpringModel(placed, dir + "/model-placement-image.vtp");
    if (!itk::ReadStableMassSpringModel(dir + "/model-placement-image.vtp")->HasPlacementImage())
    {
      std::cerr << "model-placement-image.vtp does not read back with its placement image" << std::endl;
      return 1;
    }
    // Contour profiles on the surface masses, and a placement image of 32 x 32 x 16 voxels that compresses well,
    // so the fuzzer mutates the profile arrays, the placement geometry and highly compressed blocks.
    auto                                        profiled = MakeModel();
    itk::StableMassSpringModel::ProfileSettings settings;
    settings.step = 1.0;
    settings.sigma = 1.0;
    settings.halfLength = 3;
    settings.levels = 2;
    settings.intensityScale = 50.0;
    profiled->SetProfileSettings(settings);
    for (unsigned int i = 0; i < 4; ++i)
    {
      auto & profile = profiled->GetMasses()[i].profile;
      for (unsigned int k = 0; k < settings.Width() * settings.levels; ++k)
      {
        profile.push_back(static_cast<float>(k % 7) - 3.0f * i);
      }
    }
    itk::StableMassSpringModel::PlacementImage flat;
    flat.size = { { 32, 32, 16 } };
    flat.spacing.Fill(1.0);
    flat.intensities.assign(flat.GetNumberOfVoxels(), 7.0f);
    flat.mask.assign(flat.GetNumberOfVoxels(), 0);
    flat.mask[flat.GetNumberOfVoxels() / 2] = 1;
    profiled->SetPlacementImage(flat);
    itk::WriteStableMassSpringModel(profiled, dir + "/model-profiles-placement.vtp");
    const auto profiledBack = itk::ReadStableMassSpringModel(dir + "/model-profiles-placement.vtp");
    if (!profiledBack->HasPlacementImage() || profiledBack->GetMasses()[0].profile.size() != settings.Width() * 2)
    {
      std::cerr << "model-profiles-placement.vtp does not read back with its profiles and placement image" << std::endl;
      return 1;
    }
    auto back = itk::ReadStableMassSpringModel(dir + "/model-binary-zlib.vtp");
    if (back->GetNumberOfMasses() != model->GetNumberOfMasses() ||
        back->GetNumberOfSprings() != model->GetNumberOfSprings() ||
        back->GetNumberOfFaces() != model->GetNumberOfFaces() ||
        back->GetNumberOfGroups() != model->GetNumberOfGroups())
    {
      std::cerr << "model-binary-zlib.vtp does not read back to the model written" << std::endl;
      return 1;
    }
    if (itk::ReadStableMassSpringModel(dir + "/model-empty.vtp")->GetNumberOfMasses() != 0)
    {
      std::cerr << "model-empty.vtp does not read back empty" << std::endl;
      return 1;
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << e.GetDescription() << std::endl;
    return 1;
  }
  return 0;
}
