/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkModelAssemblyFilter_h
#define itkModelAssemblyFilter_h

#include "itkProcessObject.h"
#include "itkStableMassSpringModel.h"

#include <vector>

namespace itk
{

/** \class ModelAssemblyFilter
 * \brief Assembles volumetric and surface submodels into one Stable Mass-Spring Model (paper section 5.4).
 *
 * Inputs are any number of models (SetInput(i, model) or AddInput(model)); all their groups, masses, springs
 * and faces are copied into the output, then the groups are linked while keeping the cross-linking local:
 *
 * - Adjacent volumetric groups are joined through their border sensors. A border sensor of group A with
 *   respect to group B is a sensor of A that is the closest sensor of A to at least one sensor of B. Each
 *   border sensor is connected to its closest sensor in the other group. Two groups are adjacent when their
 *   closest sensors are at most AdjacencyDistance apart; links longer than that distance are not made, so only
 *   the directly facing parts are joined.
 * - Each surface sensor is connected to the closest sensor of its volumetric group: the volumetric group made
 *   from the same region label (Group::sourceLabel), else the nearest volumetric group.
 *
 * Finally the rest shape is anchored (the current lengths and directions become the rest lengths and rest
 * directions) and the model is validated.
 *
 * Honours AbortGenerateData: checked at each progress step (every pair of groups, every surface group); the
 * filter then throws itk::ProcessAborted and releases its output.
 *
 * \par References
 * Dornheim J. et al., "Automatic Generation of Dynamic 3D Models for Medical Segmentation Tasks", SPIE Medical
 * Imaging 2006, section 5.4.
 *
 * \ingroup StableMassSpringModels
 */
class ModelAssemblyFilter : public ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ModelAssemblyFilter);

  using Self = ModelAssemblyFilter;
  using Superclass = ProcessObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  using ModelType = StableMassSpringModel;
  using TorsionFrame = ModelType::TorsionFrame;

  itkNewMacro(Self);
  itkTypeMacro(ModelAssemblyFilter, ProcessObject);

  /** Submodels to assemble. */
  using Superclass::SetInput;
  void
  SetInput(unsigned int index, const ModelType * model);
  void
  AddInput(const ModelType * model);
  const ModelType *
  GetInput(unsigned int index) const;

  /** The assembled model. */
  ModelType *
  GetOutput();

  /** Largest distance (mm) between the closest sensors of two volumetric groups for them to count as adjacent,
   * and the longest link made between them. 0 (default) = automatic: 2.5 times the larger of the two groups'
   * median nearest-neighbour spacings. */
  itkSetClampMacro(AdjacencyDistance, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(AdjacencyDistance, double);

  /** Stiffness of the links between two volumetric groups (default 1). */
  itkSetClampMacro(VolumetricLinkStiffness, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(VolumetricLinkStiffness, double);

  /** Stiffness of the links from surface sensors to their volumetric group (default 1). */
  itkSetClampMacro(SurfaceLinkStiffness, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(SurfaceLinkStiffness, double);

  /** Torsion reference frame stored in the assembled model (default: model). */
  itkSetEnumMacro(TorsionFrame, TorsionFrame);
  itkGetEnumMacro(TorsionFrame, TorsionFrame);

  /** After Update(): number of links made between volumetric groups, and from surface sensors. */
  itkGetConstMacro(NumberOfVolumetricLinks, SizeValueType);
  itkGetConstMacro(NumberOfSurfaceLinks, SizeValueType);

protected:
  ModelAssemblyFilter();
  ~ModelAssemblyFilter() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;
  void
  GenerateData() override;
  using Superclass::MakeOutput;
  DataObjectPointer MakeOutput(DataObjectPointerArraySizeType) override;

private:
  double        m_AdjacencyDistance{ 0.0 };
  double        m_VolumetricLinkStiffness{ 1.0 };
  double        m_SurfaceLinkStiffness{ 1.0 };
  TorsionFrame  m_TorsionFrame{ TorsionFrame::Model };
  SizeValueType m_NumberOfVolumetricLinks{ 0 };
  SizeValueType m_NumberOfSurfaceLinks{ 0 };
};

} // end namespace itk

#endif
