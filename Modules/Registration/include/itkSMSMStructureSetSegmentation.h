/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMStructureSetSegmentation_h
#define itkSMSMStructureSetSegmentation_h

#include "itkImage.h"
#include "itkSMSMAutomaticPlacement.h"
#include "itkSMSMRegistrationFilter.h"
#include "itkSMSMSegmentationQuality.h"
#include "itkStableMassSpringModel.h"

#include <string>
#include <vector>

namespace itk
{
/** \brief Segments the structures of a model of several structures together: one label map out.
 *
 * 1. One placement for the set: with automatic placement, the set's placement image (the union of its structures in
 *    the sample, SMSMGenerateStructureSet) is registered to the image once, and every structure starts from that
 *    transform; otherwise every structure starts from the filter's initial transform, landmarks or rest position.
 * 2. Each structure adapts alone to its own evidence (its sub-model, SMSMExtractStructure, in the given filter with
 *    its settings), and is voxelised on the image's grid.
 * 3. Claims: a voxel inside several structures' surfaces goes to the one it lies deepest in (d_s(x), the distance
 *    from the voxel centre x to the nearest voxel centre outside the structure's voxelised surface), and at equal
 *    depth to the one whose intensities in this image it fits best (SMSMStructureClaim). So no voxel has two labels,
 *    and the result does not depend on the order of the structures.
 * 4. Contacts: where two surfaces met in the sample (a contact (a, b) between surface masses of structures A and B,
 *    at rest distance r_ab), they keep meeting unless the image shows a gap: when the deformed masses are at most
 *    r_ab apart (not drawn apart by the adaptation), the unclaimed voxels within h / 2 of the segment between them
 *    (h the image's largest spacing) go to the structure S of the nearer mass, unless the voxel's intensity I lies more
 *    than three robust standard deviations from the median intensity of S's voxels in this image (|I - m_S| > 3 s_S,
 *    s = 1.4826 times the median absolute deviation: a tissue that is not S lies there). The formulas are in
 *    Documentation/JointSegmentation.md.
 *
 * The filter's image and settings are used; its model input is replaced by each structure in turn, and its
 * automatic placement by the set's transform. An abort (AbortGenerateDataOn from an observer) stops the work with
 * itk::ProcessAborted. Throws for a model of one structure.
 *
 * \ingroup StableMassSpringModels
 */
using SMSMStructureFilterType = SMSMRegistrationFilter<Image<float, 3>, Image<unsigned char, 3>>;
/** The label map of a set: the sample's label values (1 to 65535), 0 outside every structure. */
using SMSMLabelMapType = Image<unsigned short, 3>;

/** The result of one structure of a set. */
struct SMSMStructureResult
{
  int                     label{ 0 };
  SMSMSegmentationQuality quality;
  unsigned int            iterations{ 0 };
  bool                    converged{ false };
  std::string             status;
  std::string             warnings;
  /** Voxels of its label in the label map, and inside its own deformed surface. */
  std::size_t voxels{ 0 };
  std::size_t claimed{ 0 };
  /** Voxels inside its surface that went to a neighbour it lies less deep in. */
  std::size_t ceded{ 0 };
  /** Voxels given to it by its contacts (step 4). */
  std::size_t contactVoxels{ 0 };
  double      seconds{ 0.0 };
};

struct SMSMStructureSetResult
{
  SMSMLabelMapType::Pointer        labels;
  StableMassSpringModel::Pointer   deformed;
  std::vector<SMSMStructureResult> structures;
  SMSMAutomaticPlacementResult     placement;
  bool                             automaticPlacement{ false };
  /** Voxels inside two or more deformed surfaces (each given to one structure). */
  std::size_t contestedVoxels{ 0 };
  std::size_t contactVoxels{ 0 };
  double      seconds{ 0.0 };
};

SMSMStructureSetResult
SMSMSegmentStructureSet(const StableMassSpringModel & set, SMSMStructureFilterType * filter);
} // end namespace itk

#endif
