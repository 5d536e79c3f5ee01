/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkStableMassSpringModelFileWriter_h
#define itkStableMassSpringModelFileWriter_h

#include "itkProcessObject.h"
#include "itkStableMassSpringModel.h"

#include <string>

namespace itk
{

/** \class StableMassSpringModelFileWriter
 * \brief Writes a StableMassSpringModel as a VTK XML PolyData file (.vtp) that opens in ParaView and
 * 3D Slicer.
 *
 * Masses are points, springs are lines, faces are triangles; every attribute is a named array (see
 * Documentation/ModelFileFormat.md), and the field data holds the format version, the sensor groups and
 * the generation parameters. Doubles are stored in binary, so a write/read round trip is exact.
 *
 * The file is written under a temporary name in the same folder and renamed when complete, so an
 * interrupted write never leaves a partial model file behind.
 *
 * \ingroup StableMassSpringModels
 */
class StableMassSpringModelFileWriter : public ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(StableMassSpringModelFileWriter);

  using Self = StableMassSpringModelFileWriter;
  using Superclass = ProcessObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  using ModelType = StableMassSpringModel;

  itkNewMacro(Self);
  itkTypeMacro(StableMassSpringModelFileWriter, ProcessObject);

  /** The model to write. */
  void
  SetInput(const ModelType * model);
  const ModelType *
  GetInput() const;

  /** Output file name; must end in .vtp. */
  itkSetStringMacro(FileName);
  itkGetStringMacro(FileName);

  /** Validate the model before writing (default on). */
  itkSetMacro(ValidateModel, bool);
  itkGetConstMacro(ValidateModel, bool);
  itkBooleanMacro(ValidateModel);

  /** Writes the file. */
  void
  Write();
  void
  Update() override
  {
    this->Write();
  }

protected:
  StableMassSpringModelFileWriter();
  ~StableMassSpringModelFileWriter() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;
  void
  GenerateData() override;

private:
  std::string m_FileName;
  bool        m_ValidateModel{ true };
};

/** Writes a model to a .vtp file (see StableMassSpringModelFileWriter). */
void
WriteStableMassSpringModel(const StableMassSpringModel * model, const std::string & fileName);

} // end namespace itk

#endif
