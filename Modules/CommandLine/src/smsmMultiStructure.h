/*=========================================================================
 *
 *  StableMassSpringModels: models of several structures in the smsm program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef smsmMultiStructure_h
#define smsmMultiStructure_h

#include "smsmCommand.h"
#include "smsmOutputs.h"
#include "smsmSettingOptions.h"

#include "itkSMSMStructureSet.h"
#include "itkSMSMStructureSetSegmentation.h"
#include "itkSMSMStructureSetSettings.h"

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace smsm
{
/** generate's options for a model of several structures, made from itk::SMSMStructureSetSettings::Table():
 * --labels L1,L2,... or --all-labels [--min-volume V]. */
struct StructureSetOptions
{
  std::unique_ptr<SettingOptions> settingOptions;
  /** The settings given on the command line (contradictions are usage errors). */
  itk::SMSMStructureSetSettings
  Settings() const;
  bool
  Requested() const
  {
    return this->Settings().Requested();
  }
};

/** Adds the options of itk::SMSMStructureSetSettings::Table() to `generate` (--labels and --all-labels exclude
 * labelOption, the one-structure --label). */
void
AddStructureSetOptions(CLI::App * generate, StructureSetOptions & options, CLI::Option * labelOption);

/** What `generate` hands over for a model of several structures. */
struct StructureSetGeneration
{
  std::string segmentation; // the user's names, for messages and the output
  std::string output;
  std::string modelFile; // the temporary name of the output transaction
  std::string regionsFile;
  double      readSeconds{ 0.0 };
};

/** Generates the set with the configured generator (its segmentation the label image), writes it in `outputs` and
 * prints the summary (text or JSON). */
void
GenerateStructureSet(itk::SMSMStructureGeneratorType * generator,
                     const StructureSetOptions &       options,
                     const StructureSetGeneration &    files,
                     OutputTransaction &               outputs,
                     const GlobalOptions &             global);

/** What `segment` hands over for a model of several structures. */
struct StructureSetSegmentation
{
  std::string model; // the user's names
  std::string output;
  std::string outputModel;
  std::string placement;
  std::string segmentationFile; // temporary names of the output transaction
  std::string modelFile;
  std::string surfaceFile;
  std::string surfaceCoordinates;
  std::string transformFile;
  std::string reportFile;
};

/** Segments the set with the configured filter (image, settings, placement), writes the label map and the other
 * outputs in `outputs`, and prints the summary (text, or JSON with one entry per structure). */
void
SegmentStructureSet(const itk::StableMassSpringModel & set,
                    itk::SMSMStructureFilterType *     filter,
                    const StructureSetSegmentation &   files,
                    OutputTransaction &                outputs,
                    const GlobalOptions &              global);

/** The structures of a model for `info`: text lines, or a JSON member ("structures": [...], with a trailing comma
 * and newline). Nothing for a model of one structure. */
void
PrintStructures(const itk::StableMassSpringModel & model, std::ostream & out, bool json);
/** render-slices' segmentation: a binary mask as 0/1, a label map of 2 to 255 values as indices 1, 2, ... in the
 * order of the values, with `names` ("label 11", ...) set for the legend; more values than 255 as a binary mask. */
itk::Image<unsigned char, 3>::Pointer
ReadSegmentationForSlices(const std::string & path, const GlobalOptions & global, std::vector<std::string> & names);
} // namespace smsm

#endif
