/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMTransformFile.h"

#include "itkHDF5TransformIOFactory.h"
#include "itkMatlabTransformIOFactory.h"
#include "itkSMSMTransformFileCheck.h"
#include "itkTransformFactoryBase.h"
#include "itkTransformFileReader.h"
#include "itkTransformFileWriter.h"
#include "itkTxtTransformIOFactory.h"
#include "itksys/SystemTools.hxx"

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
    itkGenericExceptionMacro("Cannot read transform file '" << fileName << "': no such file.");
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
  auto writer = TransformFileWriterTemplate<double>::New();
  writer->SetFileName(fileName);
  writer->SetInput(transform);
  writer->Update();
}

} // end namespace itk
