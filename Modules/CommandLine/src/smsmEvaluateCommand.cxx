/*=========================================================================
 *
 *  StableMassSpringModels: smsm evaluate
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"

#include "itkSMSMImageIO.h"
#include "itkSMSMSegmentationMetrics.h"

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace
{
using MaskType = itk::Image<unsigned char, 3>;

struct EvaluateOptions
{
  std::string reference;
  std::string segmentation;
  std::string referenceSeries;
  std::string segmentationSeries;
  bool        json{ false };
};

/** Reads any image (label or binary, any pixel type) and marks its non-zero voxels. */
MaskType::Pointer
ReadMask(const std::string & path, const std::string & series, const smsm::GlobalOptions & global)
{
  return itk::SMSMNonZeroMask(itk::SMSMReadImage<itk::Image<float, 3>>(path, series, global.allowIrregularSlices));
}

void
Evaluate(const EvaluateOptions & options, const smsm::GlobalOptions & global)
{
  MaskType::Pointer reference = ReadMask(options.reference, options.referenceSeries, global);
  MaskType::Pointer segmentation = ReadMask(options.segmentation, options.segmentationSeries, global);
  smsm::Verbose(global) << "reference " << options.reference << ": " << reference->GetLargestPossibleRegion().GetSize()
                        << " voxels of " << reference->GetSpacing() << " mm\n";
  const itk::SMSMSegmentationMetrics m = itk::ComputeSMSMSegmentationMetrics(reference, segmentation);
  std::ostream &                     out = smsm::Out(global, options.json);
  if (options.json)
  {
    out << "{\n  \"reference\": " << smsm::JsonString(options.reference)
        << ",\n  \"segmentation\": " << smsm::JsonString(options.segmentation)
        << ",\n  \"dice\": " << smsm::JsonNumber(m.dice) << ",\n  \"jaccard\": " << smsm::JsonNumber(m.jaccard)
        << ",\n  \"hausdorff_mm\": " << smsm::JsonNumber(m.hausdorff)
        << ",\n  \"hausdorff95_mm\": " << smsm::JsonNumber(m.hausdorff95)
        << ",\n  \"mean_surface_distance_mm\": " << smsm::JsonNumber(m.meanSurfaceDistance)
        << ",\n  \"reference_voxels\": " << m.referenceVoxels
        << ",\n  \"segmentation_voxels\": " << m.segmentationVoxels
        << ",\n  \"intersection_voxels\": " << m.intersectionVoxels << "\n}\n";
    return;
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
}
} // namespace

SMSM_REGISTER_COMMAND(50, [](CLI::App & app, const smsm::GlobalOptions & global) {
  auto       options = std::make_shared<EvaluateOptions>();
  CLI::App * sub = app.add_subcommand(
    "evaluate",
    "Compare a segmentation with a reference segmentation on the same grid: Dice, Jaccard, Hausdorff, 95% "
    "Hausdorff and mean surface distance (mm); non-zero voxels are object");
  sub->add_option("REFERENCE", options->reference, "Reference segmentation (any ITK image or a DICOM folder)")
    ->required();
  sub->add_option("SEGMENTATION", options->segmentation, "Segmentation to evaluate (same grid as the reference)")
    ->required();
  sub->add_option("--reference-series-uid", options->referenceSeries, "DICOM series of the reference folder");
  sub->add_option("--segmentation-series-uid", options->segmentationSeries, "DICOM series of the segmentation folder");
  sub->add_flag("--json", options->json, "Print the measures as JSON (infinite distances as null)");
  sub->callback([options, &global]() { Evaluate(*options, global); });
});
