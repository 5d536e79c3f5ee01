/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMStructures_h
#define itkSMSMStructures_h

#include "itkStableMassSpringModel.h"

#include <string>

namespace itk
{
/** \brief The structures of a model of several structures (SMSMGenerateStructureSet): each sensor group carries its
 * structure's sample label (SensorGroup::structure). The first group of each structure keeps the structure's own
 * generation parameters under keys prefixed SMSMStructureParameterPrefix, and every group its contour profiles' scale
 * (SMSMStructureProfileScaleKey).
 * \ingroup StableMassSpringModels */
constexpr const char * SMSMStructureParameterPrefix = "structure.";
constexpr const char * SMSMStructureProfileScaleKey = "structure.profile_intensity_scale";

/** The sub-model of one structure of a model of several structures: its groups, masses, springs and faces, its own
 * generation parameters and profile scale, and the set's placement image; a model of one structure (its groups'
 * structure 0). Throws for a label not in the set. */
StableMassSpringModel::Pointer
SMSMExtractStructure(const StableMassSpringModel & set, int label);

/** For pictures: a copy of a model of several structures with one group per structure (named "label 12", a surface
 * group holding all the structure's masses and faces), so that colouring by group colours by structure. Not for
 * segmentation (its groups mix sensor kinds). A model of one structure is copied as it is. */
StableMassSpringModel::Pointer
SMSMGroupedByStructure(const StableMassSpringModel & model);

/** A short name of a structure for messages and tables: "label 12". */
std::string
SMSMStructureName(int label);
} // end namespace itk

#endif
