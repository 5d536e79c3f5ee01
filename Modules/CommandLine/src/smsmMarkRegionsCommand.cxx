/*=========================================================================
 *
 *  StableMassSpringModels: smsm mark-regions
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmOptions.h"
#include "smsmOutputs.h"

#include "itkRegionMarkingFilter.h"
#include "itkSMSMImageIO.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

namespace
{
struct MarkRegionsOptions
{
  std::string segmentation;
  std::string seriesUID;
  std::string output;
  std::string inner{ "none" };
  double      minimumComponentVolume{ 10.0 };
  double      label{ 0.0 };
  bool        fullyConnected{ false };
};

void
RunMarkRegions(const MarkRegionsOptions & options, const smsm::GlobalOptions & global)
{
  using InputImageType = itk::Image<float, 3>;
  using FilterType = itk::RegionMarkingFilter<InputImageType>;
  const auto              start = std::chrono::steady_clock::now();
  smsm::OutputTransaction outputs("mark-regions");
  outputs.AddInput(options.segmentation, "SEGMENTATION");
  const std::string outputFile = outputs.AddOutput(options.output, smsm::FileKind::Image, "--output");

  InputImageType::Pointer input =
    itk::SMSMReadImage<InputImageType>(options.segmentation, options.seriesUID, global.allowIrregularSlices);
  smsm::Verbose(global) << "read " << options.segmentation << ": size " << input->GetLargestPossibleRegion().GetSize()
                        << ", spacing " << input->GetSpacing() << " mm\n";

  auto filter = FilterType::New();
  filter->SetInput(input);
  filter->SetInputObjectLabel(options.label);
  filter->SetInnerRegionMethod(itk::InnerRegionFromString(options.inner));
  filter->SetMinimumComponentVolume(options.minimumComponentVolume);
  filter->SetFullyConnected(options.fullyConnected);
  filter->Update();
  outputs.Write([&]() { itk::SMSMWriteImage(filter->GetOutput(), outputFile); });
  outputs.Commit();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const bool     withInner = filter->GetInnerRegionMethod() != FilterType::InnerRegionEnum::None;
  std::ostream & out = smsm::Out(global, global.json);
  if (global.json)
  {
    const auto region = [&](const char *       name,
                            int                label,
                            itk::SizeValueType voxels,
                            double             volume,
                            itk::SizeValueType components,
                            itk::SizeValueType removed,
                            itk::SizeValueType removedVoxels) {
      out << "{\"name\": \"" << name << "\", \"label\": " << label << ", \"voxels\": " << voxels
          << ", \"volume_mm3\": " << smsm::JsonNumber(volume) << ", \"components\": " << components
          << ", \"removed_components\": " << removed << ", \"removed_voxels\": " << removedVoxels << "}";
    };
    out << "{\n  \"input\": " << smsm::JsonString(options.segmentation)
        << ",\n  \"output\": " << smsm::JsonString(options.output)
        << ",\n  \"inner_method\": " << smsm::JsonString(itk::ToString(filter->GetInnerRegionMethod()))
        << ",\n  \"minimum_component_volume_mm3\": " << smsm::JsonNumber(options.minimumComponentVolume)
        << ",\n  \"fully_connected\": " << (options.fullyConnected ? "true" : "false")
        << ",\n  \"voxel_volume_mm3\": " << smsm::JsonNumber(filter->GetVoxelVolume())
        << ",\n  \"hull_planes\": " << filter->GetNumberOfHullPlanes() << ",\n  \"regions\": [\n    ";
    region("object",
           FilterType::ObjectLabel,
           filter->GetNumberOfObjectVoxels(),
           filter->GetObjectVolume(),
           filter->GetNumberOfObjectComponents(),
           filter->GetNumberOfRemovedObjectComponents(),
           filter->GetNumberOfRemovedObjectVoxels());
    if (withInner)
    {
      out << ",\n    ";
      region("inner",
             FilterType::InnerLabel,
             filter->GetNumberOfInnerVoxels(),
             filter->GetInnerVolume(),
             filter->GetNumberOfInnerComponents(),
             filter->GetNumberOfRemovedInnerComponents(),
             filter->GetNumberOfRemovedInnerVoxels());
    }
    out << "\n  ],\n  \"seconds\": " << seconds << "\n}\n";
    return;
  }
  out << options.segmentation << " -> " << options.output << " (inner region: " << filter->GetInnerRegionMethod()
      << ", minimum component " << options.minimumComponentVolume << " mm^3, " << (options.fullyConnected ? "26" : "6")
      << "-connected components)\n";
  out << std::fixed << std::setprecision(1);
  out << "  label 1 object: " << filter->GetNumberOfObjectVoxels() << " voxels, " << filter->GetObjectVolume()
      << " mm^3 in " << filter->GetNumberOfObjectComponents() << " component(s); removed "
      << filter->GetNumberOfRemovedObjectComponents() << " component(s) (" << filter->GetNumberOfRemovedObjectVoxels()
      << " voxels)\n";
  if (withInner)
  {
    out << "  label 2 inner:  " << filter->GetNumberOfInnerVoxels() << " voxels, " << filter->GetInnerVolume()
        << " mm^3 in " << filter->GetNumberOfInnerComponents() << " component(s); removed "
        << filter->GetNumberOfRemovedInnerComponents() << " component(s) (" << filter->GetNumberOfRemovedInnerVoxels()
        << " voxels)\n";
    if (filter->GetNumberOfInnerVoxels() == 0)
    {
      out << "  note: no inner region was found"
          << (filter->GetInnerRegionMethod() == FilterType::InnerRegionEnum::Fill
                ? " (the object encloses no cavity; for a cup open to the outside use --inner hull)\n"
                : "\n");
    }
  }
  smsm::Verbose(global) << "  " << std::setprecision(3) << seconds << " s\n";
}
} // namespace

SMSM_REGISTER_COMMAND(20, [](CLI::App & app, const smsm::GlobalOptions & global) {
  auto       options = std::make_shared<MarkRegionsOptions>();
  CLI::App * sub = app.add_subcommand(
    "mark-regions",
    "Mark the regions of a sample segmentation (paper section 5.1): object (label 1) and optionally the inner "
    "region it encloses (label 2), with small connected components removed");
  sub->add_option("SEGMENTATION", options->segmentation, "Binary or label image (any ITK format, or a DICOM folder)")
    ->required();
  sub->add_option("--series-uid", options->seriesUID, "DICOM series to read from a SEGMENTATION folder with several");
  sub->add_option("-o,--output", options->output, "Output label image (0 background, 1 object, 2 inner)")->required();
  sub
    ->add_option("--inner",
                 options->inner,
                 "Inner region: none; fill (cavities closed off from the outside); hull (inside the object's convex "
                 "hull, e.g. the blood pool of a ventricle open at the valve plane)")
    ->check(CLI::IsMember({ "none", "fill", "hull" }, CLI::ignore_case))
    ->capture_default_str();
  sub
    ->add_option("--min-component",
                 options->minimumComponentVolume,
                 "Connected components smaller than this volume in mm^3 are removed (0 keeps all)")
    ->transform(smsm::InRange(smsm::range::MinimumComponent))
    ->capture_default_str();
  sub->add_option("--label", options->label, "Input value of the object (0: the input must be binary)")
    ->transform(smsm::InRange(smsm::range::Label))
    ->capture_default_str();
  sub->add_flag("--fully-connected", options->fullyConnected, "26-connected components (default: face-connected)");
  sub->callback([options, &global]() { RunMarkRegions(*options, global); });
});
