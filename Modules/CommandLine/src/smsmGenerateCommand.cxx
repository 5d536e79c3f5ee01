/*=========================================================================
 *
 *  StableMassSpringModels: smsm generate
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmMultiStructure.h"
#include "smsmOptions.h"
#include "smsmOutputs.h"

#include "itkSMSMImageIO.h"
#include "itkStableMassSpringModelFileWriter.h"
#include "itkStableMassSpringModelGenerator.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>

namespace
{
struct GenerateOptions
{
  std::string               segmentation;
  std::string               output;
  std::string               image;
  std::string               regions;
  std::string               seriesUID;
  std::string               preset;
  std::string               inner{ "none" };
  std::string               frame{ "model" };
  double                    label{ 0.0 };
  double                    sensorSpacing{ 0.0 };
  double                    innerSpacing{ 0.0 };
  double                    intensity{ 0.0 };
  double                    innerIntensity{ 0.0 };
  double                    tolerance{ 0.0 };
  double                    pruneFactor{ 1.8 };
  double                    minComponent{ 10.0 };
  std::size_t               surfaceFaces{ 0 };
  double                    surfaceEdge{ 0.0 };
  int                       polarity{ 0 };
  bool                      noSurface{ false };
  bool                      noAppearance{ false };
  bool                      noPlacementImage{ false };
  CLI::Option *             innerOption{ nullptr };
  CLI::Option *             spacingOption{ nullptr };
  CLI::Option *             innerSpacingOption{ nullptr };
  CLI::Option *             intensityOption{ nullptr };
  CLI::Option *             innerIntensityOption{ nullptr };
  CLI::Option *             pruneOption{ nullptr };
  CLI::Option *             facesOption{ nullptr };
  CLI::Option *             edgeOption{ nullptr };
  CLI::Option *             frameOption{ nullptr };
  smsm::StructureSetOptions structures;
};

/** Volume (mm^3) and a surface area estimate (mm^2: the voxel faces between object and background, over 1.5, the
 * staircase excess of a smooth surface) of the object of a segmentation. */
template <typename TImage>
std::pair<double, double>
ObjectSize(const TImage * image, double label)
{
  const auto        size = image->GetLargestPossibleRegion().GetSize();
  const auto &      spacing = image->GetSpacing();
  const auto *      buffer = image->GetBufferPointer();
  const std::size_t nx = size[0];
  const std::size_t ny = size[1];
  const std::size_t nz = size[2];
  const auto        inside = [&](std::size_t i) { return label != 0.0 ? buffer[i] == label : buffer[i] != 0; };
  double            voxels = 0.0;
  double            faces[3] = { 0.0, 0.0, 0.0 };
  for (std::size_t z = 0; z < nz; ++z)
  {
    for (std::size_t y = 0; y < ny; ++y)
    {
      for (std::size_t x = 0; x < nx; ++x)
      {
        const std::size_t i = x + nx * (y + ny * z);
        if (!inside(i))
        {
          continue;
        }
        voxels += 1.0;
        faces[0] += (x == 0 || !inside(i - 1)) + (x + 1 == nx || !inside(i + 1));
        faces[1] += (y == 0 || !inside(i - nx)) + (y + 1 == ny || !inside(i + nx));
        faces[2] += (z == 0 || !inside(i - nx * ny)) + (z + 1 == nz || !inside(i + nx * ny));
      }
    }
  }
  const double area =
    (faces[0] * spacing[1] * spacing[2] + faces[1] * spacing[0] * spacing[2] + faces[2] * spacing[0] * spacing[1]) /
    1.5;
  return { voxels * spacing[0] * spacing[1] * spacing[2], area };
}

/** Refuses, before the work, a model beyond the limits of Documentation/Limits.md. */
template <typename TImage>
void
CheckModelSize(const GenerateOptions & o, const TImage * segmentation)
{
  if (o.spacingOption->count() == 0 && o.edgeOption->count() == 0 && o.innerSpacingOption->count() == 0)
  {
    return; // the defaults follow the object and stay within the limits
  }
  const auto   object = ObjectSize(segmentation, o.label);
  const double volume = object.first;
  const double area = object.second;
  if (o.spacingOption->count() > 0 || o.innerSpacingOption->count() > 0)
  {
    const double spacing = o.spacingOption->count() > 0 ? o.sensorSpacing : o.innerSpacing;
    const double masses = volume / (spacing * spacing * spacing);
    if (masses > smsm::limits::MaximumMasses)
    {
      throw smsm::CommandError("A sensor spacing of " + smsm::ShortNumber(spacing) + " mm would give about " +
                               smsm::ShortNumber(masses) + " sensors for this object (" + smsm::ShortNumber(volume) +
                               " mm^3); the limit is " + smsm::ShortNumber(smsm::limits::MaximumMasses) +
                               " sensors: give --sensor-spacing (and --inner-spacing) of at least " +
                               smsm::ShortNumber(std::cbrt(volume / smsm::limits::MaximumMasses)) + " mm");
    }
  }
  if (o.edgeOption->count() > 0 && !o.noSurface)
  {
    const double triangle = std::sqrt(3.0) / 4.0 * o.surfaceEdge * o.surfaceEdge;
    const double faces = area / triangle;
    if (faces > smsm::limits::MaximumSurfaceFaces)
    {
      throw smsm::CommandError(
        "A surface edge of " + smsm::ShortNumber(o.surfaceEdge) + " mm would give about " + smsm::ShortNumber(faces) +
        " faces for this object (" + smsm::ShortNumber(area) + " mm^2 of surface); the limit is " +
        smsm::ShortNumber(smsm::limits::MaximumSurfaceFaces) + " faces: give --surface-edge of at least " +
        smsm::ShortNumber(std::sqrt(area / (smsm::limits::MaximumSurfaceFaces * std::sqrt(3.0) / 4.0))) + " mm");
    }
  }
}

void
RunGenerate(const GenerateOptions & o, const smsm::GlobalOptions & global)
{
  // Caught from here on, so that an interrupt while the inputs are read ends the command the same way.
  const smsm::InterruptGuard interruptGuard;
  using SegmentationType = itk::Image<float, 3>;
  using GeneratorType = itk::StableMassSpringModelGenerator<SegmentationType, itk::Image<float, 3>>;
  // The outputs are checked before any work (none may overwrite an input) and written as one transaction.
  smsm::OutputTransaction outputs("generate");
  outputs.AddInput(o.segmentation, "SEGMENTATION");
  outputs.AddInput(o.image, "--image");
  const std::string modelFile = outputs.AddOutput(o.output, smsm::FileKind::Model, "--output");
  const std::string regionsFile = outputs.AddOutput(o.regions, smsm::FileKind::Image, "--regions");
  const auto        start = std::chrono::steady_clock::now();
  auto segmentation = itk::SMSMReadImage<SegmentationType>(o.segmentation, o.seriesUID, global.allowIrregularSlices);
  CheckModelSize(o, segmentation.GetPointer());
  itk::Image<float, 3>::Pointer image;
  if (!o.image.empty())
  {
    image = itk::SMSMReadImage<itk::Image<float, 3>>(o.image, o.seriesUID, global.allowIrregularSlices);
  }
  const double readSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  auto generator = GeneratorType::New();
  if (!o.preset.empty())
  {
    generator->ApplyPreset(o.preset);
  }
  generator->SetSegmentation(segmentation);
  if (image)
  {
    generator->SetIntensityImage(image);
  }
  generator->SetInputObjectLabel(o.label);
  generator->SetMinimumComponentVolume(o.minComponent);
  if (o.innerOption->count() > 0 || o.preset.empty())
  {
    generator->SetInnerRegionMethod(itk::InnerRegionFromString(o.inner));
  }
  if (o.spacingOption->count() > 0)
  {
    generator->SetSensorSpacing(o.sensorSpacing);
  }
  if (o.innerSpacingOption->count() > 0)
  {
    generator->SetInnerSensorSpacing(o.innerSpacing);
  }
  if (o.intensityOption->count() > 0)
  {
    generator->SetObjectIntensity(o.intensity);
  }
  if (o.innerIntensityOption->count() > 0)
  {
    generator->SetInnerIntensity(o.innerIntensity);
  }
  generator->SetIntensityTolerance(o.tolerance);
  if (o.pruneOption->count() > 0)
  {
    generator->SetPruneFactor(o.pruneFactor);
  }
  if (o.facesOption->count() > 0)
  {
    generator->SetSurfaceTargetNumberOfFaces(o.surfaceFaces);
  }
  if (o.edgeOption->count() > 0)
  {
    generator->SetSurfaceEdgeLength(o.surfaceEdge);
    generator->SetSurfaceTargetNumberOfFaces(0);
  }
  if (o.frameOption->count() > 0)
  {
    generator->SetTorsionFrame(itk::TorsionFrameFromString(o.frame));
  }
  generator->SetSurfacePolarity(o.polarity);
  if (o.noSurface)
  {
    generator->GenerateSurfaceOff();
  }
  if (o.noAppearance)
  {
    generator->LearnAppearanceOff();
  }
  if (o.noPlacementImage)
  {
    generator->StorePlacementImageOff();
  }
  // Generation, then the files. A failed or interrupted generation writes nothing; each file appears only when
  // complete (temporary name, then rename); when the second file fails or an interrupt comes while writing,
  // the files already written by this run are removed, so a failed command leaves no output.
  // Ctrl-C (SIGINT) or SIGTERM (caught from the start, reading included): the generation stops at its next
  // progress check with itk::ProcessAborted.
  GeneratorType * generatorPointer = generator.GetPointer();
  generator->AddObserver(itk::ProgressEvent(), [generatorPointer](const itk::EventObject &) {
    if (smsm::Interrupted())
    {
      generatorPointer->AbortGenerateDataOn();
    }
  });
  if (o.structures.Requested())
  {
    smsm::GenerateStructureSet(
      generator, o.structures, { o.segmentation, o.output, modelFile, regionsFile, readSeconds }, outputs, global);
    return;
  }
  try
  {
    generator->Update();
  }
  catch (const itk::ProcessAborted &)
  {
    if (smsm::Interrupted())
    {
      smsm::ThrowInterrupted("generate");
    }
    throw;
  }
  if (smsm::Interrupted())
  {
    smsm::ThrowInterrupted("generate");
  }
  itk::StableMassSpringModel * model = generator->GetOutput();
  model->SetGenerationParameter("generator.segmentation_file", o.segmentation);
  if (!o.image.empty())
  {
    model->SetGenerationParameter("generator.image_file", o.image);
  }
  outputs.Write([&]() {
    itk::WriteStableMassSpringModel(model, modelFile);
    if (!regionsFile.empty())
    {
      itk::SMSMWriteImage(generator->GetRegions(), regionsFile);
    }
  });
  outputs.Commit();

  const auto stats = model->ComputeStatistics();
  // The generator's total covers its steps; the command's total includes reading the inputs.
  std::vector<std::pair<std::string, double>> stepTimes = generator->GetStepTimes();
  for (auto & step : stepTimes)
  {
    if (step.first == "total")
    {
      step.second += readSeconds;
    }
  }
  std::ostream & out = smsm::Out(global, global.json);
  if (global.json)
  {
    out << "{\"model\": " << smsm::JsonString(o.output) << ", \"sensors\": " << stats.sensors
        << ", \"springs\": " << stats.springs << ", \"faces\": " << stats.faces
        << ", \"mean_degree\": " << smsm::JsonNumber(stats.meanDegree)
        << ", \"sensor_spacing_mm\": " << smsm::JsonNumber(generator->GetEffectiveSensorSpacing())
        << ", \"surface_edge_length_mm\": " << smsm::JsonNumber(generator->GetEffectiveSurfaceEdgeLength())
        << ", \"surface_mean_edge_length_mm\": " << smsm::JsonNumber(generator->GetSurfaceMeanEdgeLength())
        << ", \"estimated_segmentation_seconds\": " << smsm::JsonNumber(generator->GetEstimatedSegmentationSeconds())
        << ", \"estimated_segmentation_mb\": " << smsm::JsonNumber(generator->GetEstimatedSegmentationBytes() / 1e6)
        << ", \"object_thickness_mm\": " << smsm::JsonNumber(generator->GetObjectThickness())
        << ", \"fidelity_dice\": " << smsm::JsonNumber(generator->GetFidelity())
        << ", \"profiles\": " << (model->GetProfileSettings().IsEnabled() ? "true" : "false") << ", \"groups\": [";
    for (std::size_t g = 0; g < stats.perGroup.size(); ++g)
    {
      out << (g ? ", " : "") << "{\"name\": " << smsm::JsonString(stats.perGroup[g].name)
          << ", \"sensors\": " << stats.perGroup[g].sensors << ", \"springs\": " << stats.perGroup[g].springs
          << ", \"faces\": " << stats.perGroup[g].faces << "}";
    }
    out << "], \"seconds\": {\"read\": " << smsm::JsonNumber(readSeconds);
    for (const auto & step : stepTimes)
    {
      out << ", " << smsm::JsonString(step.first) << ": " << smsm::JsonNumber(step.second);
    }
    out << "}}" << std::endl;
    return;
  }
  out << "model " << o.output << ": " << stats.sensors << " sensors, " << stats.springs << " springs, " << stats.faces
      << " faces, mean degree " << std::fixed << std::setprecision(2) << stats.meanDegree << "\n";
  for (const auto & g : stats.perGroup)
  {
    out << "  " << std::left << std::setw(22) << g.name << std::right << " " << std::setw(5) << g.sensors << " sensors "
        << std::setw(5) << g.springs << " springs " << std::setw(5) << g.links << " links " << std::setw(5) << g.faces
        << " faces\n";
  }
  out << "detail: sensor spacing " << std::setprecision(2) << generator->GetEffectiveSensorSpacing()
      << " mm, surface edge " << generator->GetEffectiveSurfaceEdgeLength() << " mm (mean "
      << generator->GetSurfaceMeanEdgeLength() << " mm; object thickness " << generator->GetObjectThickness()
      << " mm); fidelity of the rest surface " << std::setprecision(3) << generator->GetFidelity()
      << " (Dice against the sample"
      << (generator->GetFidelity() < 0.95 ? "; below 0.95: give a shorter --surface-edge" : "") << ")\n";
  out << "estimated segmentation: up to " << std::setprecision(0) << generator->GetEstimatedSegmentationSeconds()
      << " s, " << generator->GetEstimatedSegmentationBytes() / 1e6 << " MB\n";
  out << "sensor appearance: "
      << (model->GetProfileSettings().IsEnabled() ? "learned from the sample image (contour profiles, local targets)"
                                                  : "none (no sample image, or --no-appearance)")
      << "\n";
  out << "time per step (s): read " << std::setprecision(3) << readSeconds;
  for (const auto & step : stepTimes)
  {
    out << ", " << step.first << " " << step.second;
  }
  out << std::endl;
}
} // namespace

SMSM_REGISTER_COMMAND(30, [](CLI::App & app, const smsm::GlobalOptions & global) {
  auto       o = std::make_shared<GenerateOptions>();
  CLI::App * sub = app.add_subcommand(
    "generate", "Generate a Stable Mass-Spring Model from one sample segmentation (and optionally its image)");
  sub->add_option("SEGMENTATION", o->segmentation, "Sample segmentation: binary or label image, or a DICOM folder")
    ->required();
  sub->add_option("-o,--output", o->output, "Output model file (.vtp)")->required();
  sub->add_option("--image", o->image, "Sample intensity image on the same grid (target intensities, polarity)");
  CLI::Option * labelOption =
    sub->add_option("--label", o->label, "Label value of the object in a label image (default: binary input)")
      ->transform(smsm::InRange(smsm::range::Label));
  smsm::AddStructureSetOptions(sub, o->structures, labelOption);
  sub->add_option("--preset", o->preset, "Parameters of a named case; explicit options override them")
    ->check(CLI::IsMember({ "ventricle", "lv", "cartilage" }));
  o->innerOption = sub->add_option("--inner", o->inner, "Inner region: none, fill (holes) or hull (convex hull)")
                     ->check(CLI::IsMember({ "none", "fill", "hull" }));
  o->spacingOption =
    sub->add_option("--sensor-spacing", o->sensorSpacing, "Abstraction level: centroid neighbourhood radius (mm)")
      ->transform(smsm::InRange(smsm::range::SensorSpacing));
  o->spacingOption->description("Abstraction level: centroid neighbourhood radius (mm; default: from the object's "
                                "thickness and the voxel size)");
  o->innerSpacingOption =
    sub->add_option("--inner-spacing", o->innerSpacing, "Neighbourhood radius of the inner group (mm)")
      ->transform(smsm::InRange(smsm::range::SensorSpacing));
  o->intensityOption = sub->add_option("--intensity", o->intensity, "Given target intensity of the object sensors")
                         ->transform(smsm::InRange(smsm::range::Intensity));
  o->innerIntensityOption =
    sub->add_option("--inner-intensity", o->innerIntensity, "Given target intensity of the inner sensors")
      ->transform(smsm::InRange(smsm::range::Intensity));
  sub->add_option("--tolerance", o->tolerance, "Intensity sensor tolerance (0: from the image)")
    ->transform(smsm::InRange(smsm::range::Tolerance));
  o->pruneOption =
    sub->add_option("--prune-factor", o->pruneFactor, "Prune Delaunay edges longer than this times the local spacing")
      ->transform(smsm::InRange(smsm::range::PruneFactor));
  sub->add_option("--min-component", o->minComponent, "Remove region components smaller than this (mm^3)")
    ->transform(smsm::InRange(smsm::range::MinimumComponent));
  o->facesOption = sub->add_option("--surface-faces", o->surfaceFaces, "Target face count of the surface")
                     ->transform(smsm::InRange(smsm::range::SurfaceFaces));
  o->edgeOption = sub->add_option("--surface-edge", o->surfaceEdge, "Target edge length of the surface (mm)")
                    ->transform(smsm::InRange(smsm::range::SurfaceEdge))
                    ->excludes(o->facesOption);
  sub->add_option("--polarity", o->polarity, "Contour polarity: 1 object brighter, -1 darker, 0 from the image")
    ->transform(smsm::InRange(smsm::range::Polarity));
  sub->add_flag("--no-surface", o->noSurface, "Volumetric submodels only")
    ->excludes(o->facesOption)
    ->excludes(o->edgeOption);
  sub->add_flag("--no-appearance",
                o->noAppearance,
                "Do not learn per-sensor appearance from the image (one target per group, one contour polarity)");
  o->frameOption = sub->add_option("--frame", o->frame, "Torsion reference frame stored in the model")
                     ->check(CLI::IsMember({ "world", "model", "mass" }));
  sub->add_option("--regions", o->regions, "Also write the marked region label image");
  sub->add_option("--series-uid", o->seriesUID, "DICOM series to read from a folder with several");
  sub->add_flag("--no-placement-image",
                o->noPlacementImage,
                "Leave out the compact sample copy that lets the model place itself in new images (segment "
                "--placement auto)");
  sub->callback([o, &global]() { RunGenerate(*o, global); });
});
