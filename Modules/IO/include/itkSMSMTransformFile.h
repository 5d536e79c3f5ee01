/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMTransformFile_h
#define itkSMSMTransformFile_h

#include "itkTransform.h"

#include <string>

namespace itk
{

/** Reads one 3D transform of doubles from an ITK transform file (text .tfm/.txt, MATLAB .mat, HDF5 .h5), as
 * SMSMRegistrationFilter's initial transform takes it. Text files are checked first with
 * SMSMCheckTextTransformFile (ITK 5.2's text reader crashes on some malformed files). The transform IO factories
 * are registered on first use. Throws an itk::ExceptionObject naming the file when it does not exist, cannot be
 * read, holds no or several transforms (a composite transform counts as one), or a transform of another
 * dimension or precision.
 * \ingroup StableMassSpringModels */
Transform<double, 3, 3>::ConstPointer
SMSMReadTransformFile(const std::string & fileName);

/** Writes a transform to an ITK transform file; the extension picks the format (.tfm/.txt, .mat, .h5). Throws an
 * itk::ExceptionObject when it cannot be written.
 * \ingroup StableMassSpringModels */
void
SMSMWriteTransformFile(const Transform<double, 3, 3> * transform, const std::string & fileName);

} // end namespace itk

#endif
