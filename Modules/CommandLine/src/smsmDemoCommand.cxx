/*=========================================================================
 *
 *  StableMassSpringModels: smsm demo, the README's main job
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmOptions.h"
#include "smsmOutputs.h"

#include "itkSMSMImageIO.h"
#include "itkSMSMOtsuBaseline.h"
#include "itkSMSMPhantom.h"
#include "itkSMSMRegistrationFilter.h"
#include "itkSMSMRendering.h"
#include "itkSMSMSegmentationMetrics.h"
#include "itkStableMassSpringModelFileWriter.h"
#include "itkStableMassSpringModelGenerator.h"

#include "itkCommand.h"
#include "itkImageRegionConstIterator.h"
#include "itkImageRegionIterator.h"
#include "itksys/SystemTools.hxx"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace
{
using ImageType = itk::Image<float, 3>;
using MaskType = itk::Image<unsigned char, 3>;

struct DemoOptions
{
  std::string  output{ "smsm-demo" };
  std::string  kind{ "ventricle" };
  unsigned int size{ 0 };
  double       spacing{ 0.0 };
  unsigned int seed{ 1 };
  std::string  sampleSegmentation;
  std::string  sampleImage;
  std::string  patientImage;
  std::string  patientReference;
  bool         noPictures{ false };
};

double
Seconds(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/** 0/1 mask of the non-zero voxels of a segmentation read from a file. */
MaskType::Pointer
Binarize(const ImageType * image)
{
  auto mask = MaskType::New();
  mask->CopyInformation(image);
  mask->SetRegions(image->GetLargestPossibleRegion());
  mask->Allocate();
  itk::ImageRegionConstIterator<ImageType> in(image, image->GetLargestPossibleRegion());
  itk::ImageRegionIterator<MaskType>       out(mask, mask->GetLargestPossibleRegion());
  for (; !in.IsAtEnd(); ++in, ++out)
  {
    out.Set(in.Get() != 0.0f ? 1 : 0);
  }
  return mask;
}

/** Renders the model through `smsm render` in a child process: it finds or starts a virtual display. The child
 * gets its arguments as a vector (no shell), so any character in the output folder's name is only a name. */
bool
RenderModelPicture(const std::string & model, const std::string & png, std::string & message)
{
  std::string self = itksys::SystemTools::GetRealPath("/proc/self/exe");
  if (self.empty())
  {
    message = "cannot locate the smsm program";
    return false;
  }
  const std::string        log = png + ".log";
  std::vector<std::string> args{ self, "--quiet", "render", model, "-o", png, "--width", "900", "--height", "800" };
  std::vector<char *>      argv;
  for (auto & a : args)
  {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t     pid = 0;
  const int spawned = posix_spawn(&pid, self.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  int status = -1;
  if (spawned == 0)
  {
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
    {}
  }
  std::ifstream in(log);
  std::getline(in, message);
  std::remove(log.c_str());
  if (spawned != 0 && message.empty())
  {
    message = "cannot start the smsm program: " + std::string(std::strerror(spawned));
  }
  return spawned == 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

void
DemoSteps(const DemoOptions &         o,
          const smsm::GlobalOptions & global,
          const std::string &         dir,
          smsm::OutputTransaction &   outputs);

void
RunDemo(const DemoOptions & o, const smsm::GlobalOptions & global)
{
  const bool cartilage = o.kind == "cartilage";
  // Every file goes to a temporary folder inside the output folder and is moved into place at the end: a demo that
  // fails or is interrupted leaves none of its files (and removes the output folder when it made it).
  const bool                                          phantoms = o.sampleSegmentation.empty();
  std::vector<std::pair<std::string, smsm::FileKind>> files{ { "model.vtp", smsm::FileKind::Model },
                                                             { "deformed-model.vtp", smsm::FileKind::Model },
                                                             { "segmentation.nii.gz", smsm::FileKind::Image },
                                                             { "otsu.nii.gz", smsm::FileKind::Image },
                                                             { "report.json", smsm::FileKind::Json } };
  if (!o.noPictures)
  {
    files.emplace_back("overlay.png", smsm::FileKind::Png);
    files.emplace_back("model.png", smsm::FileKind::Png);
  }
  if (phantoms)
  {
    for (const char * who : { "sample/", "patient/" })
    {
      for (const char * name : { "image.nii.gz", "segmentation.nii.gz", "regions.nii.gz" })
      {
        files.emplace_back(std::string(who) + name, smsm::FileKind::Image);
      }
      files.emplace_back(std::string(who) + "parameters.json", smsm::FileKind::Json);
    }
    const unsigned int size = o.size > 0 ? o.size : (cartilage ? 112 : 96);
    smsm::CheckMemory(2.0 * size * size * size * smsm::limits::PhantomBytesPerVoxel,
                      "Two phantoms of " + std::to_string(size) + " voxels per axis");
  }
  smsm::OutputTransaction outputs("demo");
  outputs.AddInput(o.sampleSegmentation, "--sample-segmentation");
  outputs.AddInput(o.sampleImage, "--sample-image");
  outputs.AddInput(o.patientImage, "--patient-image");
  outputs.AddInput(o.patientReference, "--patient-reference");
  const std::string dir = outputs.AddOutputFolder(o.output, files, "--output") + "/";
  // Errors name the user's files, not the temporary folder.
  outputs.Write([&]() { DemoSteps(o, global, dir, outputs); });
}

using GeneratorType = itk::StableMassSpringModelGenerator<MaskType, ImageType>;
using RegistrationType = itk::SMSMRegistrationFilter<ImageType, MaskType>;

/** What the demo reports: the model, the segmentation, the evaluation and the time of each step. */
struct DemoResults
{
  GeneratorType *                             generator;
  RegistrationType *                          registration;
  bool                                        reference;
  itk::SMSMSegmentationMetrics                smsmMetrics;
  itk::SMSMSegmentationMetrics                otsuMetrics;
  std::vector<std::pair<std::string, double>> times;
  std::string                                 pictures;
};

/** The sample and the "patient" of the demo. */
struct DemoInputs
{
  ImageType::Pointer sampleImage;
  MaskType::Pointer  sampleSegmentation;
  ImageType::Pointer patientImage;
  MaskType::Pointer  patientReference;
};

/** The sample and the patient: the files given on the command line, or phantoms written into the output folder. */
DemoInputs
DemoPhantomsOrFiles(const DemoOptions & o, const smsm::GlobalOptions & global, const std::string & dir)
{
  const bool cartilage = o.kind == "cartilage";
  DemoInputs in;
  if (!o.sampleSegmentation.empty())
  {
    in.sampleSegmentation =
      Binarize(itk::SMSMReadImage<ImageType>(o.sampleSegmentation, "", global.allowIrregularSlices));
    if (!o.sampleImage.empty())
    {
      in.sampleImage = itk::SMSMReadImage<ImageType>(o.sampleImage, "", global.allowIrregularSlices);
    }
    in.patientImage = itk::SMSMReadImage<ImageType>(o.patientImage, "", global.allowIrregularSlices);
    if (!o.patientReference.empty())
    {
      in.patientReference =
        Binarize(itk::SMSMReadImage<ImageType>(o.patientReference, "", global.allowIrregularSlices));
    }
  }
  else
  {
    itk::SMSMPhantomParameters sample;
    sample.kind = cartilage ? itk::SMSMPhantomKind::Cartilage : itk::SMSMPhantomKind::Ventricle;
    const unsigned int size = o.size > 0 ? o.size : (cartilage ? 112 : 96);
    const double       spacing = o.spacing > 0.0 ? o.spacing : (cartilage ? 0.7 : 1.5);
    sample.size = { { size, size, size } };
    sample.spacing = { { spacing, spacing, spacing } };
    sample.seed = o.seed;
    // Another patient: larger, shifted, turned and deformed, with a perfusion defect or unossified gaps.
    itk::SMSMPhantomParameters patient = itk::SMSMAnotherPatient(sample);
    // ... and clearly off the sample's frame (on a larger grid, so it stays in view), so that the model has to
    // find its place first (automatic placement).
    if (cartilage)
    {
      patient.rotationDegrees = 20.0;
      patient.translation = patient.translation + itk::SMSMPhantomVector(9.0, -6.0, 4.0);
    }
    else
    {
      patient.rotationDegrees = 25.0;
      patient.translation = patient.translation + itk::SMSMPhantomVector(21.0, -12.0, 6.0);
    }
    const unsigned int grown = size + size / 6;
    patient.size = { { grown, grown, grown } };
    const auto samplePhantom = itk::MakeSMSMPhantom(sample);
    const auto patientPhantom = itk::MakeSMSMPhantom(patient);
    itk::WriteSMSMPhantom(samplePhantom, dir + "sample");
    itk::WriteSMSMPhantom(patientPhantom, dir + "patient");
    in.sampleImage = samplePhantom.image;
    in.sampleSegmentation = samplePhantom.segmentation;
    in.patientImage = patientPhantom.image;
    in.patientReference = patientPhantom.segmentation;
  }
  return in;
}

/** The demo's report.json. */
std::string
DemoReport(const DemoOptions & o, const DemoResults & r)
{
  const auto                                stats = r.generator->GetOutput()->ComputeStatistics();
  const itk::SMSMAutomaticPlacementResult & placement = r.registration->GetAutomaticPlacementResult();
  std::ostringstream                        report;
  report << "{\n  \"case\": " << smsm::JsonString(o.kind) << ",\n  \"model\": {\"sensors\": " << stats.sensors
         << ", \"springs\": " << stats.springs << ", \"faces\": " << stats.faces
         << ", \"mean_degree\": " << smsm::JsonNumber(stats.meanDegree)
         << "},\n  \"segmentation\": {\"iterations\": " << r.registration->GetNumberOfIterationsRun()
         << ", \"converged\": " << (r.registration->GetConverged() ? "true" : "false") << "},\n";
  if (placement.transform)
  {
    report << "  \"placement\": {\"mutual_information\": " << smsm::JsonNumber(-placement.metric)
           << ", \"scale\": " << smsm::JsonNumber(placement.scale)
           << ", \"rotation_degrees\": " << smsm::JsonNumber(placement.rotationDegrees)
           << ", \"centre_shift_mm\": " << smsm::JsonNumber(placement.centreShift)
           << ", \"seconds\": " << smsm::JsonNumber(placement.seconds) << "},\n";
  }
  if (r.reference)
  {
    report << "  \"smsm\": {\"dice\": " << smsm::JsonNumber(r.smsmMetrics.dice)
           << ", \"hausdorff95_mm\": " << smsm::JsonNumber(r.smsmMetrics.hausdorff95)
           << ", \"mean_surface_distance_mm\": " << smsm::JsonNumber(r.smsmMetrics.meanSurfaceDistance) << "},\n";
    report << "  \"otsu\": {\"dice\": " << smsm::JsonNumber(r.otsuMetrics.dice)
           << ", \"hausdorff95_mm\": " << smsm::JsonNumber(r.otsuMetrics.hausdorff95)
           << ", \"mean_surface_distance_mm\": " << smsm::JsonNumber(r.otsuMetrics.meanSurfaceDistance) << "},\n";
  }
  report << "  \"seconds\": {";
  for (std::size_t i = 0; i < r.times.size(); ++i)
  {
    report << (i ? ", " : "") << smsm::JsonString(r.times[i].first) << ": " << smsm::JsonNumber(r.times[i].second);
  }
  report << "}\n}\n";
  return report.str();
}

/** The demo's summary on standard output. */
void
PrintDemoSummary(std::ostream & out, const DemoOptions & o, const DemoResults & r)
{
  const auto                                stats = r.generator->GetOutput()->ComputeStatistics();
  const itk::SMSMAutomaticPlacementResult & placement = r.registration->GetAutomaticPlacementResult();
  out << "SMSM demo (" << o.kind << "), results in " << o.output << "/\n";
  out << "  model: " << stats.sensors << " sensors, " << stats.springs << " springs, " << stats.faces
      << " faces, mean degree " << std::fixed << std::setprecision(2) << stats.meanDegree << " (";
  for (std::size_t g = 0; g < stats.perGroup.size(); ++g)
  {
    out << (g ? ", " : "") << stats.perGroup[g].name << " " << stats.perGroup[g].sensors;
  }
  out << ")\n";
  out << "  generation steps (s):";
  for (const auto & step : r.generator->GetStepTimes())
  {
    out << " " << step.first << " " << std::setprecision(3) << step.second << ";";
  }
  if (placement.transform)
  {
    out << "\n  placement: automatic, the model moved " << std::setprecision(1) << placement.centreShift
        << " mm, turned " << placement.rotationDegrees << " deg, scaled " << std::setprecision(2) << placement.scale
        << " (mutual information " << -placement.metric << ", " << placement.seconds << " s)";
  }
  out << "\n  segmentation: " << r.registration->GetNumberOfIterationsRun() << " iterations, "
      << (r.registration->GetConverged() ? "converged" : "not converged") << ", " << std::setprecision(3)
      << r.registration->GetElapsedSeconds() << " s\n";
  if (r.reference)
  {
    out << "  " << std::left << std::setw(20) << "method" << std::right << std::setw(8) << "Dice" << std::setw(16)
        << "95% Hausdorff" << std::setw(20) << "mean surface dist"
        << "\n";
    out << "  " << std::left << std::setw(20) << "SMSM" << std::right << std::setw(8) << std::setprecision(3)
        << r.smsmMetrics.dice << std::setw(13) << std::setprecision(2) << r.smsmMetrics.hausdorff95 << " mm"
        << std::setw(14) << r.smsmMetrics.meanSurfaceDistance << " mm\n";
    out << "  " << std::left << std::setw(20) << "Otsu + largest comp." << std::right << std::setw(8)
        << std::setprecision(3) << r.otsuMetrics.dice << std::setw(13) << std::setprecision(2)
        << r.otsuMetrics.hausdorff95 << " mm" << std::setw(14) << r.otsuMetrics.meanSurfaceDistance << " mm\n";
  }
  out << "  time per step (s):";
  for (const auto & t : r.times)
  {
    out << " " << t.first << " " << std::setprecision(3) << t.second << ";";
  }
  out << "\n";
  if (!r.pictures.empty())
  {
    out << "  " << r.pictures << "\n";
  }
  out << "  files: model.vtp, deformed-model.vtp, segmentation.nii.gz, otsu.nii.gz, report.json"
      << (o.noPictures ? "" : ", overlay.png") << (o.noPictures || !r.pictures.empty() ? "" : ", model.png")
      << (o.sampleSegmentation.empty() ? ", sample/, patient/" : "") << std::endl;
}

void
DemoSteps(const DemoOptions &         o,
          const smsm::GlobalOptions & global,
          const std::string &         dir,
          smsm::OutputTransaction &   outputs)
{
  const bool  cartilage = o.kind == "cartilage";
  DemoResults results{};
  auto        start = std::chrono::steady_clock::now();
  // 1. The sample and the "patient": phantoms, or files given on the command line.
  const DemoInputs in = DemoPhantomsOrFiles(o, global, dir);
  results.times.emplace_back("phantoms / input", Seconds(start));

  // 2. The model, from the sample.
  start = std::chrono::steady_clock::now();
  auto generator = GeneratorType::New();
  generator->ApplyPreset(cartilage ? "cartilage" : "ventricle");
  generator->SetSegmentation(in.sampleSegmentation);
  if (in.sampleImage)
  {
    generator->SetIntensityImage(in.sampleImage);
  }
  generator->Update();
  itk::StableMassSpringModel::Pointer model = generator->GetOutput();
  itk::WriteStableMassSpringModel(model, dir + "model.vtp");
  results.times.emplace_back("model generation", Seconds(start));

  // 3. The segmentation of the patient: the model placed where it was in the sample, then adapted.
  start = std::chrono::steady_clock::now();
  auto registration = RegistrationType::New();
  registration->SetModel(model);
  registration->SetImage(in.patientImage);
  // The filter's defaults suit a patient of another size than the sample (size-invariant rest lengths); the model
  // finds its place in the patient by itself.
  registration->SetAutomaticPlacement(model->HasPlacementImage());
  registration->Update();
  MaskType::Pointer segmentation = registration->GetSegmentation();
  itk::WriteStableMassSpringModel(registration->GetOutputModel(), dir + "deformed-model.vtp");
  itk::SMSMWriteImage(segmentation.GetPointer(), dir + "segmentation.nii.gz");
  results.times.emplace_back("segmentation", Seconds(start));

  // 4. The simple method on the same image, and the evaluation.
  start = std::chrono::steady_clock::now();
  MaskType::Pointer otsu = itk::SMSMOtsuLargestComponent(in.patientImage, true);
  itk::SMSMWriteImage(otsu.GetPointer(), dir + "otsu.nii.gz");
  if (in.patientReference)
  {
    results.smsmMetrics = itk::ComputeSMSMSegmentationMetrics(in.patientReference, segmentation);
    results.otsuMetrics = itk::ComputeSMSMSegmentationMetrics(in.patientReference, otsu);
  }
  results.times.emplace_back("evaluation", Seconds(start));

  // 5. Pictures.
  if (!o.noPictures)
  {
    start = std::chrono::steady_clock::now();
    itk::SMSMRenderOptions slices;
    slices.width = 1200;
    slices.height = 420;
    slices.title = "green: SMSM segmentation, magenta: ground truth";
    itk::RenderSMSMSlices(in.patientImage, segmentation, in.patientReference, dir + "overlay.png", slices);
    std::string message;
    if (!RenderModelPicture(dir + "model.vtp", dir + "model.png", message))
    {
      results.pictures = "model picture skipped: " + message;
    }
    results.times.emplace_back("pictures", Seconds(start));
  }

  results.generator = generator;
  results.registration = registration;
  results.reference = in.patientReference.IsNotNull();
  itk::SMSMWriteFileContents(dir + "report.json", DemoReport(o, results), "the report");
  outputs.Commit();
  if (global.json)
  {
    std::ifstream report(o.output + "/report.json");
    smsm::Out(global, true) << report.rdbuf();
    return;
  }
  PrintDemoSummary(smsm::Out(global), o, results);
}
} // namespace

SMSM_REGISTER_COMMAND(5, [](CLI::App & app, const smsm::GlobalOptions & global) {
  auto       o = std::make_shared<DemoOptions>();
  CLI::App * sub = app.add_subcommand(
    "demo",
    "Run the whole method on a built-in example: make a sample and a different patient, generate the "
    "model, segment the patient, compare with Otsu");
  sub->add_option("-o,--output", o->output, "Output folder")->capture_default_str();
  sub->add_option("--case", o->kind, "Which example: ventricle (with a perfusion defect) or cartilage (with gaps)")
    ->check(CLI::IsMember({ "ventricle", "lv", "cartilage" }))
    ->capture_default_str();
  auto * size = sub->add_option("--size", o->size, "Phantom grid size (voxels per axis)")
                  ->transform(smsm::InRange(smsm::range::DemoSize));
  auto * spacing = sub->add_option("--spacing", o->spacing, "Phantom voxel spacing (mm)")
                     ->transform(smsm::InRange(smsm::range::Spacing));
  auto * seed = sub->add_option("--seed", o->seed, "Seed of the sample phantom (the patient uses seed + 6)")
                  ->transform(smsm::InRange(smsm::range::Seed));
  auto * patientImage = sub->add_option("--patient-image", o->patientImage, "... and segment this image");
  auto * sampleSegmentation =
    sub->add_option("--sample-segmentation", o->sampleSegmentation, "Use this sample segmentation instead")
      ->needs(patientImage)
      ->excludes(size)
      ->excludes(spacing)
      ->excludes(seed);
  patientImage->needs(sampleSegmentation);
  sub->add_option("--sample-image", o->sampleImage, "... and this sample image")->needs(sampleSegmentation);
  sub->add_option("--patient-reference", o->patientReference, "... and compare with this reference segmentation")
    ->needs(sampleSegmentation);
  sub->add_flag("--no-pictures", o->noPictures, "Do not render pictures");
  sub->callback([o, &global]() {
    DemoOptions options = *o;
    if (options.kind == "lv")
    {
      options.kind = "ventricle";
    }
    RunDemo(options, global);
  });
});
