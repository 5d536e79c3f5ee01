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
#include "smsmSettingOptions.h"

#include "itkSMSMGenerationSettings.h"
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
  std::string segmentation;
  std::string output;
  std::string image;
  std::string regions;
  std::string seriesUID;
  /** The options of itk::SMSMGenerationSettings::Table(). */
  std::unique_ptr<smsm::SettingOptions> settingOptions;
  smsm::StructureSetOptions             structures;
};

using SegmentationType = itk::Image<float, 3>;
using GeneratorType = itk::StableMassSpringModelGenerator<SegmentationType, itk::Image<float, 3>>;

/** The settings given on the command line; contradictions are usage errors. */
itk::SMSMGenerationSettings
CheckSettings(const GenerateOptions & o)
{
  itk::SMSMGenerationSettings settings;
  o.settingOptions->Store(settings);
  try
  {
    settings.Validate();
  }
  catch (const itk::ExceptionObject & e)
  {
    throw CLI::ValidationError(smsm::WithOptionNames(e.GetDescription()));
  }
  return settings;
}

/** An interrupt (Ctrl-C or SIGTERM, caught from the start, reading included) stops the generation at its next
 * progress check. */
void
AbortOnInterrupt(GeneratorType * generator)
{
  generator->AddObserver(itk::ProgressEvent(), [generator](const itk::EventObject &) {
    if (smsm::Interrupted())
    {
      generator->AbortGenerateDataOn();
    }
  });
}

/** Update(); an interrupt ends the command with "interrupted; no output file was written". */
void
RunGenerator(GeneratorType * generator)
{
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
}

/** The model's statistics, what the generator chose and measured, and the time per step: text, or JSON. */
void
PrintSummary(GeneratorType *             generator,
             const GenerateOptions &     o,
             double                      readSeconds,
             const smsm::GlobalOptions & global)
{
  const itk::StableMassSpringModel * model = generator->GetOutput();
  const auto                         stats = model->ComputeStatistics();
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

void
RunGenerate(const GenerateOptions & o, const smsm::GlobalOptions & global)
{
  // Caught from here on, so that an interrupt while the inputs are read ends the command the same way.
  const smsm::InterruptGuard interruptGuard;
  const auto                 settings = CheckSettings(o);
  // The outputs are checked before any work (none may overwrite an input) and written as one transaction.
  smsm::OutputTransaction outputs("generate");
  outputs.AddInput(o.segmentation, "SEGMENTATION");
  outputs.AddInput(o.image, "--image");
  const std::string modelFile = outputs.AddOutput(o.output, smsm::FileKind::Model, "--output");
  const std::string regionsFile = outputs.AddOutput(o.regions, smsm::FileKind::Image, "--regions");
  const auto        start = std::chrono::steady_clock::now();
  auto segmentation = itk::SMSMReadImage<SegmentationType>(o.segmentation, o.seriesUID, global.allowIrregularSlices);
  settings.CheckModelSize(segmentation.GetPointer());
  itk::Image<float, 3>::Pointer image;
  if (!o.image.empty())
  {
    image = itk::SMSMReadImage<itk::Image<float, 3>>(o.image, o.seriesUID, global.allowIrregularSlices);
  }
  const double readSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  auto         generator = GeneratorType::New();
  generator->SetSegmentation(segmentation);
  if (image)
  {
    generator->SetIntensityImage(image);
  }
  settings.ApplyTo(generator.GetPointer());
  AbortOnInterrupt(generator);
  if (o.structures.Requested())
  {
    smsm::GenerateStructureSet(
      generator, o.structures, { o.segmentation, o.output, modelFile, regionsFile, readSeconds }, outputs, global);
    return;
  }
  smsm::Verbose(global) << "generating the model from " << o.segmentation << "\n";
  RunGenerator(generator);
  itk::StableMassSpringModel * model = generator->GetOutput();
  model->SetGenerationParameter("generator.segmentation_file", o.segmentation);
  if (!o.image.empty())
  {
    model->SetGenerationParameter("generator.image_file", o.image);
  }
  // Each file appears only when complete; when one fails or an interrupt comes while writing, none is left.
  outputs.Write([&]() {
    itk::WriteStableMassSpringModel(model, modelFile);
    if (!regionsFile.empty())
    {
      itk::SMSMWriteImage(generator->GetRegions(), regionsFile);
    }
  });
  outputs.Commit();
  PrintSummary(generator, o, readSeconds, global);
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
  o->settingOptions = std::make_unique<smsm::SettingOptions>(sub, itk::SMSMGenerationSettings::Table());
  smsm::AddStructureSetOptions(sub, o->structures, o->settingOptions->Option("label"));
  sub->add_option("--regions", o->regions, "Also write the marked region label image");
  sub->add_option("--series-uid", o->seriesUID, "DICOM series to read from a folder with several");
  sub->callback([o, &global]() { RunGenerate(*o, global); });
});
