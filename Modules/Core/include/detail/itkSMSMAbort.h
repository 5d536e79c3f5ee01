/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMAbort_h
#define itkSMSMAbort_h

#include "itkDataObject.h"
#include "itkMacro.h"
#include "itkProcessObject.h"

#include <sstream>
#include <string>

namespace itk
{

/** Aborts a generation filter the ITK way when its AbortGenerateData flag is on: releases the data of every
 * output (so no half-made output stays valid) and throws itk::ProcessAborted naming the filter and the progress
 * reached. Call it from the thread that runs GenerateData (in threaded loops, let the workers test
 * GetAbortGenerateData(), stop, and call this after the loop).
 *
 * \ingroup StableMassSpringModels */
inline void
SMSMThrowIfAborted(ProcessObject * filter)
{
  if (filter == nullptr || !filter->GetAbortGenerateData())
  {
    return;
  }
  for (const auto & output : filter->GetOutputs())
  {
    if (output)
    {
      output->ReleaseData();
    }
  }
  std::ostringstream message;
  message << filter->GetNameOfClass() << ": aborted (AbortGenerateData on) at progress " << filter->GetProgress()
          << "; the output was released.";
  ProcessAborted e(__FILE__, __LINE__);
  e.SetDescription(message.str());
  throw e;
}

/** UpdateProgress(progress), then SMSMThrowIfAborted(). An observer of the ProgressEvent may so abort at once.
 *
 * \ingroup StableMassSpringModels */
inline void
SMSMUpdateProgressOrAbort(ProcessObject * filter, double progress)
{
  filter->UpdateProgress(static_cast<float>(progress));
  SMSMThrowIfAborted(filter);
}

} // end namespace itk

#endif
