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
  // One row per setting (SMSMSetting::ParseTable): name | kind | default | default text | unit | setter | excludes |
  // documentation.
  static const std::vector<SMSMSetting> table = SMSMSetting::ParseTable(R"(
labels | list [1, 65535] whole | | one structure | | SMSMGenerateStructureSet | all_labels | Label values of several
  structures of a label image (at least two): one model of them all
all_labels | flag | off | | | SMSMLabelsInImage | labels | Every label of the label image of at least the minimum
  volume: one model of them all
min_volume | number [0, 1e12] | 0 | | mm³ | SMSMLabelsInImage | | With every label: leave out labels smaller than this
)");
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
