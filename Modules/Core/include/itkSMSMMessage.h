/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMMessage_h
#define itkSMSMMessage_h

#include <string>

namespace itk
{

/** An exception's description as one printable line, as the smsm program and the Python package show it: ITK's
 * "ITK ERROR: " and "ClassName(0x...): " prefixes removed wherever they are (also inside a quoted message), other
 * pointer addresses removed, line breaks made spaces, control and binary bytes made
 * '?', a run of more than 20 digits (a huge number printed in full) cut to "..." unless it is part of a DICOM UID
 * (digits and single dots, at least two, at most 64 characters), at most 2000 characters, and no trailing spaces
 * or full stops.
 * \ingroup StableMassSpringModels */
std::string
SMSMOneLineMessage(std::string text);

} // end namespace itk

#endif
