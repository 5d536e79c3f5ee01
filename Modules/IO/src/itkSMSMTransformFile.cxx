/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMTransformFile.h"

#include "itkHDF5TransformIOFactory.h"
#include "itkMatlabTransformIOFactory.h"
#include "itkSMSMFileWrite.h"
#include "itkSMSMTransformFileCheck.h"
#include "itkTransformFactoryBase.h"
#include "itkTransformFileReader.h"
#include "itkTransformFileWriter.h"
#include "itkTxtTransformIOFactory.h"
#include "itksys/SystemTools.hxx"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <sstream>

namespace itk
{

namespace
{
/** A program that does not link ITK's factory registration (a standalone build) finds no transform IO without
 * this; registering twice is harmless but done once. */
void
RegisterTransformIO()
{
  static const bool registered = []() {
    TransformFactoryBase::RegisterDefaultTransforms();
    TxtTransformIOFactory::RegisterOneFactory();
    MatlabTransformIOFactory::RegisterOneFactory();
    HDF5TransformIOFactory::RegisterOneFactory();
    return true;
  }();
  (void)registered;
}
} // namespace

Transform<double, 3, 3>::ConstPointer
SMSMReadTransformFile(const std::string & fileName)
{
  RegisterTransformIO();
  if (!itksys::SystemTools::FileExists(fileName, true))
  {
    itkGenericExceptionMacro("Cannot read transform file '" << fileName << "': " << SMSMUnreadableFileReason(fileName)
                                                            << ".");
  }
  {
    std::ifstream      in(fileName, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    SMSMCheckTextTransformFile(text.str(), fileName);
  }
  auto reader = TransformFileReaderTemplate<double>::New();
  reader->SetFileName(fileName);
  try
  {
    reader->Update();
  }
  catch (const ExceptionObject &)
  {
    throw;
  }
  catch (const std::exception & e)
  {
    itkGenericExceptionMacro("Cannot read transform file '" << fileName << "': " << e.what());
  }
  const auto * list = reader->GetTransformList();
  if (list->size() != 1)
  {
    itkGenericExceptionMacro("Transform file '" << fileName << "' holds " << list->size()
                                                << " transforms; give one (a composite transform counts as one).");
  }
  const auto * transform = dynamic_cast<const Transform<double, 3, 3> *>(list->front().GetPointer());
  if (transform == nullptr)
  {
    itkGenericExceptionMacro("Transform file '" << fileName << "' does not hold a 3D transform of doubles.");
  }
  return transform;
}

void
SMSMWriteTransformFile(const Transform<double, 3, 3> * transform, const std::string & fileName)
{
  RegisterTransformIO();
  // ITK's transform writers do not check their writes: write to a temporary name, flush it to the disk, read it
  // back and compare the parameters, and only then rename it (complete or not at all).
  const std::string temporary = SMSMTemporaryFileName(fileName);
  const auto        fail = [&](const std::string & cause) {
    const double      size = static_cast<double>(itksys::SystemTools::FileLength(temporary));
    const std::string why = SMSMWriteFailureCause(temporary, size);
    std::remove(temporary.c_str());
    itkGenericExceptionMacro("Cannot write transform file '" << fileName << "': " << (why.empty() ? cause : why)
                                                             << "; no file was written under that name");
  };
  auto writer = TransformFileWriterTemplate<double>::New();
  writer->SetFileName(temporary);
  writer->SetInput(transform);
  try
  {
    writer->Update();
  }
  catch (const ExceptionObject & e)
  {
    fail(e.GetDescription());
  }
  try
  {
    SMSMSyncWrittenFile(temporary, fileName, "transform file");
  }
  catch (...)
  {
    std::remove(temporary.c_str());
    throw;
  }
  bool same = false;
  try
  {
    const Transform<double, 3, 3>::ConstPointer back = SMSMReadTransformFile(temporary);
    const auto                                  expected = transform->GetParameters();
    const auto                                  found = back->GetParameters();
    same = std::string(back->GetNameOfClass()) == transform->GetNameOfClass() && found.size() == expected.size() &&
           back->GetFixedParameters().size() == transform->GetFixedParameters().size();
    // The text format prints 17 significant digits: a value read back is the value written.
    for (unsigned int i = 0; same && i < expected.size(); ++i)
    {
      same = std::fabs(found[i] - expected[i]) <= 1e-12 * (1.0 + std::fabs(expected[i]));
    }
  }
  catch (const ExceptionObject &)
  {
    same = false;
  }
  if (!same)
  {
    fail("the file on disk does not read back as written (is the disk full?)");
  }
  if (std::rename(temporary.c_str(), fileName.c_str()) != 0)
  {
    fail(std::string("renaming the temporary file failed (") + std::strerror(errno) + ")");
  }
}

} // end namespace itk
