/*=========================================================================
 *
 *  StableMassSpringModels: seed corpus for the model-file fuzzer
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Writes a small but complete model (a surface group with faces and contour sensors, a volumetric group
// with an intensity sensor, links between them) as model files in every VTK XML encoding: the library's own
// writer (binary, zlib), ASCII, inline base64 without compression and raw appended data.
// Usage: smsmFuzzSeeds OUTPUT_DIRECTORY
#include "itkSMSMPolyDataConversion.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include <vtkNew.h>
#include <vtkXMLPolyDataWriter.h>

#include <iostream>
#include <string>
#include <vector>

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
    auto polyData = itk::SMSMModelToPolyData(*model);
    // Every encoding VTK 9.1's XML writer produces: ASCII; inline binary (base64); appended raw and base64;
    // without and with zlib; 32- and 64-bit headers.
    struct Variant
    {
      const char * name;
      int          mode; // 0 ASCII, 1 binary, 2 appended
      bool         encodeAppended;
      bool         zlib;
      bool         header64;
    };
    const Variant variants[] = {
      { "model-ascii.vtp", 0, false, false, false },
      { "model-binary.vtp", 1, false, false, false },
      { "model-binary-uint64.vtp", 1, false, false, true },
      { "model-binary-zlib-uint64.vtp", 1, false, true, true },
      { "model-appended-raw.vtp", 2, false, false, false },
      { "model-appended-base64.vtp", 2, true, false, false },
      { "model-appended-raw-zlib.vtp", 2, false, true, false },
      { "model-appended-base64-zlib-uint64.vtp", 2, true, true, true },
    };
    std::vector<std::string> names = { "model-binary-zlib.vtp" };
    for (const Variant & variant : variants)
    {
      vtkNew<vtkXMLPolyDataWriter> writer;
      writer->SetInputData(polyData);
      if (variant.zlib)
      {
        writer->SetCompressorTypeToZLib();
      }
      else
      {
        writer->SetCompressorTypeToNone();
      }
      if (variant.header64)
      {
        writer->SetHeaderTypeToUInt64();
      }
      if (variant.mode == 0)
      {
        writer->SetDataModeToAscii();
      }
      else if (variant.mode == 1)
      {
        writer->SetDataModeToBinary();
      }
      else
      {
        writer->SetDataModeToAppended();
        writer->SetEncodeAppendedData(variant.encodeAppended);
      }
      writer->SetFileName((dir + "/" + variant.name).c_str());
      if (writer->Write() != 1)
      {
        std::cerr << "cannot write " << variant.name << std::endl;
        return 1;
      }
      names.push_back(variant.name);
    }
    // Every seed is a valid model file: each reads back to the same model size.
    for (const std::string & name : names)
    {
      auto back = itk::ReadStableMassSpringModel(dir + "/" + name);
      if (back->GetNumberOfMasses() != model->GetNumberOfMasses() ||
          back->GetNumberOfSprings() != model->GetNumberOfSprings() ||
          back->GetNumberOfFaces() != model->GetNumberOfFaces() ||
          back->GetNumberOfGroups() != model->GetNumberOfGroups())
      {
        std::cerr << name << " does not read back to the model written" << std::endl;
        return 1;
      }
    }
    // An empty model is valid too.
    auto                         empty = itk::StableMassSpringModel::New();
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(itk::SMSMModelToPolyData(*empty));
    writer->SetDataModeToAscii();
    writer->SetFileName((dir + "/model-empty-ascii.vtp").c_str());
    writer->Write();
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << e.GetDescription() << std::endl;
    return 1;
  }
  return 0;
}
