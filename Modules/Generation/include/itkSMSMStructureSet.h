/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMStructureSet_h
#define itkSMSMStructureSet_h

#include "itkImage.h"
#include "itkSMSMStructures.h"
#include "itkStableMassSpringModel.h"
#include "itkStableMassSpringModelGenerator.h"

#include <string>
#include <vector>

namespace itk
{
/** \brief A model of several structures: one sub-model per label of a sample label image, in one
 * StableMassSpringModel.
 *
 * Each structure is a complete sub-model (its regions, sensors, springs and surface), generated alone from its label
 * with the same generator settings. In the assembled model every sensor group carries its structure's sample label
 * value (SensorGroup::structure), and the model keeps what the sample shows of the neighbours: a contact for every
 * surface mass of a structure that lies within one voxel of another structure of the set (a voxel of that structure
 * in the 3 x 3 x 3 neighbourhood of the sample voxel holding the mass), paired with the nearest surface mass of that
 * structure. The placement image (and its wide copy) is the union's: the sample around all structures with the union
 * as its mask, so that one automatic placement places the whole set.
 *
 * Model files of several structures have format version 5 (Documentation/ModelFileFormat.md).
 *
 * \ingroup StableMassSpringModels
 */
using SMSMStructureGeneratorType = StableMassSpringModelGenerator<Image<float, 3>, Image<float, 3>>;

/** What the generation of one structure of a set gives. */
struct SMSMStructureSummary
{
  int         label{ 0 };
  double      volume{ 0.0 }; // mm^3 in the sample
  std::size_t sensors{ 0 };
  std::size_t springs{ 0 };
  std::size_t faces{ 0 };
  std::size_t contacts{ 0 }; // its surface masses that touch another structure in the sample
  double      fidelity{ -1.0 };
  double      seconds{ 0.0 };
};

/** The labels of a label image whose volume is at least minimumVolume mm^3, ascending. Throws for a label that is not
 * a whole number in 1 to 65535 (a label map is expected, not an intensity image). */
std::vector<int>
SMSMLabelsInImage(const Image<float, 3> * labels, double minimumVolume);

/** Generates a model of several structures: for each label, the given generator (configured: its segmentation is
 * the sample label image, optionally with its intensity image, and every setting but the object label) makes the
 * structure's sub-model; then SMSMAssembleStructureSet joins them. A placement image is stored when the generator
 * would store one. Throws for fewer than two labels, a label absent from the segmentation, or a structure the
 * generator refuses (naming the label). */
StableMassSpringModel::Pointer
SMSMGenerateStructureSet(SMSMStructureGeneratorType *        generator,
                         const std::vector<int> &            labels,
                         std::vector<SMSMStructureSummary> * summaries = nullptr);

/** Joins one model per structure (models[s] generated from label labels[s] of sampleLabels) into a model of several
 * structures, with the contacts the sample shows and, when withPlacementImage, the union's placement image from
 * sampleImage (null: from the union's mask). */
StableMassSpringModel::Pointer
SMSMAssembleStructureSet(const std::vector<StableMassSpringModel::Pointer> & models,
                         const std::vector<int> &                            labels,
                         const Image<float, 3> *                             sampleLabels,
                         const Image<float, 3> *                             sampleImage,
                         bool                                                withPlacementImage);

} // end namespace itk

#endif
