/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMStructureSetSettings.h"

#include "itkSMSMStructureSet.h"

#include <algorithm>

namespace itk
{
namespace
{
[[noreturn]] void
ThrowInvalid(const std::string & message)
{
  throw InvalidArgumentError(__FILE__, __LINE__, message, "SMSMStructureSetSettings");
}
} // namespace

const std::vector<SMSMSetting> &
SMSMStructureSetSettings::Table()
{
  using K = SMSMSetting::Kind;
  namespace r = SMSMRange;
  const SMSMNumberRange                 label{ 1, 65535, false, true };
  const SMSMNumberRange                 none{ 0, 0, false, false };
  static const std::vector<SMSMSetting> table = {
    { "labels",
      K::List,
      label,
      {},
      "",
      "one structure",
      "",
      "Label values of several structures of a label image (at least two): one model of them all",
      "SMSMGenerateStructureSet",
      { "all_labels" } },
    { "all_labels",
      K::Flag,
      none,
      {},
      "off",
      "",
      "",
      "Every label of the label image of at least the minimum volume: one model of them all",
      "SMSMLabelsInImage",
      { "labels" } },
    { "min_volume",
      K::Number,
      r::MinimumComponent,
      {},
      "0",
      "",
      "mm³",
      "With every label: leave out labels smaller than this",
      "SMSMLabelsInImage",
      {} },
  };
  return table;
}

bool
SMSMStructureSetSettings::Requested() const
{
  return this->IsSet("labels") || this->GetFlag("all_labels");
}

void
SMSMStructureSetSettings::ValidateSet() const
{
  this->Validate();
  if (this->IsSet("min_volume") && !this->GetFlag("all_labels"))
  {
    ThrowInvalid(this->Describe("min_volume") + " applies with all_labels; give all_labels too, or leave it out");
  }
  const std::vector<double> labels = this->GetList("labels");
  if (this->IsSet("labels") && labels.size() < 2)
  {
    ThrowInvalid(this->Describe("labels") +
                 ": a model of several structures needs at least two labels; for one structure give label");
  }
  for (std::size_t i = 0; i < labels.size(); ++i)
  {
    if (std::count(labels.begin(), labels.end(), labels[i]) > 1)
    {
      ThrowInvalid(this->Describe("labels") + ": the label " + SMSMSettingNumber(labels[i]) +
                   " is given twice; give each structure once");
    }
  }
}

std::vector<int>
SMSMStructureSetSettings::Labels(const Image<float, 3> * labelImage) const
{
  this->ValidateSet();
  std::vector<int> labels;
  if (!this->GetFlag("all_labels"))
  {
    for (const double v : this->GetList("labels"))
    {
      labels.push_back(static_cast<int>(v));
    }
    return labels;
  }
  const double minimum = this->GetNumber("min_volume");
  labels = SMSMLabelsInImage(labelImage, minimum);
  if (labels.size() < 2)
  {
    itkGenericExceptionMacro("all_labels: the label image has "
                             << labels.size() << " label(s) of at least " << SMSMSettingNumber(minimum)
                             << " mm³; a model of several structures needs two: lower min_volume, or generate one "
                                "structure with label.");
  }
  return labels;
}

} // end namespace itk
