/*=========================================================================
 *
 *  StableMassSpringModels: smsm export
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmOutputs.h"

#include "itkSMSMSurfaceFile.h"
#include "itkStableMassSpringModelFileReader.h"

#include <iostream>
#include <memory>

namespace
{
struct ExportOptions
{
  std::string model;
  std::string output;
  std::string coordinates{ "lps" };
};

void
Export(const ExportOptions & options, const smsm::GlobalOptions & global)
{
  smsm::OutputTransaction outputs("export");
  outputs.AddInput(options.model, "MODEL");
  const std::string surfaceFile = outputs.AddOutput(options.output, smsm::FileKind::Surface, "--output");
  const auto        model = itk::ReadStableMassSpringModel(options.model);
  const auto        coordinates = itk::SMSMCoordinatesFromString(options.coordinates);
  const auto        mesh = itk::SMSMExtractSurface(*model, coordinates);
  outputs.Write([&]() { itk::SMSMWriteSurface(*model, surfaceFile, coordinates); });
  outputs.Commit();
  const char * space = coordinates == itk::SMSMCoordinates::RAS ? "ras" : "lps";
  if (global.json)
  {
    smsm::Out(global, true) << "{\"surface\": " << smsm::JsonString(options.output)
                            << ", \"model\": " << smsm::JsonString(options.model) << ", \"coordinates\": \"" << space
                            << "\", \"points\": " << mesh.points.size() << ", \"triangles\": " << mesh.triangles.size()
                            << "}" << std::endl;
    return;
  }
  smsm::Out(global) << "wrote " << options.output << ": the closed surface, " << mesh.points.size() << " points, "
                    << mesh.triangles.size() << " triangles, "
                    << (coordinates == itk::SMSMCoordinates::RAS ? "RAS" : "LPS") << " mm\n";
}
} // namespace

SMSM_REGISTER_COMMAND(25, [](CLI::App & app, const smsm::GlobalOptions & global) {
  auto       options = std::make_shared<ExportOptions>();
  CLI::App * sub = app.add_subcommand(
    "export",
    "Write a model's closed surface (its triangles alone, no masses or springs) for other tools: STL, OBJ, PLY or "
    "VTK XML PolyData, chosen by the extension");
  sub->add_option("MODEL", options->model, "Model file (.vtp)")->required();
  sub->add_option("-o,--output", options->output, "Surface file: .stl, .obj, .ply or .vtp")->required();
  sub
    ->add_option("--coordinates",
                 options->coordinates,
                 "World coordinates of the file: lps (the default: ITK's and the model file's, and what 3D Slicer "
                 "assumes for a model file) or ras (x and y negated: Slicer's scene, FreeSurfer, nibabel)")
    ->capture_default_str()
    ->check(CLI::IsMember({ "lps", "ras" }, CLI::ignore_case));
  sub->callback([options, &global]() { Export(*options, global); });
});
