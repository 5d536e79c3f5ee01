/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMTransformFileCheck_h
#define itkSMSMTransformFileCheck_h

#include <string>

namespace itk
{

/** Checks the text of an ITK text transform file (".tfm"/".txt", "#Insight Transform File V1.0") before
 * ITK's reader sees it, because ITK 5.2's text reader crashes on some malformed files (a "Parameters:" line
 * whose values do not parse leaves an empty parameter array that Euler3DTransform::SetParameters reads
 * through). Every "Transform:" must name a transform ITK knows; every "Parameters:" and "FixedParameters:"
 * value must be a finite number; and for transforms with a fixed number of parameters (matrix-offset
 * transforms such as Euler, Versor, Similarity and Affine; translations) the count must match. Throws an
 * itk::ExceptionObject naming the line and the problem. Text that is not a text transform file is left to
 * ITK's readers (HDF5, MATLAB).
 * \ingroup StableMassSpringModels */
void
SMSMCheckTextTransformFile(const std::string & text, const std::string & sourceName);

} // end namespace itk

#endif
