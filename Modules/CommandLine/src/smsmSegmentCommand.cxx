/*=========================================================================
 *
 *  StableMassSpringModels: smsm segment
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmMultiStructure.h"
#include "smsmOptions.h"
#include "smsmOutputs.h"
#include "smsmReport.h"
#include "smsmSettingOptions.h"

#include "itkIdentityTransform.h"
#include "itkSMSMImageIO.h"
#include "itkSMSMLandmarkFile.h"
#include "itkSMSMRegistrationFilter.h"
#include "itkSMSMSegmentationSettings.h"
#include "itkSMSMSurfaceFile.h"
#include "itkSMSMTransformFile.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include <chrono>
#include <cstdio>
#include <memory>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <unistd.h>

namespace
{
using ImageType = itk::Image<float, 3>;
using SegmentationType = itk::Image<unsigned char, 3>;
using FilterType = itk::SMSMRegistrationFilter<ImageType, SegmentationType>;

struct SegmentOptions
{
  std::string              model;
  std::string              image;
  std::string              seriesUID;
  std::string              output;
  std::string              outputModel;
  std::string              report;
  std::string              outputSurface;
  std::string              surfaceCoordinates{ "lps" };
  std::string              initialTransform;
  std::string              outputTransform;
  std::vector<std::string> landmarks;
  /** The options of itk::SMSMSegmentationSettings::Table(). */
  std::unique_ptr<smsm::SettingOptions> settingOptions;
};

/** The settings given on the command line; contradictions are usage errors. */
itk::SMSMSegmentationSettings
CheckSettings(const SegmentOptions & options)
{
  itk::SMSMSegmentationSettings settings;
  options.settingOptions->Store(settings);
  try
  {
    settings.CheckPlacementSettings(!options.initialTransform.empty() || !options.landmarks.empty());
  }
  catch (const itk::ExceptionObject & e)
  {
    throw CLI::ValidationError(smsm::WithOptionNames(e.GetDescription()));
  }
  if (!options.outputTransform.empty() && !options.landmarks.empty())
  {
    throw CLI::ValidationError("--output-transform",
                               "--output-transform writes the automatic placement's (or the initial) transform, "
                               "not a landmark placement");
  }
  return settings;
}

/** The placement: the settings' policy for this model; the note goes to standard error. */
std::string
ChoosePlacement(const itk::SMSMSegmentationSettings & settings,
                const SegmentOptions &                options,
                const itk::StableMassSpringModel &    model,
                const smsm::GlobalOptions &           global)
{
  const bool given = !options.initialTransform.empty() || !options.landmarks.empty();
  try
  {
    const auto placement = settings.ResolvePlacement(given, model.HasPlacementImage());
    if (!placement.note.empty() && !global.quiet)
    {
      std::cerr << "smsm: note: " << smsm::WithOptionNames(placement.note) << std::endl;
    }
    return placement.placement;
  }
  catch (const itk::ExceptionObject & e)
  {
    throw smsm::CommandError(smsm::WithOptionNames(e.GetDescription()) + " (model '" +
                             smsm::Printable(options.model, 200) + "')");
  }
}

/** The initial transform and the landmarks, read and checked, on the filter. */
void
SetGivenPlacement(FilterType * filter, const SegmentOptions & options, const itk::StableMassSpringModel & model)
{
  if (!options.initialTransform.empty())
  {
    const auto transform = itk::SMSMReadTransformFile(options.initialTransform);
    itk::SMSMSegmentationSettings::CheckInitialTransform(transform,
                                                         model,
                                                         filter->GetImage(),
                                                         "Initial transform '" +
                                                           smsm::Printable(options.initialTransform, 200) + "'");
    filter->SetInitialTransform(transform);
  }
  if (!options.landmarks.empty())
  {
    const auto modelPoints = itk::ReadSMSMLandmarks(options.landmarks[0]);
    const auto imagePoints = itk::ReadSMSMLandmarks(options.landmarks[1]);
    itk::SMSMSegmentationSettings::CheckLandmarks(modelPoints,
                                                  imagePoints,
                                                  "Landmark file '" + smsm::Printable(options.landmarks[0], 200) + "'",
                                                  "Landmark file '" + smsm::Printable(options.landmarks[1], 200) + "'");
    filter->SetLandmarks(modelPoints, imagePoints);
  }
}

/** Progress on standard error: a bar on a terminal, a line every 10 s otherwise, details with --verbose; and the
 * interrupt (Ctrl-C, SIGTERM, caught from the start, reading included) that stops the adaptation at its next
 * iteration with itk::ProcessAborted. */
void
ObserveFilter(FilterType * filter, bool progress, const smsm::GlobalOptions & global)
{
  FilterType * raw = filter;
  if (progress)
  {
    filter->AddObserver(itk::IterationEvent(), [raw](const itk::EventObject &) {
      if (raw->GetCurrentIteration() % 5 != 1)
      {
        return;
      }
      const unsigned int cap = std::max(1u, raw->GetMaximumNumberOfIterations());
      const int          filled = static_cast<int>(30.0 * raw->GetCurrentIteration() / cap);
      std::cerr << "\rsegment [" << std::string(filled, '#') << std::string(30 - std::min(30, filled), ' ')
                << "] iteration " << raw->GetCurrentIteration() << ", max displacement " << std::setprecision(3)
                << raw->GetLastMaximumDisplacement() << " mm   " << std::flush;
    });
  }
  if (!progress && !global.quiet)
  {
    // Not a terminal (a log, a pipe): one line every 10 seconds, so a long run shows it is alive.
    auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    filter->AddObserver(itk::IterationEvent(), [raw, last](const itk::EventObject &) {
      const auto now = std::chrono::steady_clock::now();
      if (now - *last >= std::chrono::seconds(10))
      {
        *last = now;
        std::cerr << "segment: iteration " << raw->GetCurrentIteration() << " of at most "
                  << raw->GetMaximumNumberOfIterations() << ", max displacement " << std::setprecision(3)
                  << raw->GetLastMaximumDisplacement() << " mm" << std::endl;
      }
    });
  }
  if (global.verbose && !global.quiet)
  {
    filter->AddObserver(itk::IterationEvent(), [raw, &global](const itk::EventObject &) {
      if (raw->GetCurrentIteration() % 25 == 0)
      {
        smsm::Verbose(global) << "iteration " << raw->GetCurrentIteration() << ": max displacement "
                              << raw->GetLastMaximumDisplacement() << " mm, active sensors "
                              << raw->GetActiveContourSensors() << " contour, " << raw->GetActiveIntensitySensors()
                              << " intensity; energies spring " << raw->GetSpringEnergy() << ", torsion "
                              << raw->GetTorsionEnergy() << ", contour " << raw->GetContourEnergy() << std::endl;
      }
    });
  }
  const auto abortWhenInterrupted = [raw](const itk::EventObject &) {
    if (smsm::Interrupted())
    {
      raw->AbortGenerateDataOn();
    }
  };
  filter->AddObserver(itk::ProgressEvent(), abortWhenInterrupted);
  filter->AddObserver(itk::IterationEvent(), abortWhenInterrupted);
}

/** Update(); an interrupt ends the command with "interrupted; no output file was written". */
void
RunFilter(FilterType * filter, bool progress)
{
  const auto clearProgress = [progress]() {
    if (progress)
    {
      std::cerr << "\r" << std::string(90, ' ') << "\r" << std::flush;
    }
  };
  try
  {
    filter->Update();
  }
  catch (const itk::ProcessAborted &)
  {
    clearProgress();
    if (smsm::Interrupted())
    {
      smsm::ThrowInterrupted("segment");
    }
    throw;
  }
  clearProgress();
  if (smsm::Interrupted())
  {
    smsm::ThrowInterrupted("segment");
  }
}

/** The temporary names of the outputs, checked before any work (none may overwrite an input). */
struct SegmentFiles
{
  std::string segmentation;
  std::string model;
  std::string surface;
  std::string transform;
  std::string report;
};

SegmentFiles
DeclareOutputs(const SegmentOptions & options, smsm::OutputTransaction & outputs, smsm::OutputTransaction & report)
{
  outputs.AddInput(options.model, "MODEL");
  outputs.AddInput(options.image, "IMAGE");
  outputs.AddInput(options.initialTransform, "--initial-transform");
  for (const std::string & file : options.landmarks)
  {
    outputs.AddInput(file, "--landmarks");
  }
  SegmentFiles files;
  files.segmentation = outputs.AddOutput(options.output, smsm::FileKind::Image, "--output");
  files.model = outputs.AddOutput(options.outputModel, smsm::FileKind::Model, "--output-model");
  files.surface = outputs.AddOutput(options.outputSurface, smsm::FileKind::Surface, "--output-surface");
  files.transform = outputs.AddOutput(options.outputTransform, smsm::FileKind::Any, "--output-transform");
  // The report is written after the segmentation (it shows the written file): its own transaction, checked now.
  files.report = report.AddOutput(options.report, smsm::FileKind::Html, "--report");
  return files;
}

/** The files, written as one transaction: each appears only when complete, and none when one fails. */
void
WriteOutputs(FilterType *              filter,
             const SegmentOptions &    options,
             const SegmentFiles &      files,
             smsm::OutputTransaction & outputs)
{
  outputs.Write([&]() {
    itk::SMSMWriteImage(filter->GetSegmentation(), files.segmentation);
    if (!files.model.empty())
    {
      itk::WriteStableMassSpringModel(filter->GetOutputModel(), files.model);
    }
    if (!files.surface.empty())
    {
      itk::SMSMWriteSurface(
        *filter->GetOutputModel(), files.surface, itk::SMSMCoordinatesFromString(options.surfaceCoordinates));
    }
    if (!files.transform.empty())
    {
      FilterType::TransformType::ConstPointer transform = filter->GetAutomaticPlacementResult().transform.GetPointer();
      if (transform.IsNull())
      {
        transform = filter->GetInitialTransform();
      }
      if (transform.IsNull())
      {
        transform = itk::IdentityTransform<double, 3>::New().GetPointer();
      }
      itk::SMSMWriteTransformFile(transform, files.transform);
    }
  });
  outputs.Commit();
}

/** The JSON summary: printed with --json, and shown by the report. Outputs not asked for are null. */
std::string
JsonSummary(const FilterType *     filter,
            const SegmentOptions & options,
            const std::string &    placement,
            std::size_t            voxels,
            double                 volume)
{
  const itk::SMSMAutomaticPlacementResult & found = filter->GetAutomaticPlacementResult();
  const itk::SMSMSegmentationQuality &      quality = filter->GetQuality();
  std::ostringstream                        out;
  const auto                                fileOrNull = [](const std::string & file) {
    return file.empty() ? std::string("null") : smsm::JsonString(file);
  };
  out << "{\n  \"segmentation\": " << smsm::JsonString(options.output)
      << ",\n  \"output_model\": " << fileOrNull(options.outputModel)
      << ",\n  \"output_surface\": " << fileOrNull(options.outputSurface)
      << ",\n  \"iterations\": " << filter->GetNumberOfIterationsRun()
      << ",\n  \"converged\": " << (filter->GetConverged() ? "true" : "false")
      << ",\n  \"status\": " << smsm::JsonString(filter->GetStatus())
      << ",\n  \"seconds\": " << smsm::JsonNumber(filter->GetElapsedSeconds())
      << ",\n  \"max_displacement_mm\": " << smsm::JsonNumber(filter->GetLastMaximumDisplacement())
      << ",\n  \"placement\": " << smsm::JsonString(placement);
  if (found.transform)
  {
    out << ",\n  \"automatic_placement\": {\"transform\": " << smsm::JsonString(found.transform->GetNameOfClass())
        << ", \"mutual_information\": " << smsm::JsonNumber(-found.metric)
        << ", \"rest_mutual_information\": " << smsm::JsonNumber(-found.restMetric)
        << ", \"scale\": " << smsm::JsonNumber(found.scale)
        << ", \"rotation_degrees\": " << smsm::JsonNumber(found.rotationDegrees)
        << ", \"centre_shift_mm\": " << smsm::JsonNumber(found.centreShift)
        << ", \"overlap\": " << smsm::JsonNumber(found.overlap)
        << ", \"context_mutual_information\": " << smsm::JsonNumber(-found.contextMetric)
        << ", \"trusted\": " << (found.trusted ? "true" : "false")
        << ", \"fallback\": " << (found.fallback.empty() ? "null" : smsm::JsonString(found.fallback))
        << ", \"seconds\": " << smsm::JsonNumber(found.seconds) << "}";
  }
  out << ",\n  \"quality\": {\"score\": " << smsm::JsonNumber(quality.score)
      << ", \"review\": " << (quality.review ? "true" : "false")
      << ", \"review_threshold\": " << smsm::JsonNumber(itk::SMSMSegmentationQuality::ReviewThreshold)
      << ", \"confident_contour_share\": " << smsm::JsonNumber(quality.confidentContourShare)
      << ", \"strain\": " << smsm::JsonNumber(quality.strain)
      << ", \"scale_change\": " << smsm::JsonNumber(quality.scaleChange)
      << ", \"drift\": " << smsm::JsonNumber(quality.drift)
      << ", \"anatomy_match\": " << smsm::JsonNumber(quality.anatomyMatch) << ", \"model_fidelity\": "
      << (quality.modelFidelity >= 0.0 ? smsm::JsonNumber(quality.modelFidelity) : std::string("null"))
      << ", \"reasons\": [";
  for (std::size_t r = 0; r < quality.reasons.size(); ++r)
  {
    out << (r ? ", " : "") << smsm::JsonString(smsm::WithOptionNames(quality.reasons[r]));
  }
  out << "]}";
  out << ",\n  \"output_transform\": " << fileOrNull(options.outputTransform)
      << ",\n  \"torsion_frame\": " << smsm::JsonString(itk::ToString(filter->GetTorsionFrame()))
      << ",\n  \"segmented_voxels\": " << voxels << ",\n  \"segmented_volume_mm3\": " << smsm::JsonNumber(volume)
      << ",\n  \"warnings\": [";
  std::istringstream warnings(filter->GetWarnings());
  bool               first = true;
  for (std::string line; std::getline(warnings, line);)
  {
    if (!line.empty())
    {
      out << (first ? "" : ", ") << smsm::JsonString(smsm::WithOptionNames(line));
      first = false;
    }
  }
  out << "]\n}\n";
  return out.str();
}

/** The text summary, the filter's warnings and the review warning. */
void
PrintSummary(const FilterType *                    filter,
             const SegmentOptions &                options,
             const itk::SMSMSegmentationSettings & settings,
             std::size_t                           voxels,
             double                                volume,
             const smsm::GlobalOptions &           global)
{
  const itk::SMSMAutomaticPlacementResult & found = filter->GetAutomaticPlacementResult();
  const itk::SMSMSegmentationQuality &      quality = filter->GetQuality();
  std::ostream &                            out = smsm::Out(global);
  std::istringstream                        warnings(filter->GetWarnings());
  for (std::string line; std::getline(warnings, line);)
  {
    if (!global.quiet)
    {
      std::cerr << "smsm: warning: " << smsm::WithOptionNames(line) << std::endl;
    }
  }
  if (found.transform)
  {
    out << "placement: automatic (" << (settings.GetFlag("placement_affine") ? "affine" : "similarity")
        << "), mutual information " << std::fixed << std::setprecision(3) << -found.metric << " (at rest "
        << -found.restMetric << "), scale " << found.scale << ", rotation " << std::setprecision(1)
        << found.rotationDegrees << " deg, centre moved " << found.centreShift << " mm, " << std::setprecision(0)
        << 100.0 * found.overlap << "% inside, "
        << (found.trusted ? "" : (found.fallback.empty() ? "not trusted, " : "not trusted: started at rest, "))
        << std::setprecision(2) << found.seconds << " s" << (options.outputTransform.empty() ? "" : " -> ")
        << options.outputTransform << "\n"
        << std::defaultfloat;
  }
  else
  {
    out << "placement: "
        << (!options.initialTransform.empty() || !options.landmarks.empty() ? "given" : "rest position") << "\n";
  }
  if (quality.review && !global.quiet)
  {
    std::cerr << "smsm: warning: the quality score is " << std::setprecision(2) << quality.score << ", below "
              << itk::SMSMSegmentationQuality::ReviewThreshold << ": review this result";
    for (std::size_t r = 0; r < quality.reasons.size(); ++r)
    {
      std::cerr << (r ? "; " : " (") << smsm::WithOptionNames(quality.reasons[r])
                << (r + 1 == quality.reasons.size() ? ")" : "");
    }
    std::cerr << std::defaultfloat << std::endl;
  }
  out << "segment: " << filter->GetNumberOfIterationsRun() << " iterations, " << filter->GetStatus() << ", quality "
      << std::fixed << std::setprecision(2) << quality.score << (quality.review ? " (review)" : "") << ", "
      << std::setprecision(3) << filter->GetElapsedSeconds() << " s, max displacement " << std::setprecision(4)
      << filter->GetLastMaximumDisplacement() << " mm, " << voxels << " voxels (" << std::setprecision(1) << volume
      << " mm^3) -> " << options.output << "\n";
}

void
Segment(const SegmentOptions & options, const smsm::GlobalOptions & global)
{
  // Caught from here on, so that an interrupt while the inputs are read ends the command the same way.
  const smsm::InterruptGuard interruptGuard;
  const auto                 settings = CheckSettings(options);
  smsm::OutputTransaction    outputs("segment");
  smsm::OutputTransaction    reportOutputs("segment");
  const SegmentFiles         files = DeclareOutputs(options, outputs, reportOutputs);
  auto                       model = itk::ReadStableMassSpringModel(options.model);
  if (!options.outputSurface.empty() && model->GetFaces().empty())
  {
    throw smsm::CommandError("--output-surface: the model '" + options.model +
                             "' has no surface (it was generated without one); leave --output-surface out.");
  }
  const std::string placement = ChoosePlacement(settings, options, *model, global);
  auto image = itk::SMSMReadImage<ImageType>(options.image, options.seriesUID, global.allowIrregularSlices);
  auto filter = FilterType::New();
  filter->SetModel(model);
  filter->SetImage(image);
  settings.ApplyTo(filter.GetPointer(), placement);
  SetGivenPlacement(filter, options, *model);
  filter->SetGlobalWarningDisplay(false); // warnings are printed in the summary
  const bool progress = smsm::IsTerminal() && !global.quiet;
  ObserveFilter(filter, progress, global);
  if (model->HasStructures())
  {
    smsm::SegmentStructureSet(*model,
                              filter,
                              { options.model,
                                options.output,
                                options.outputModel,
                                placement,
                                files.segmentation,
                                files.model,
                                files.surface,
                                options.surfaceCoordinates,
                                files.transform,
                                files.report },
                              outputs,
                              global);
    return;
  }
  if (placement == "auto")
  {
    const auto & size = model->GetPlacementImage().size;
    smsm::Verbose(global) << "automatic placement from the model's placement image (" << size[0] << " x " << size[1]
                          << " x " << size[2] << " voxels)" << std::endl;
  }
  RunFilter(filter, progress);
  const std::size_t voxels = itk::SMSMSegmentationSettings::CheckSegmentationNotEmpty(
    filter->GetSegmentation(), "The segmentation for '" + smsm::Printable(options.output, 200) + "'");
  WriteOutputs(filter, options, files, outputs);
  const auto & spacing = image->GetSpacing();
  const double volume = voxels * spacing[0] * spacing[1] * spacing[2];
  const auto   summary = JsonSummary(filter, options, placement, voxels, volume);
  if (!files.report.empty())
  {
    smsm::ReportInputs report;
    report.image = options.image;
    report.seriesUID = options.seriesUID;
    report.segmentation = options.output;
    report.summary = summary;
    bool viewer = false;
    reportOutputs.Write([&]() { viewer = smsm::WriteReport(report, files.report, global); });
    reportOutputs.Commit();
    smsm::Verbose(global) << "report -> " << options.report << (viewer ? " (with the viewer)" : " (static pictures)")
                          << std::endl;
  }
  if (global.json)
  {
    smsm::Out(global, true) << summary;
    return;
  }
  PrintSummary(filter, options, settings, voxels, volume, global);
}
} // namespace

SMSM_REGISTER_COMMAND(40, [](CLI::App & app, const smsm::GlobalOptions & global) {
  auto       options = std::make_shared<SegmentOptions>();
  CLI::App * sub = app.add_subcommand("segment",
                                      "Segment an image by letting a model adapt to it; writes a binary segmentation "
                                      "on the image's grid (and optionally the deformed model)");
  sub->add_option("MODEL", options->model, "Model file (.vtp)")->required();
  sub->add_option("IMAGE", options->image, "Image (NIfTI, NRRD, MetaImage, ... or a DICOM folder)")->required();
  sub->add_option("--series-uid", options->seriesUID, "DICOM series to read from an IMAGE folder with several");
  sub->add_option("-o,--output", options->output, "Output segmentation image")->required();
  sub->add_option("--output-model", options->outputModel, "Write the deformed model (.vtp)");
  sub->add_option("--report",
                  options->report,
                  "Write a self-contained HTML report of the result (.html; see smsm report): quality, placement, "
                  "pictures and a viewer");
  sub->add_option("--output-surface",
                  options->outputSurface,
                  "Write the deformed model's closed surface for other tools (.stl, .obj, .ply or .vtp; see smsm "
                  "export)");
  sub
    ->add_option("--surface-coordinates",
                 options->surfaceCoordinates,
                 "World coordinates of --output-surface: lps (the default, ITK's) or ras (x and y negated)")
    ->capture_default_str()
    ->check(CLI::IsMember({ "lps", "ras" }, CLI::ignore_case));
  auto * initialTransform = sub->add_option(
    "--initial-transform", options->initialTransform, "ITK transform file mapping model points to image points");
  sub->add_option("--output-transform",
                  options->outputTransform,
                  "Write the placement transform (ITK transform file, e.g. .tfm; reusable with --initial-transform)");
  sub->add_option("--landmarks", options->landmarks, "Landmark pairs: MODEL.csv IMAGE.csv (x,y,z per line, mm)")
    ->expected(2)
    ->excludes(initialTransform);
  options->settingOptions = std::make_unique<smsm::SettingOptions>(sub, itk::SMSMSegmentationSettings::Table());
  sub->callback([options, &global]() { Segment(*options, global); });
});
