/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMStructures.h"

#include "itkMacro.h"

#include <algorithm>

namespace itk
{
namespace
{
using ModelType = StableMassSpringModel;
} // namespace

std::string
SMSMStructureName(int label)
{
  return "label " + std::to_string(label);
}

StableMassSpringModel::Pointer
SMSMGroupedByStructure(const StableMassSpringModel & model)
{
  auto grouped = StableMassSpringModel::New();
  grouped->DeepCopy(&model);
  const std::vector<int> labels = model.GetStructureLabels();
  if (labels.empty())
  {
    return grouped;
  }
  std::vector<ModelType::SensorGroup> groups;
  for (const int label : labels)
  {
    ModelType::SensorGroup group;
    group.name = SMSMStructureName(label);
    group.kind = ModelType::GroupKind::Surface;
    group.structure = label;
    groups.push_back(group);
  }
  const auto indexOf = [&](int label) {
    return static_cast<ModelType::GroupIndexType>(std::find(labels.begin(), labels.end(), label) - labels.begin());
  };
  for (ModelType::Mass & mass : grouped->GetMasses())
  {
    mass.group = indexOf(model.GetGroups()[mass.group].structure);
  }
  auto rebuilt = StableMassSpringModel::New();
  for (const auto & group : groups)
  {
    rebuilt->AddGroup(group);
  }
  for (const ModelType::Mass & mass : grouped->GetMasses())
  {
    rebuilt->AddMass(mass);
  }
  rebuilt->GetSprings() = model.GetSprings();
  rebuilt->GetFaces() = model.GetFaces();
  rebuilt->SetTorsionFrame(model.GetTorsionFrame());
  return rebuilt;
}

StableMassSpringModel::Pointer
SMSMExtractStructure(const StableMassSpringModel & set, int label)
{
  const std::vector<int> labels = set.GetStructureLabels();
  if (std::find(labels.begin(), labels.end(), label) == labels.end())
  {
    itkGenericExceptionMacro("The model has no structure of label " << label << ".");
  }
  auto                                   model = StableMassSpringModel::New();
  std::vector<ModelType::GroupIndexType> groupMap(set.GetNumberOfGroups(), ModelType::GroupIndexType(-1));
  std::vector<ModelType::MassIndexType>  massMap(set.GetNumberOfMasses(), ModelType::MassIndexType(-1));
  ModelType::ParameterMap                generation = set.GetGenerationParameters();
  generation.erase("generator.structures");
  ModelType::ProfileSettings profiles = set.GetProfileSettings();
  for (std::size_t g = 0; g < set.GetNumberOfGroups(); ++g)
  {
    ModelType::SensorGroup group = set.GetGroups()[g];
    if (group.structure != label)
    {
      continue;
    }
    for (auto it = group.parameters.begin(); it != group.parameters.end();)
    {
      if (it->first == SMSMStructureProfileScaleKey)
      {
        profiles.intensityScale = std::stod(it->second);
        it = group.parameters.erase(it);
      }
      else if (it->first.rfind(SMSMStructureParameterPrefix, 0) == 0)
      {
        generation[it->first.substr(std::string(SMSMStructureParameterPrefix).size())] = it->second;
        it = group.parameters.erase(it);
      }
      else
      {
        ++it;
      }
    }
    // The set names its groups after their structure ("label 12 object"); the structure alone has its own names.
    const std::string prefix = SMSMStructureName(label) + " ";
    if (group.name.rfind(prefix, 0) == 0)
    {
      group.name = group.name.substr(prefix.size());
    }
    group.structure = 0;
    groupMap[g] = model->AddGroup(group);
  }
  for (std::size_t i = 0; i < set.GetNumberOfMasses(); ++i)
  {
    ModelType::Mass mass = set.GetMasses()[i];
    if (groupMap[mass.group] == ModelType::GroupIndexType(-1))
    {
      continue;
    }
    mass.group = groupMap[mass.group];
    massMap[i] = model->AddMass(mass);
  }
  for (const ModelType::Spring & spring : set.GetSprings())
  {
    if (massMap[spring.first] != ModelType::MassIndexType(-1) && massMap[spring.second] != ModelType::MassIndexType(-1))
    {
      ModelType::Spring copy = spring;
      copy.first = massMap[spring.first];
      copy.second = massMap[spring.second];
      model->GetSprings().push_back(copy);
    }
  }
  for (const ModelType::Face & face : set.GetFaces())
  {
    if (massMap[face.a] != ModelType::MassIndexType(-1))
    {
      model->GetFaces().push_back({ massMap[face.a], massMap[face.b], massMap[face.c] });
    }
  }
  model->SetTorsionFrame(set.GetTorsionFrame());
  model->SetGenerationParameters(generation);
  if (profiles.IsEnabled())
  {
    model->SetProfileSettings(profiles);
  }
  if (set.HasPlacementImage())
  {
    model->SetPlacementImage(set.GetPlacementImage());
    if (set.HasPlacementContext())
    {
      model->SetPlacementContext(set.GetPlacementContext());
    }
  }
  model->Modified();
  return model;
}
} // end namespace itk
