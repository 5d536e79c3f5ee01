/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkStableMassSpringModelFileReader_h
#define itkStableMassSpringModelFileReader_h

#include "itkProcessObject.h"
#include "itkStableMassSpringModel.h"

#include <cstdint>
#include <string>

namespace itk
{

/** \class StableMassSpringModelFileReader
 * \brief Reads a StableMassSpringModel from a VTK XML PolyData file (.vtp) written by
 * StableMassSpringModelFileWriter.
 *
 * It reads the subset of VTK XML PolyData that the writer writes (inline binary, zlib-compressed arrays; see
 * Documentation/ModelFileFormat.md) with its own bounded parser, not with VTK's. A file outside that subset
 * (for example re-saved by ParaView in another encoding), a missing, truncated or corrupt file, a foreign .vtp
 * (a plain surface without the model's arrays), a file from a newer format version, or a file whose springs
 * or faces reference missing masses gives an itk::ExceptionObject that says what is wrong and what to do.
 *
 * Memory is bounded by the model's own counts and the file's size before anything is allocated: a numeric array
 * must hold exactly its count of values; a string array at most 64 KiB per string; no more sensor groups than
 * masses; a placement image at most 2^21 voxels (the generator makes at most 41^3); no compressed block may declare
 * more than zlib can inflate from its compressed size (1032 times), and the decompressed data grows only as zlib
 * produces it. So a header that declares more than its data holds fails without costing memory.
 *
 * \ingroup StableMassSpringModels
 */
class StableMassSpringModelFileReader : public ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(StableMassSpringModelFileReader);

  using Self = StableMassSpringModelFileReader;
  using Superclass = ProcessObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  using ModelType = StableMassSpringModel;

  itkNewMacro(Self);
  itkTypeMacro(StableMassSpringModelFileReader, ProcessObject);

  /** The newest file format version this reader understands. */
  static constexpr int FormatVersion = 5;

  itkSetStringMacro(FileName);
  itkGetStringMacro(FileName);

  ModelType *
  GetOutput();

protected:
  StableMassSpringModelFileReader();
  ~StableMassSpringModelFileReader() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;
  void
  GenerateData() override;
  using Superclass::MakeOutput;
  DataObjectPointer MakeOutput(DataObjectPointerArraySizeType) override;

private:
  std::string m_FileName;
};

/** The largest model file read (1 GiB): a model within the limits of the format (1,000,000 masses and faces,
 * a placement image) is far smaller. */
constexpr std::uintmax_t SMSMMaximumModelFileBytes = std::uintmax_t{ 1 } << 30;

/** Reads a model from a .vtp file (see StableMassSpringModelFileReader). Refuses, naming the file, a path that
 * is not a regular file (a FIFO blocks, /dev/zero never ends; symbolic links are followed) and a file larger
 * than SMSMMaximumModelFileBytes. */
StableMassSpringModel::Pointer
ReadStableMassSpringModel(const std::string & fileName);

/** Parses a model from the text of a .vtp file held in memory (used by the fuzzing target). */
StableMassSpringModel::Pointer
ParseStableMassSpringModel(const std::string & fileContents, const std::string & sourceName = "<memory>");

} // end namespace itk

#endif
