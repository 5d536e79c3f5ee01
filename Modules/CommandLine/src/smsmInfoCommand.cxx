/*=========================================================================
 *
 *  StableMassSpringModels: smsm info
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmMultiStructure.h"
#include "smsmOptions.h"

#include "itkStableMassSpringModelFileReader.h"

#include <cstdlib>
#include <iomanip>
#include <iostream>

namespace
{
struct InfoOptions
{
  std::string model;
};

void
PrintInfo(const InfoOptions & options, const smsm::GlobalOptions & global)
{
  using ModelType = itk::StableMassSpringModel;
  ModelType::Pointer            model = itk::ReadStableMassSpringModel(options.model);
  const ModelType::Statistics   stats = model->ComputeStatistics();
  const ModelType::SurfaceCheck surface = model->CheckSurface();
  const auto                    yesNo = [](bool b) { return b ? "yes" : "no"; };
  std::ostream &                out = smsm::Out(global, global.json);
  // The rest surface's fidelity to its sample, when the generator measured it (models of format version 2).
  const auto   fidelityEntry = model->GetGenerationParameters().find("generator.fidelity_dice");
  const bool   hasFidelity = fidelityEntry != model->GetGenerationParameters().end();
  const double fidelity = hasFidelity ? std::strtod(fidelityEntry->second.c_str(), nullptr) : 0.0;
  const auto & profiles = model->GetProfileSettings();
  std::size_t  profiled = 0;
  for (const auto & mass : model->GetMasses())
  {
    profiled += mass.profile.empty() ? 0 : 1;
  }
  const ModelType::PlacementImage & placement = model->GetPlacementImage();
  // Stored as 16-bit intensities and an 8-bit mask (before the file's compression).
  const std::size_t placementBytes = 3 * placement.GetNumberOfVoxels();
  if (global.json)
  {
    out << "{\n  \"file\": " << smsm::JsonString(options.model) << ",\n";
    out << "  \"sensors\": " << stats.sensors << ",\n  \"springs\": " << stats.springs
        << ",\n  \"faces\": " << stats.faces << ",\n  \"groups\": " << stats.groups
        << ",\n  \"mean_degree\": " << smsm::JsonNumber(stats.meanDegree)
        << ",\n  \"inter_group_springs\": " << stats.interGroupSprings << ",\n";
    out << "  \"torsion_frame\": " << smsm::JsonString(itk::ToString(model->GetTorsionFrame())) << ",\n";
    out << "  \"fidelity_dice\": ";
    out << (hasFidelity ? smsm::JsonNumber(fidelity) : std::string("null"));
    out << ",\n  \"contour_profiles\": " << profiled << ",\n";
    out << "  \"placement_image\": ";
    if (placement.IsEmpty())
    {
      out << "null,\n";
    }
    else
    {
      out << "{\"size\": [" << placement.size[0] << ", " << placement.size[1] << ", " << placement.size[2]
          << "], \"spacing_mm\": " << smsm::JsonNumber(placement.spacing[0]) << ", \"source\": \""
          << (placement.fromMask ? "smoothed sample mask" : "sample image") << "\", \"bytes\": " << placementBytes
          << "},\n";
    }
    out << "  \"surface\": {\"closed\": " << (surface.closed ? "true" : "false")
        << ", \"manifold\": " << (surface.manifold ? "true" : "false")
        << ", \"consistently_oriented\": " << (surface.consistentlyOriented ? "true" : "false")
        << ", \"components\": " << surface.components << ", \"euler_characteristic\": " << surface.eulerCharacteristic
        << ", \"enclosed_volume_mm3\": " << smsm::JsonNumber(surface.enclosedVolume) << "},\n";
    smsm::PrintStructures(*model, out, true);
    out << "  \"per_group\": [";
    for (std::size_t g = 0; g < stats.perGroup.size(); ++g)
    {
      const auto &                  gs = stats.perGroup[g];
      const ModelType::SurfaceCheck gsurface = model->CheckSurface(static_cast<ModelType::GroupIndexType>(g));
      std::ostringstream            kind;
      kind << gs.kind;
      out << (g ? ",\n    " : "\n    ") << "{\"name\": " << smsm::JsonString(gs.name)
          << ", \"kind\": " << smsm::JsonString(kind.str()) << ", \"label\": " << model->GetGroup(g).sourceLabel
          << ", \"sensors\": " << gs.sensors << ", \"springs\": " << gs.springs << ", \"links\": " << gs.links
          << ", \"faces\": " << gs.faces << ", \"mean_degree\": " << smsm::JsonNumber(gs.meanDegree);
      if (gs.faces > 0)
      {
        out << ", \"closed\": " << (gsurface.closed ? "true" : "false")
            << ", \"manifold\": " << (gsurface.manifold ? "true" : "false");
      }
      out << "}";
    }
    out << "\n  ],\n  \"generation_parameters\": {";
    bool first = true;
    for (const auto & entry : model->GetGenerationParameters())
    {
      out << (first ? "\n    " : ",\n    ") << smsm::JsonString(entry.first) << ": " << smsm::JsonString(entry.second);
      first = false;
    }
    out << "\n  }\n}\n";
    return;
  }
  out << smsm::Printable(options.model, 400) << "\n";
  out << "  sensors " << stats.sensors << ", springs " << stats.springs << ", faces " << stats.faces << ", groups "
      << stats.groups << ", mean degree " << std::fixed << std::setprecision(2) << stats.meanDegree
      << ", links between groups " << stats.interGroupSprings << "\n";
  out << "  torsion frame: " << itk::ToString(model->GetTorsionFrame()) << "\n";
  smsm::PrintStructures(*model, out, false);
  for (std::size_t g = 0; g < stats.perGroup.size(); ++g)
  {
    const auto & gs = stats.perGroup[g];
    out << "  group " << g << " '" << smsm::Printable(gs.name, 200) << "' (" << gs.kind << ", label "
        << model->GetGroup(g).sourceLabel << "): sensors " << gs.sensors << ", springs " << gs.springs << ", links "
        << gs.links << ", faces " << gs.faces << ", mean degree " << gs.meanDegree;
    if (gs.faces > 0)
    {
      const ModelType::SurfaceCheck gsurface = model->CheckSurface(static_cast<ModelType::GroupIndexType>(g));
      out << ", surface closed " << yesNo(gsurface.closed) << ", manifold " << yesNo(gsurface.manifold)
          << ", components " << gsurface.components << ", Euler characteristic " << gsurface.eulerCharacteristic;
    }
    out << "\n";
  }
  if (stats.faces > 0)
  {
    out << "  surface: closed " << yesNo(surface.closed) << ", manifold " << yesNo(surface.manifold)
        << ", consistently oriented " << yesNo(surface.consistentlyOriented) << ", enclosed volume "
        << surface.enclosedVolume << " mm^3\n";
  }
  if (hasFidelity)
  {
    out << "  fidelity of the rest surface: " << fidelity << " (Dice against the sample"
        << (fidelity < 0.95 ? "; below 0.95: the model cannot segment better than that, regenerate it with a "
                              "shorter --surface-edge"
                            : "")
        << ")\n";
  }
  const auto & generation = model->GetGenerationParameters();
  const auto   meanEdge = generation.find("generator.surface_mean_edge_length_mm");
  const auto   seconds = generation.find("generator.estimated_segmentation_seconds");
  const auto   megabytes = generation.find("generator.estimated_segmentation_mb");
  if (meanEdge != generation.end() && seconds != generation.end() && megabytes != generation.end())
  {
    out << "  surface edge: mean " << std::strtod(meanEdge->second.c_str(), nullptr)
        << " mm; estimated segmentation: up to " << std::strtod(seconds->second.c_str(), nullptr) << " s, "
        << std::strtod(megabytes->second.c_str(), nullptr) << " MB\n";
  }
  if (profiles.IsEnabled())
  {
    out << "  appearance: " << profiled << " contour sensors with learned profiles (" << profiles.levels
        << " levels, step " << profiles.step << " mm, sigma " << profiles.sigma << " mm)\n";
  }
  else
  {
    out << "  appearance: no learned profiles (contour sensors use their polarity)\n";
  }
  if (placement.IsEmpty())
  {
    out << "  placement image: none (no automatic placement; segment starts at the rest position)\n";
  }
  else
  {
    out << "  placement image: " << placement.size[0] << " x " << placement.size[1] << " x " << placement.size[2]
        << " voxels of " << placement.spacing[0] << " mm ("
        << (placement.fromMask ? "the smoothed sample mask" : "the sample image") << "), " << std::fixed
        << std::setprecision(1) << placementBytes / 1024.0 << " KiB before compression\n"
        << std::defaultfloat;
  }
  for (const auto & entry : model->GetGenerationParameters())
  {
    smsm::Verbose(global) << "  parameter " << smsm::Printable(entry.first, 200) << " = "
                          << smsm::Printable(entry.second, 400) << "\n";
  }
}
} // namespace

SMSM_REGISTER_COMMAND(90, [](CLI::App & app, const smsm::GlobalOptions & global) {
  auto       options = std::make_shared<InfoOptions>();
  CLI::App * sub = app.add_subcommand("info",
                                      "Print a model's statistics: sensors, springs, faces per group, mean "
                                      "degree, and whether its surface is closed and manifold");
  sub->add_option("MODEL", options->model, "Model file (.vtp)")->required();
  sub->callback([options, &global]() { PrintInfo(*options, global); });
});
