/*=========================================================================
 *
 *  StableMassSpringModels: smsm segment
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmChecks.h"
#include "smsmMultiStructure.h"
#include "smsmOptions.h"
#include "smsmOutputs.h"
#include "smsmReport.h"

#include "itkIdentityTransform.h"
#include "itkSMSMImageIO.h"
#include "itkSMSMLandmarkFile.h"
#include "itkSMSMRegistrationFilter.h"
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
  std::string              placement;
  bool                     placementAffine{ false };
  std::string              outputTransform;
  std::vector<std::string> landmarks;
  std::string              frame;
  int                      iterations{ -1 };
  double                   springWeight{ -1.0 };
  double                   torsionWeight{ -1.0 };
  double                   intensityWeight{ -1.0 };
  double                   contourWeight{ -1.0 };
  double                   damping{ -1.0 };
  double                   timeStep{ -1.0 };
  bool                     sizeInvariant{ false };
  bool                     absoluteSize{ false };
  double                   maximumScaleChange{ -1.0 };
  double                   profileCorrelation{ -2.0 };
  bool                     noProfiles{ false };
};

void
Segment(const SegmentOptions & options, const smsm::GlobalOptions & global)
{
  // Caught from here on, so that an interrupt while the inputs are read ends the command the same way.
  const smsm::InterruptGuard interruptGuard;
  // Placement: auto (the model's own, from its placement image), rest (where it lies in the sample's frame) or
  // none (no automatic placement: the initial transform or landmarks when given, else the rest position).
  const bool  placementGiven = !options.initialTransform.empty() || !options.landmarks.empty();
  std::string placement = options.placement;
  if (!placement.empty() && placement != "none" && placementGiven)
  {
    throw CLI::ValidationError("--placement",
                               "--placement " + placement +
                                 " cannot be combined with --initial-transform or --landmarks "
                                 "(they give the placement; use --placement none or leave it out)");
  }
  if (options.placementAffine && placement != "auto" && !(placement.empty() && !placementGiven))
  {
    throw CLI::ValidationError("--placement-affine", "--placement-affine refines the automatic placement only");
  }
  if (!options.outputTransform.empty() && !options.landmarks.empty())
  {
    throw CLI::ValidationError("--output-transform",
                               "--output-transform writes the automatic placement's (or the initial) transform, "
                               "not a landmark placement");
  }
  // The outputs are checked before any work (none may overwrite an input) and written as one transaction.
  smsm::OutputTransaction outputs("segment");
  outputs.AddInput(options.model, "MODEL");
  outputs.AddInput(options.image, "IMAGE");
  outputs.AddInput(options.initialTransform, "--initial-transform");
  for (const std::string & file : options.landmarks)
  {
    outputs.AddInput(file, "--landmarks");
  }
  const std::string segmentationFile = outputs.AddOutput(options.output, smsm::FileKind::Image, "--output");
  const std::string modelFile = outputs.AddOutput(options.outputModel, smsm::FileKind::Model, "--output-model");
  const std::string surfaceFile = outputs.AddOutput(options.outputSurface, smsm::FileKind::Surface, "--output-surface");
  const std::string transformFile =
    outputs.AddOutput(options.outputTransform, smsm::FileKind::Any, "--output-transform");
  // The report is written after the segmentation (it shows the written file): its own transaction, checked now.
  smsm::OutputTransaction reportOutputs("segment");
  const std::string       reportFile = reportOutputs.AddOutput(options.report, smsm::FileKind::Html, "--report");
  auto                    model = itk::ReadStableMassSpringModel(options.model);
  if (!options.outputSurface.empty() && model->GetFaces().empty())
  {
    throw smsm::CommandError("--output-surface: the model '" + options.model +
                             "' has no surface (it was generated without one); leave --output-surface out.");
  }
  if (placement.empty())
  {
    placement = placementGiven ? "none" : (model->HasPlacementImage() ? "auto" : "none");
    if (!placementGiven && !model->HasPlacementImage() && !global.quiet)
    {
      std::cerr << "smsm: note: the model has no placement image (a model file of format version 1 or 2, or made "
                   "with --no-placement-image), so it cannot place itself: it starts at its rest position; generate "
                   "it again for automatic placement, or give --initial-transform or --landmarks."
                << std::endl;
    }
  }
  if (placement == "auto" && !model->HasPlacementImage())
  {
    throw smsm::CommandError("--placement auto: the model '" + options.model +
                             "' has no placement image (a model file of format version 1 or 2, or made with "
                             "--no-placement-image); generate it again, or use --placement rest, "
                             "--initial-transform or --landmarks.");
  }
  auto image = itk::SMSMReadImage<ImageType>(options.image, options.seriesUID, global.allowIrregularSlices);
  auto filter = FilterType::New();
  filter->SetModel(model);
  filter->SetImage(image);
  if (placement == "auto")
  {
    filter->AutomaticPlacementOn();
    itk::SMSMAutomaticPlacementOptions placementOptions;
    placementOptions.affine = options.placementAffine;
    filter->SetAutomaticPlacementOptions(placementOptions);
  }
  if (!options.initialTransform.empty())
  {
    const auto transform = itk::SMSMReadTransformFile(options.initialTransform);
    smsm::CheckInitialTransform(transform, *model, image, options.initialTransform);
    filter->SetInitialTransform(transform);
  }
  if (!options.landmarks.empty())
  {
    const auto modelPoints = itk::ReadSMSMLandmarks(options.landmarks[0]);
    const auto imagePoints = itk::ReadSMSMLandmarks(options.landmarks[1]);
    smsm::CheckLandmarksSpread(modelPoints, options.landmarks[0]);
    smsm::CheckLandmarksSpread(imagePoints, options.landmarks[1]);
    if (modelPoints.size() != imagePoints.size())
    {
      itkGenericExceptionMacro("The landmark files hold different numbers of points: "
                               << modelPoints.size() << " in '" << options.landmarks[0] << "', " << imagePoints.size()
                               << " in '" << options.landmarks[1] << "'.");
    }
    filter->SetLandmarks(modelPoints, imagePoints);
  }
  if (!options.frame.empty())
  {
    filter->SetTorsionFrame(itk::TorsionFrameFromString(options.frame));
  }
  if (options.iterations >= 0)
  {
    filter->SetMaximumNumberOfIterations(static_cast<unsigned int>(options.iterations));
  }
  if (options.springWeight >= 0.0)
  {
    filter->SetSpringWeight(options.springWeight);
  }
  if (options.torsionWeight >= 0.0)
  {
    filter->SetTorsionWeight(options.torsionWeight);
  }
  if (options.intensityWeight >= 0.0)
  {
    filter->SetIntensitySensorWeight(options.intensityWeight);
  }
  if (options.contourWeight >= 0.0)
  {
    filter->SetContourSensorWeight(options.contourWeight);
  }
  if (options.damping >= 0.0)
  {
    filter->SetDamping(options.damping);
  }
  if (options.timeStep > 0.0)
  {
    filter->SetTimeStep(options.timeStep);
  }
  if (options.absoluteSize)
  {
    filter->SizeInvariantOff();
  }
  if (options.maximumScaleChange >= 0.0)
  {
    filter->SetMaximumScaleChange(options.maximumScaleChange);
  }
  if (options.profileCorrelation >= -1.0)
  {
    filter->SetProfileMinimumCorrelation(options.profileCorrelation);
  }
  if (options.noProfiles)
  {
    filter->UseProfilesOff();
  }
  filter->SetGlobalWarningDisplay(false); // warnings are printed in the summary
  const bool   progress = smsm::IsTerminal() && !global.quiet;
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
  // Ctrl-C (SIGINT) or SIGTERM (caught from the start, reading included): the adaptation stops at its next
  // iteration with itk::ProcessAborted and nothing is written. Each file appears only when complete (temporary
  // name, then rename); when the model file fails or an interrupt comes while writing, the segmentation written by
  // this run is removed again.
  const auto abortWhenInterrupted = [raw](const itk::EventObject &) {
    if (smsm::Interrupted())
    {
      raw->AbortGenerateDataOn();
    }
  };
  filter->AddObserver(itk::ProgressEvent(), abortWhenInterrupted);
  filter->AddObserver(itk::IterationEvent(), abortWhenInterrupted);
  const auto clearProgress = [progress]() {
    if (progress)
    {
      std::cerr << "\r" << std::string(90, ' ') << "\r" << std::flush;
    }
  };
  if (model->HasStructures())
  {
    smsm::SegmentStructureSet(*model,
                              filter,
                              { options.model,
                                options.output,
                                options.outputModel,
                                placement,
                                segmentationFile,
                                modelFile,
                                surfaceFile,
                                options.surfaceCoordinates,
                                transformFile,
                                reportFile },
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
  const itk::SMSMAutomaticPlacementResult & found = filter->GetAutomaticPlacementResult();
  const itk::SMSMSegmentationQuality &      quality = filter->GetQuality();
  std::size_t                               voxels = 0;
  for (itk::ImageRegionConstIterator<SegmentationType> it(filter->GetSegmentation(),
                                                          filter->GetSegmentation()->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    voxels += it.Get() ? 1 : 0;
  }
  smsm::CheckSegmentationNotEmpty(voxels, options.output);
  outputs.Write([&]() {
    itk::SMSMWriteImage(filter->GetSegmentation(), segmentationFile);
    if (!modelFile.empty())
    {
      itk::WriteStableMassSpringModel(filter->GetOutputModel(), modelFile);
    }
    if (!surfaceFile.empty())
    {
      itk::SMSMWriteSurface(
        *filter->GetOutputModel(), surfaceFile, itk::SMSMCoordinatesFromString(options.surfaceCoordinates));
    }
    if (!transformFile.empty())
    {
      FilterType::TransformType::ConstPointer transform = found.transform.GetPointer();
      if (transform.IsNull())
      {
        transform = filter->GetInitialTransform();
      }
      if (transform.IsNull())
      {
        transform = itk::IdentityTransform<double, 3>::New().GetPointer();
      }
      itk::SMSMWriteTransformFile(transform, transformFile);
    }
  });
  outputs.Commit();
  const auto & spacing = image->GetSpacing();
  const double volume = voxels * spacing[0] * spacing[1] * spacing[2];
  // The JSON summary: printed with --json, and shown by the report.
  std::ostringstream summary;
  {
    std::ostream & out = summary;
    // Outputs not asked for are null; the warnings one string each (also with --quiet).
    const auto fileOrNull = [](const std::string & file) {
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
      out << (r ? ", " : "") << smsm::JsonString(quality.reasons[r]);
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
        out << (first ? "" : ", ") << smsm::JsonString(line);
        first = false;
      }
    }
    out << "]\n}\n";
  }
  if (!reportFile.empty())
  {
    smsm::ReportInputs report;
    report.image = options.image;
    report.seriesUID = options.seriesUID;
    report.segmentation = options.output;
    report.summary = summary.str();
    bool viewer = false;
    reportOutputs.Write([&]() { viewer = smsm::WriteReport(report, reportFile, global); });
    reportOutputs.Commit();
    smsm::Verbose(global) << "report -> " << options.report << (viewer ? " (with the viewer)" : " (static pictures)")
                          << std::endl;
  }
  std::ostream & out = smsm::Out(global, global.json);
  if (global.json)
  {
    out << summary.str();
    return;
  }
  std::istringstream warnings(filter->GetWarnings());
  for (std::string line; std::getline(warnings, line);)
  {
    if (!global.quiet)
    {
      std::cerr << "smsm: warning: " << line << std::endl;
    }
  }
  if (found.transform)
  {
    out << "placement: automatic (" << (options.placementAffine ? "affine" : "similarity") << "), mutual information "
        << std::fixed << std::setprecision(3) << -found.metric << " (at rest " << -found.restMetric << "), scale "
        << found.scale << ", rotation " << std::setprecision(1) << found.rotationDegrees << " deg, centre moved "
        << found.centreShift << " mm, " << std::setprecision(0) << 100.0 * found.overlap << "% inside, "
        << (found.trusted ? "" : (found.fallback.empty() ? "not trusted, " : "not trusted: started at rest, "))
        << std::setprecision(2) << found.seconds << " s" << (options.outputTransform.empty() ? "" : " -> ")
        << options.outputTransform << "\n"
        << std::defaultfloat;
  }
  else
  {
    out << "placement: " << (placementGiven ? "given" : "rest position") << "\n";
  }
  if (quality.review && !global.quiet)
  {
    std::cerr << "smsm: warning: the quality score is " << std::setprecision(2) << quality.score << ", below "
              << itk::SMSMSegmentationQuality::ReviewThreshold << ": review this result";
    for (std::size_t r = 0; r < quality.reasons.size(); ++r)
    {
      std::cerr << (r ? "; " : " (") << quality.reasons[r] << (r + 1 == quality.reasons.size() ? ")" : "");
    }
    std::cerr << std::defaultfloat << std::endl;
  }
  out << "segment: " << filter->GetNumberOfIterationsRun() << " iterations, " << filter->GetStatus() << ", quality "
      << std::fixed << std::setprecision(2) << quality.score << (quality.review ? " (review)" : "") << ", "
      << std::setprecision(3) << filter->GetElapsedSeconds() << " s, max displacement " << std::setprecision(4)
      << filter->GetLastMaximumDisplacement() << " mm, " << voxels << " voxels (" << std::setprecision(1) << volume
      << " mm^3) -> " << options.output << "\n";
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
  sub
    ->add_option("--placement",
                 options->placement,
                 "Where the model starts: auto (it places itself from its placement image; the default when it has "
                 "one and no --initial-transform or --landmarks are given), rest (where it lies in the sample), "
                 "none (no automatic placement: the given transform or landmarks, else rest)")
    ->check(CLI::IsMember({ "none", "rest", "auto" }));
  sub->add_flag("--placement-affine",
                options->placementAffine,
                "Automatic placement: refine an affine transform after the similarity");
  sub->add_option("--output-transform",
                  options->outputTransform,
                  "Write the placement transform (ITK transform file, e.g. .tfm; reusable with --initial-transform)");
  sub->add_option("--landmarks", options->landmarks, "Landmark pairs: MODEL.csv IMAGE.csv (x,y,z per line, mm)")
    ->expected(2)
    ->excludes(initialTransform);
  sub->add_option("--frame", options->frame, "Torsion reference frame (default: the model's)")
    ->check(CLI::IsMember({ "world", "model", "mass" }, CLI::ignore_case));
  sub->add_option("--iterations", options->iterations, "Maximum number of iterations (0: place only; default 1000)")
    ->transform(smsm::InRange(smsm::range::Iterations));
  sub->add_option("--spring-weight", options->springWeight, "Spring weight (default 20)")
    ->transform(smsm::InRange(smsm::range::Weight));
  sub->add_option("--torsion-weight", options->torsionWeight, "Torsion weight (default 25)")
    ->transform(smsm::InRange(smsm::range::Weight));
  sub->add_option("--intensity-weight", options->intensityWeight, "Intensity sensor weight (default 6)")
    ->transform(smsm::InRange(smsm::range::Weight));
  sub->add_option("--contour-weight", options->contourWeight, "Contour sensor weight (default 30)")
    ->transform(smsm::InRange(smsm::range::Weight));
  sub->add_option("--damping", options->damping, "Damping (default 4)")->transform(smsm::InRange(smsm::range::Damping));
  sub->add_option("--time-step", options->timeStep, "Time step (default 0.05)")
    ->transform(smsm::InRange(smsm::range::TimeStep));
  auto * sizeInvariant = sub->add_flag(
    "--size-invariant", options->sizeInvariant, "Rest lengths relative to the current model size (the default)");
  sub
    ->add_flag("--absolute-size",
               options->absoluteSize,
               "Rest lengths as in the model (the model keeps the sample's size; the original SMSM)")
    ->excludes(sizeInvariant);
  sub
    ->add_option("--max-scale-change",
                 options->maximumScaleChange,
                 "Size-invariant mode: the model's size stays within 1/(1+B) and 1+B of the sample's (default 0.25)")
    ->transform(smsm::InRange(smsm::range::MaximumScaleChange));
  sub
    ->add_option("--profile-correlation",
                 options->profileCorrelation,
                 "Learned contour profiles: the correlation a candidate edge needs (default 0.5)")
    ->transform(smsm::InRange(smsm::range::ProfileCorrelation));
  sub->add_flag("--no-profiles",
                options->noProfiles,
                "Ignore the model's learned contour profiles: contour sensors look for edges of their polarity");
  sub->callback([options, &global]() { Segment(*options, global); });
});
