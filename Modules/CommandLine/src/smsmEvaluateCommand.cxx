/*=========================================================================
 *
 *  StableMassSpringModels: smsm evaluate
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmOptions.h"

#include "itkSMSMImageIO.h"
#include "itkSMSMSegmentationMetrics.h"

#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

namespace
{
using MaskType = itk::Image<unsigned char, 3>;

struct EvaluateOptions
{
  std::string   reference;
  std::string   segmentation;
  std::string   referenceSeries;
  std::string   segmentationSeries;
  double        label{ 0.0 };
  CLI::Option * labelOption{ nullptr };
};

std::string
MetricsJson(const itk::SMSMSegmentationMetrics & m, const std::string & indent)
{
  std::ostringstream out;
  out << indent << "\"dice\": " << smsm::JsonNumber(m.dice) << ",\n"
      << indent << "\"jaccard\": " << smsm::JsonNumber(m.jaccard) << ",\n"
      << indent << "\"hausdorff_mm\": " << smsm::JsonNumber(m.hausdorff) << ",\n"
      << indent << "\"hausdorff95_mm\": " << smsm::JsonNumber(m.hausdorff95) << ",\n"
      << indent << "\"mean_surface_distance_mm\": " << smsm::JsonNumber(m.meanSurfaceDistance) << ",\n"
      << indent << "\"reference_voxels\": " << m.referenceVoxels << ",\n"
      << indent << "\"segmentation_voxels\": " << m.segmentationVoxels << ",\n"
      << indent << "\"intersection_voxels\": " << m.intersectionVoxels;
  return out.str();
}

void
Evaluate(const EvaluateOptions & options, const smsm::GlobalOptions & global)
{
  using ImageType = itk::Image<float, 3>;
  const ImageType::Pointer reference =
    itk::SMSMReadImage<ImageType>(options.reference, options.referenceSeries, global.allowIrregularSlices);
  const ImageType::Pointer segmentation =
    itk::SMSMReadImage<ImageType>(options.segmentation, options.segmentationSeries, global.allowIrregularSlices);
  smsm::Verbose(global) << "reference " << options.reference << ": " << reference->GetLargestPossibleRegion().GetSize()
                        << " voxels of " << reference->GetSpacing() << " mm\n";
  const bool                     labelGiven = options.labelOption->count() > 0;
  const itk::SMSMLabelEvaluation evaluation = itk::SMSMEvaluateSegmentation(
    reference, segmentation, labelGiven ? options.label : std::numeric_limits<double>::quiet_NaN());
  const itk::SMSMSegmentationMetrics & m = evaluation.metrics;
  if (!global.quiet)
  {
    for (const std::string & warning : evaluation.warnings)
    {
      std::cerr << "smsm: warning: " << warning << std::endl;
    }
  }
  std::ostream & out = smsm::Out(global, global.json);
  if (global.json)
  {
    out << "{\n  \"reference\": " << smsm::JsonString(options.reference)
        << ",\n  \"segmentation\": " << smsm::JsonString(options.segmentation)
        << ",\n  \"label\": " << (labelGiven ? smsm::JsonNumber(options.label) : std::string("null")) << ",\n"
        << MetricsJson(m, "  ") << ",\n  \"per_label\": [";
    for (std::size_t i = 0; i < evaluation.perLabel.size(); ++i)
    {
      out << (i ? "," : "") << "\n    {\"label\": " << smsm::JsonNumber(evaluation.perLabel[i].first) << ",\n"
          << MetricsJson(evaluation.perLabel[i].second, "     ") << "}";
    }
    out << (evaluation.perLabel.empty() ? "" : "\n  ") << "],\n  \"warnings\": [";
    for (std::size_t i = 0; i < evaluation.warnings.size(); ++i)
    {
      out << (i ? ", " : "") << smsm::JsonString(evaluation.warnings[i]);
    }
    out << "]\n}\n";
    return;
  }
  if (labelGiven)
  {
    out << "Label                  " << options.label << "\n";
  }
  out << std::fixed << std::setprecision(4);
  out << "Dice                   " << m.dice << "\n";
  out << "Jaccard                " << m.jaccard << "\n";
  out << std::setprecision(3);
  out << "Hausdorff              " << m.hausdorff << " mm\n";
  out << "95% Hausdorff          " << m.hausdorff95 << " mm\n";
  out << "Mean surface distance  " << m.meanSurfaceDistance << " mm\n";
  out << "Voxels                 reference " << m.referenceVoxels << ", segmentation " << m.segmentationVoxels
      << ", both " << m.intersectionVoxels << "\n";
  if (m.referenceVoxels == 0 && m.segmentationVoxels == 0)
  {
    out << "(both are empty: they agree, Dice 1 and distances 0)\n";
  }
  else if (m.referenceVoxels == 0 || m.segmentationVoxels == 0)
  {
    out << "(the " << (m.referenceVoxels == 0 ? "reference" : "segmentation")
        << " is empty: there is no surface to measure distances to)\n";
  }
  if (!evaluation.perLabel.empty())
  {
    out << "Per label (both are label maps):\n"
        << "  label     Dice   95% Hausdorff (mm)  reference voxels  segmentation voxels\n";
    for (const auto & entry : evaluation.perLabel)
    {
      out << "  " << std::defaultfloat << std::setw(5) << entry.first << std::fixed << std::setprecision(4)
          << std::setw(9) << entry.second.dice << std::setprecision(3) << std::setw(20) << entry.second.hausdorff95
          << std::setw(18) << entry.second.referenceVoxels << std::setw(21) << entry.second.segmentationVoxels << "\n";
    }
  }
}
} // namespace

SMSM_REGISTER_COMMAND(50, [](CLI::App & app, const smsm::GlobalOptions & global) {
  auto       options = std::make_shared<EvaluateOptions>();
  CLI::App * sub = app.add_subcommand(
    "evaluate",
    "Compare a segmentation with a reference segmentation on the same grid: Dice, Jaccard, Hausdorff, 95% "
    "Hausdorff and mean surface distance (mm); non-zero voxels are object, or label N with --label, and every "
    "label of two label maps");
  sub->add_option("REFERENCE", options->reference, "Reference segmentation (any ITK image or a DICOM folder)")
    ->required();
  sub->add_option("SEGMENTATION", options->segmentation, "Segmentation to evaluate (same grid as the reference)")
    ->required();
  sub->add_option("--reference-series-uid", options->referenceSeries, "DICOM series of the reference folder");
  sub->add_option("--segmentation-series-uid", options->segmentationSeries, "DICOM series of the segmentation folder");
  options->labelOption =
    sub
      ->add_option("--label",
                   options->label,
                   "Compare label N of the reference (an atlas, a label map) with label N of the segmentation, or "
                   "with all of it when it is a binary mask")
      ->transform(smsm::InRange(smsm::range::Label));
  sub->callback([options, &global]() { Evaluate(*options, global); });
});
