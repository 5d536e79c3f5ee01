/*=========================================================================
 *
 *  StableMassSpringModels: models of several structures in the Python package
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef smsmPythonStructures_h
#define smsmPythonStructures_h

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "itkMatrixOffsetTransformBase.h"
#include "itkSMSMStructureSet.h"
#include "itkSMSMStructureSetSegmentation.h"
#include "itkSMSMStructureSetSettings.h"

#include <sstream>
#include <string>
#include <vector>

namespace smsm
{
namespace python
{
/** The quality of one result as the package gives it (the keys of SegmentationResult.quality). */
inline pybind11::dict
QualityToPython(const itk::SMSMSegmentationQuality & quality)
{
  pybind11::dict assessed;
  assessed["score"] = quality.score;
  assessed["review"] = quality.review;
  assessed["review_threshold"] = itk::SMSMSegmentationQuality::ReviewThreshold;
  assessed["confident_contour_share"] = quality.confidentContourShare;
  assessed["strain"] = quality.strain;
  assessed["scale_change"] = quality.scaleChange;
  assessed["drift"] = quality.drift;
  assessed["anatomy_match"] = quality.anatomyMatch;
  assessed["model_fidelity"] =
    quality.modelFidelity >= 0.0 ? pybind11::object(pybind11::float_(quality.modelFidelity)) : pybind11::none();
  assessed["reasons"] = quality.reasons;
  return assessed;
}

/** An automatic placement as SegmentationResult.automatic_placement (None without one). */
inline pybind11::object
PlacementToPython(const itk::SMSMAutomaticPlacementResult & found)
{
  using MatrixOffsetType = itk::MatrixOffsetTransformBase<double, 3, 3>;
  const auto * linear = dynamic_cast<const MatrixOffsetType *>(found.transform.GetPointer());
  if (linear == nullptr)
  {
    return pybind11::none();
  }
  pybind11::array_t<double> matrix({ 4, 4 });
  auto                      m = matrix.mutable_unchecked<2>();
  for (unsigned int r = 0; r < 4; ++r)
  {
    for (unsigned int c = 0; c < 4; ++c)
    {
      m(r, c) = r == 3 ? (c == 3 ? 1.0 : 0.0) : (c == 3 ? linear->GetOffset()[r] : linear->GetMatrix()[r][c]);
    }
  }
  pybind11::dict automatic;
  automatic["transform"] = matrix;
  automatic["transform_class"] = std::string(found.transform->GetNameOfClass());
  automatic["mutual_information"] = -found.metric;
  automatic["rest_mutual_information"] = -found.restMetric;
  automatic["scale"] = found.scale;
  automatic["rotation_degrees"] = found.rotationDegrees;
  automatic["centre_shift_mm"] = found.centreShift;
  automatic["overlap"] = found.overlap;
  automatic["context_mutual_information"] = -found.contextMetric;
  automatic["trusted"] = found.trusted;
  automatic["fallback"] =
    found.fallback.empty() ? pybind11::object(pybind11::none()) : pybind11::object(pybind11::str(found.fallback));
  automatic["seconds"] = found.seconds;
  return std::move(automatic);
}

/** True for a keyword of generate that chooses the structures of a model of several (SMSMStructureSetSettings). */
inline bool
IsStructureSetSetting(const std::string & name)
{
  for (const itk::SMSMSetting & entry : itk::SMSMStructureSetSettings::Table())
  {
    if (entry.name == name)
    {
      return true;
    }
  }
  return false;
}

/** The summary of a generated set (generation_details["structures"]). */
inline pybind11::list
StructureSummariesToPython(const std::vector<itk::SMSMStructureSummary> & summaries)
{
  pybind11::list list;
  for (const auto & s : summaries)
  {
    pybind11::dict entry;
    entry["label"] = s.label;
    entry["volume_mm3"] = s.volume;
    entry["sensors"] = s.sensors;
    entry["springs"] = s.springs;
    entry["faces"] = s.faces;
    entry["contacts"] = s.contacts;
    entry["fidelity_dice"] = s.fidelity;
    entry["seconds"] = s.seconds;
    list.append(entry);
  }
  return list;
}

/** Everything of a set's segmentation but the label map and the deformed model, in the keys of a one-structure
 * result (the lowest structure's quality, the summed iterations) plus "structures": one dict per structure. */
inline void
StructureSetToPython(const itk::SMSMStructureSetResult & r, pybind11::dict & result)
{
  pybind11::list structures;
  pybind11::list warnings;
  unsigned int   iterations = 0;
  bool           converged = true;
  std::size_t    lowest = 0;
  for (std::size_t i = 0; i < r.structures.size(); ++i)
  {
    const auto &   s = r.structures[i];
    pybind11::dict entry;
    entry["label"] = s.label;
    entry["voxels"] = s.voxels;
    entry["iterations"] = s.iterations;
    entry["converged"] = s.converged;
    entry["status"] = s.status;
    entry["ceded_voxels"] = s.ceded;
    entry["contact_voxels"] = s.contactVoxels;
    entry["seconds"] = s.seconds;
    entry["quality"] = QualityToPython(s.quality);
    structures.append(entry);
    iterations += s.iterations;
    converged = converged && s.converged;
    lowest = s.quality.score < r.structures[lowest].quality.score ? i : lowest;
    std::istringstream lines(s.warnings);
    for (std::string line; std::getline(lines, line);)
    {
      if (!line.empty())
      {
        warnings.append(itk::SMSMStructureName(s.label) + ": " + line);
      }
    }
  }
  for (const std::string & w : r.placement.warnings)
  {
    warnings.append("Automatic placement of the set: " + w + ".");
  }
  result["structures"] = structures;
  result["iterations"] = iterations;
  result["converged"] = converged;
  result["status"] = std::string(converged ? "converged" : "not converged");
  result["quality"] = QualityToPython(r.structures[lowest].quality);
  result["seconds"] = r.seconds;
  result["max_displacement_mm"] = 0.0;
  result["contested_voxels"] = r.contestedVoxels;
  result["contact_voxels"] = r.contactVoxels;
  result["warnings"] = warnings;
}
} // namespace python
} // namespace smsm

#endif
