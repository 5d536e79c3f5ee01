/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMStructureSetSettings_h
#define itkSMSMStructureSetSettings_h

#include "itkImage.h"
#include "itkSMSMSettings.h"

#include <vector>

namespace itk
{

/** \class SMSMStructureSetSettings
 * \brief Which structures of a sample label image make a model of several structures (SMSMGenerateStructureSet), in
 * one table for C++, the smsm program (`smsm generate --labels 11,12,13`, `--all-labels --min-volume 20`) and the
 * Python package (`smsm.generate(labels=[11, 12, 13])`, `all_labels=True, min_volume=20`).
 *
 * Table() lists the settings with their defaults, ranges and documentation; the program's options, Python's keywords
 * and Documentation/Parameters.md are made from it. labels and all_labels exclude each other; min_volume applies with
 * all_labels. Labels() validates the settings and gives the labels: those given (at least two, each once), or with
 * all_labels every label of the label image of at least min_volume mm^3 (SMSMLabelsInImage), at least two. It throws
 * itk::InvalidArgumentError for settings out of range or contradicting each other, and itk::ExceptionObject when the
 * label image holds fewer than two labels of that volume.
 * \ingroup StableMassSpringModels */
class SMSMStructureSetSettings : public SMSMSettings
{
public:
  SMSMStructureSetSettings()
      : SMSMSettings(Table())
  {}

  static const std::vector<SMSMSetting> &
  Table();

  /** True when labels or all_labels is given: a model of several structures is asked for. */
  bool
  Requested() const;

  /** Throws itk::InvalidArgumentError for a value out of range, labels and all_labels together, min_volume without
   * all_labels, fewer than two labels or one given twice. */
  void
  ValidateSet() const;

  /** The labels of the set, ascending with all_labels, else as given; validates first. */
  std::vector<int>
  Labels(const Image<float, 3> * labelImage) const;
};

} // end namespace itk

#endif
