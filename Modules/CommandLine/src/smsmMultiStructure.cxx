/*=========================================================================
 *
 *  StableMassSpringModels: models of several structures in the smsm program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmMultiStructure.h"

#include "itkSMSMSegmentationSettings.h"
#include "smsmOptions.h"

#include "itkIdentityTransform.h"
#include "itkSMSMImageIO.h"
#include "itkSMSMStructures.h"
#include "itkSMSMSurfaceFile.h"
#include "itkSMSMTransformFile.h"
#include "itkStableMassSpringModelFileWriter.h"

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

namespace smsm
{
namespace
{
using ModelType = itk::StableMassSpringModel;

/** Per structure of a set: its groups' counts, its contacts and the structures it touches. */
struct StructureCounts
{
  std::size_t                groups{ 0 };
  std::size_t                sensors{ 0 };
  std::size_t                springs{ 0 };
  std::size_t                faces{ 0 };
  std::size_t                contacts{ 0 };
  std::map<int, std::size_t> neighbours;
  std::string                fidelity;
};

std::map<int, StructureCounts>
CountStructures(const ModelType & model)
{
  std::map<int, StructureCounts> counts;
  const auto                     structureOf = [&](ModelType::MassIndexType i) {
    return model.GetGroups()[model.GetMasses()[i].group].structure;
  };
  for (const auto & group : model.GetGroups())
  {
    StructureCounts & c = counts[group.structure];
    ++c.groups;
    const auto fidelity =
      group.parameters.find(std::string(itk::SMSMStructureParameterPrefix) + "generator.fidelity_dice");
    if (fidelity != group.parameters.end())
    {
      c.fidelity = fidelity->second;
    }
  }
  for (const auto & mass : model.GetMasses())
  {
    ++counts[model.GetGroups()[mass.group].structure].sensors;
  }
  for (const auto & spring : model.GetSprings())
  {
    ++counts[structureOf(spring.first)].springs;
  }
  for (const auto & face : model.GetFaces())
  {
    ++counts[structureOf(face.a)].faces;
  }
  for (const auto & contact : model.GetContacts())
  {
    StructureCounts & c = counts[structureOf(contact.first)];
    ++c.contacts;
    ++c.neighbours[structureOf(contact.second)];
  }
  return counts;
}

std::string
NeighbourList(const StructureCounts & c)
{
  std::ostringstream text;
  bool               first = true;
  for (const auto & n : c.neighbours)
  {
    text << (first ? "" : ", ") << n.first << " (" << n.second << ")";
    first = false;
  }
  return first ? std::string("none") : text.str();
}
} // namespace

itk::SMSMStructureSetSettings
StructureSetOptions::Settings() const
{
  itk::SMSMStructureSetSettings settings;
  settingOptions->Store(settings);
  try
  {
    settings.ValidateSet();
  }
  catch (const itk::ExceptionObject & e)
  {
    throw CLI::ValidationError(WithOptionNames(e.GetDescription()));
  }
  return settings;
}

void
AddStructureSetOptions(CLI::App * generate, StructureSetOptions & options, CLI::Option * labelOption)
{
  options.settingOptions = std::make_unique<SettingOptions>(generate, itk::SMSMStructureSetSettings::Table());
  CLI::Option * labels = options.settingOptions->Option("labels");
  CLI::Option * all = options.settingOptions->Option("all_labels");
  options.settingOptions->Option("min_volume")->needs(all);
  if (labelOption != nullptr)
  {
    labels->excludes(labelOption);
    all->excludes(labelOption);
  }
}

void
GenerateStructureSet(itk::SMSMStructureGeneratorType * generator,
                     const StructureSetOptions &       options,
                     const StructureSetGeneration &    files,
                     OutputTransaction &               outputs,
                     const GlobalOptions &             global)
{
  if (!files.regionsFile.empty())
  {
    throw CLI::ValidationError("--regions",
                               "--regions writes the region image of one structure; leave it out with "
                               "--labels or --all-labels");
  }
  std::vector<int> labels;
  try
  {
    labels = options.Settings().Labels(generator->GetSegmentation());
  }
  catch (const CLI::Error &)
  {
    throw;
  }
  catch (const itk::ExceptionObject & e)
  {
    throw CommandError("the segmentation '" + files.segmentation + "': " + WithOptionNames(e.GetDescription()));
  }
  std::vector<itk::SMSMStructureSummary> summaries;
  ModelType::Pointer                     set;
  const auto                             start = std::chrono::steady_clock::now();
  try
  {
    set = itk::SMSMGenerateStructureSet(generator, labels, &summaries);
  }
  catch (const itk::ProcessAborted &)
  {
    if (Interrupted())
    {
      ThrowInterrupted("generate");
    }
    throw;
  }
  if (Interrupted())
  {
    ThrowInterrupted("generate");
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  set->SetGenerationParameter("generator.segmentation_file", files.segmentation);
  outputs.Write([&]() { itk::WriteStableMassSpringModel(set, files.modelFile); });
  outputs.Commit();

  const auto     stats = set->ComputeStatistics();
  std::ostream & out = Out(global, global.json);
  if (global.json)
  {
    out << "{\"model\": " << JsonString(files.output) << ", \"sensors\": " << stats.sensors
        << ", \"springs\": " << stats.springs << ", \"faces\": " << stats.faces
        << ", \"contacts\": " << set->GetContacts().size() << ", \"structures\": [";
    for (std::size_t s = 0; s < summaries.size(); ++s)
    {
      const auto & v = summaries[s];
      out << (s ? ", " : "") << "{\"label\": " << v.label << ", \"volume_mm3\": " << JsonNumber(v.volume)
          << ", \"sensors\": " << v.sensors << ", \"springs\": " << v.springs << ", \"faces\": " << v.faces
          << ", \"contacts\": " << v.contacts << ", \"fidelity_dice\": " << JsonNumber(v.fidelity)
          << ", \"seconds\": " << JsonNumber(v.seconds) << "}";
    }
    out << "], \"seconds\": {\"read\": " << JsonNumber(files.readSeconds)
        << ", \"total\": " << JsonNumber(files.readSeconds + seconds) << "}}" << std::endl;
    return;
  }
  out << "model " << files.output << ": " << summaries.size() << " structures, " << stats.sensors << " sensors, "
      << stats.springs << " springs, " << stats.faces << " faces, " << set->GetContacts().size()
      << " contacts between structures\n";
  for (const auto & v : summaries)
  {
    out << "  label " << std::setw(5) << v.label << ": " << std::fixed << std::setprecision(0) << std::setw(8)
        << v.volume << " mm^3, " << std::setw(5) << v.sensors << " sensors " << std::setw(5) << v.springs << " springs "
        << std::setw(5) << v.faces << " faces " << std::setw(5) << v.contacts << " contacts, fidelity "
        << std::setprecision(3) << v.fidelity << std::defaultfloat << "\n";
  }
  out << "time (s): read " << std::setprecision(3) << files.readSeconds << ", generation " << seconds << std::endl;
}

void
SegmentStructureSet(const ModelType &                set,
                    itk::SMSMStructureFilterType *   filter,
                    const StructureSetSegmentation & files,
                    OutputTransaction &              outputs,
                    const GlobalOptions &            global)
{
  if (!files.reportFile.empty())
  {
    throw CLI::ValidationError("--report",
                               "--report shows one structure; for a model of several structures, "
                               "leave it out (the JSON summary lists every structure)");
  }
  itk::SMSMStructureSetResult result;
  try
  {
    result = itk::SMSMSegmentStructureSet(set, filter);
  }
  catch (const itk::ProcessAborted &)
  {
    if (Interrupted())
    {
      ThrowInterrupted("segment");
    }
    throw;
  }
  if (Interrupted())
  {
    ThrowInterrupted("segment");
  }
  const std::size_t voxels = itk::SMSMSegmentationSettings::CheckSegmentationNotEmpty(
    result.labels.GetPointer(), "The segmentation for '" + Printable(files.output, 200) + "'");
  outputs.Write([&]() {
    itk::SMSMWriteImage(result.labels.GetPointer(), files.segmentationFile);
    if (!files.modelFile.empty())
    {
      itk::WriteStableMassSpringModel(result.deformed, files.modelFile);
    }
    if (!files.surfaceFile.empty())
    {
      itk::SMSMWriteSurface(
        *result.deformed, files.surfaceFile, itk::SMSMCoordinatesFromString(files.surfaceCoordinates));
    }
    if (!files.transformFile.empty())
    {
      itk::SMSMStructureFilterType::TransformType::ConstPointer transform = result.placement.transform.GetPointer();
      if (transform.IsNull())
      {
        transform = filter->GetInitialTransform();
      }
      if (transform.IsNull())
      {
        transform = itk::IdentityTransform<double, 3>::New().GetPointer();
      }
      itk::SMSMWriteTransformFile(transform, files.transformFile);
    }
  });
  outputs.Commit();

  const auto & spacing = result.labels->GetSpacing();
  const double voxel = spacing[0] * spacing[1] * spacing[2];
  double       lowest = 1.0;
  for (const auto & s : result.structures)
  {
    lowest = std::min(lowest, s.quality.score);
  }
  std::vector<std::string> warnings;
  for (const std::string & w : result.placement.warnings)
  {
    warnings.push_back("Automatic placement of the set: " + w + ".");
  }
  for (const auto & s : result.structures)
  {
    std::istringstream lines(s.warnings);
    for (std::string line; std::getline(lines, line);)
    {
      if (!line.empty())
      {
        warnings.push_back(itk::SMSMStructureName(s.label) + ": " + line);
      }
    }
  }
  std::ostream & out = Out(global, global.json);
  if (global.json)
  {
    const auto fileOrNull = [](const std::string & file) {
      return file.empty() ? std::string("null") : JsonString(file);
    };
    out << "{\n  \"segmentation\": " << JsonString(files.output)
        << ",\n  \"output_model\": " << fileOrNull(files.outputModel)
        << ",\n  \"placement\": " << JsonString(files.placement);
    if (result.placement.transform)
    {
      const auto & p = result.placement;
      out << ",\n  \"automatic_placement\": {\"transform\": " << JsonString(p.transform->GetNameOfClass())
          << ", \"mutual_information\": " << JsonNumber(-p.metric) << ", \"scale\": " << JsonNumber(p.scale)
          << ", \"rotation_degrees\": " << JsonNumber(p.rotationDegrees)
          << ", \"centre_shift_mm\": " << JsonNumber(p.centreShift)
          << ", \"trusted\": " << (p.trusted ? "true" : "false") << ", \"seconds\": " << JsonNumber(p.seconds) << "}";
    }
    out << ",\n  \"structures\": [";
    for (std::size_t i = 0; i < result.structures.size(); ++i)
    {
      const auto & s = result.structures[i];
      out << (i ? ",\n    " : "\n    ") << "{\"label\": " << s.label << ", \"voxels\": " << s.voxels
          << ", \"volume_mm3\": " << JsonNumber(s.voxels * voxel) << ", \"iterations\": " << s.iterations
          << ", \"converged\": " << (s.converged ? "true" : "false") << ", \"status\": " << JsonString(s.status)
          << ", \"ceded_voxels\": " << s.ceded << ", \"contact_voxels\": " << s.contactVoxels
          << ", \"seconds\": " << JsonNumber(s.seconds) << ", \"quality\": {\"score\": " << JsonNumber(s.quality.score)
          << ", \"review\": " << (s.quality.review ? "true" : "false") << ", \"reasons\": [";
      for (std::size_t r = 0; r < s.quality.reasons.size(); ++r)
      {
        out << (r ? ", " : "") << JsonString(s.quality.reasons[r]);
      }
      out << "]}}";
    }
    out << "\n  ],\n  \"quality\": {\"score\": " << JsonNumber(lowest)
        << ", \"review\": " << (lowest < itk::SMSMSegmentationQuality::ReviewThreshold ? "true" : "false")
        << ", \"review_threshold\": " << JsonNumber(itk::SMSMSegmentationQuality::ReviewThreshold)
        << "},\n  \"contested_voxels\": " << result.contestedVoxels
        << ",\n  \"contact_voxels\": " << result.contactVoxels << ",\n  \"segmented_voxels\": " << voxels
        << ",\n  \"segmented_volume_mm3\": " << JsonNumber(voxels * voxel)
        << ",\n  \"seconds\": " << JsonNumber(result.seconds) << ",\n  \"warnings\": [";
    for (std::size_t w = 0; w < warnings.size(); ++w)
    {
      out << (w ? ", " : "") << JsonString(warnings[w]);
    }
    out << "]\n}\n";
    return;
  }
  out << "segmentation " << files.output << ": " << result.structures.size() << " structures, " << voxels << " voxels, "
      << result.contestedVoxels << " voxels inside two surfaces (each given to one), " << result.contactVoxels
      << " given by contacts; " << std::fixed << std::setprecision(2) << result.seconds << " s\n";
  for (const auto & s : result.structures)
  {
    out << "  label " << std::setw(5) << s.label << ": " << std::setw(7) << s.voxels << " voxels, "
        << std::setprecision(0) << std::setw(7) << s.voxels * voxel << " mm^3, " << std::setw(4) << s.iterations
        << " iterations" << (s.converged ? "" : " (cap)") << ", quality " << std::setprecision(2) << s.quality.score
        << (s.quality.review ? " (review)" : "") << "\n";
  }
  out << std::defaultfloat;
  for (const std::string & w : warnings)
  {
    std::cerr << "smsm: warning: " << Printable(w, 400) << "\n";
  }
  out << std::flush;
}

void
PrintStructures(const ModelType & model, std::ostream & out, bool json)
{
  if (!model.HasStructures())
  {
    return;
  }
  const auto counts = CountStructures(model);
  if (json)
  {
    out << "  \"structures\": [";
    bool first = true;
    for (const int label : model.GetStructureLabels())
    {
      const StructureCounts & c = counts.at(label);
      out << (first ? "\n    " : ",\n    ") << "{\"label\": " << label << ", \"groups\": " << c.groups
          << ", \"sensors\": " << c.sensors << ", \"springs\": " << c.springs << ", \"faces\": " << c.faces
          << ", \"contacts\": " << c.contacts << ", \"fidelity_dice\": "
          << (c.fidelity.empty() ? std::string("null") : JsonNumber(std::strtod(c.fidelity.c_str(), nullptr)))
          << ", \"touches\": {";
      bool firstNeighbour = true;
      for (const auto & n : c.neighbours)
      {
        out << (firstNeighbour ? "" : ", ") << "\"" << n.first << "\": " << n.second;
        firstNeighbour = false;
      }
      out << "}}";
      first = false;
    }
    out << "\n  ],\n  \"contacts\": " << model.GetContacts().size() << ",\n";
    return;
  }
  out << "  structures: " << model.GetStructureLabels().size() << " (sample labels), " << model.GetContacts().size()
      << " contacts between them\n";
  for (const int label : model.GetStructureLabels())
  {
    const StructureCounts & c = counts.at(label);
    out << "  structure " << label << ": " << c.groups << " groups, sensors " << c.sensors << ", springs " << c.springs
        << ", faces " << c.faces << ", contacts " << c.contacts << (c.fidelity.empty() ? "" : ", fidelity ")
        << c.fidelity.substr(0, 5) << "; touches " << NeighbourList(c) << "\n";
  }
}
itk::Image<unsigned char, 3>::Pointer
ReadSegmentationForSlices(const std::string & path, const GlobalOptions & global, std::vector<std::string> & names)
{
  using FloatImageType = itk::Image<float, 3>;
  using MaskType = itk::Image<unsigned char, 3>;
  FloatImageType::Pointer        image = itk::SMSMReadImage<FloatImageType>(path, "", global.allowIrregularSlices);
  const std::size_t              n = image->GetLargestPossibleRegion().GetNumberOfPixels();
  const float *                  values = image->GetBufferPointer();
  std::map<float, unsigned char> index;
  for (std::size_t i = 0; i < n && index.size() <= 255; ++i)
  {
    if (values[i] != 0.0f)
    {
      index.emplace(values[i], 0);
    }
  }
  const bool labelMap = index.size() >= 2 && index.size() <= 255;
  names.clear();
  unsigned char next = 1;
  for (auto & entry : index)
  {
    entry.second = labelMap ? next++ : 1;
    if (labelMap)
    {
      std::ostringstream name;
      name << "label " << entry.first;
      names.push_back(name.str());
    }
  }
  auto mask = MaskType::New();
  mask->CopyInformation(image);
  mask->SetRegions(image->GetLargestPossibleRegion());
  mask->Allocate();
  for (std::size_t i = 0; i < n; ++i)
  {
    mask->GetBufferPointer()[i] = values[i] == 0.0f ? 0 : (labelMap ? index.at(values[i]) : 1);
  }
  return mask;
}
} // namespace smsm
