/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMMessage_h
#define itkSMSMMessage_h

#include "itkObjectFactory.h"
#include "itkOutputWindow.h"

#include <functional>
#include <mutex>
#include <string>

namespace itk
{

/** An exception's description as one printable line, as the smsm program and the Python package show it: ITK's
 * "ITK ERROR: " (or "itk::ERROR: ") and "ClassName(0x...): " prefixes removed wherever they are (also inside a
 * quoted message), other pointer addresses removed, lines that only give a source location and NRRD's "[nrrd] f:
 * trouble ..." chains dropped, the other lines joined with spaces, control and binary bytes made
 * '?', a run of more than 20 digits (a huge number printed in full) cut to "..." unless it is part of a DICOM UID
 * (digits and single dots, at least two, at most 64 characters), at most 2000 characters, and no trailing spaces
 * or full stops.
 * \ingroup StableMassSpringModels */
std::string
SMSMOneLineMessage(std::string text);

/** A warning or message that ITK prints through its output window ("WARNING: In /path/file.hxx, line 170\n
 * ClassName (0x55...): text\n\n") as one printable line: the source location, the class name and address removed,
 * then cleaned as SMSMOneLineMessage() does. Empty when nothing but the prefix is left.
 * \ingroup StableMassSpringModels */
std::string
SMSMOneLineWarning(std::string text);

/** \class SMSMOneLineOutputWindow
 * \brief An itk::OutputWindow that hands every text ITK displays (itkWarningMacro, itkGenericOutputMacro, ...) to a
 * callback as one line (SMSMOneLineWarning()), instead of printing ITK's multi-line text with source paths.
 *
 * The smsm program installs one that prints "smsm: warning: <line>" (unless --quiet); the Python package one that
 * raises the lines as Python warnings. Texts that reduce to nothing are dropped. Thread-safe: the callback is
 * called under a lock, one text at a time. Without a callback nothing is shown.
 * \ingroup StableMassSpringModels */
class SMSMOneLineOutputWindow : public OutputWindow
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(SMSMOneLineOutputWindow);
  using Self = SMSMOneLineOutputWindow;
  using Superclass = OutputWindow;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  itkNewMacro(Self);
  itkTypeMacro(SMSMOneLineOutputWindow, OutputWindow);

  using CallbackType = std::function<void(const std::string &)>;
  void
  SetCallback(CallbackType callback);

  void
  DisplayText(const char * text) override;

protected:
  SMSMOneLineOutputWindow() = default;
  ~SMSMOneLineOutputWindow() override = default;

private:
  std::mutex   m_Mutex;
  CallbackType m_Callback;
};

} // end namespace itk

#endif
