/*=========================================================================
 *
 *  StableMassSpringModels: libFuzzer target for the landmark file parser
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// itk::ParseSMSMLandmarks(text, sourceName) (Modules/IO/include/itkSMSMLandmarkFile.h) on any text must either
// return between 1 and SMSMMaximumNumberOfLandmarks landmarks with finite coordinates, or throw
// itk::ExceptionObject. Any other exception, a crash, a sanitizer report, a hang or a leak fails.
#include "itkSMSMLandmarkFile.h"

#include "itkMacro.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t * data, std::size_t size)
{
  const std::string text(reinterpret_cast<const char *>(data), size);
  try
  {
    const auto landmarks = itk::ParseSMSMLandmarks(text, "<fuzz input>");
    if (landmarks.empty() || landmarks.size() > itk::SMSMMaximumNumberOfLandmarks)
    {
      std::cerr << "ParseSMSMLandmarks returned " << landmarks.size() << " landmarks without throwing" << std::endl;
      std::abort();
    }
    for (const auto & p : landmarks)
    {
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      {
        std::cerr << "ParseSMSMLandmarks returned a non-finite landmark" << std::endl;
        std::abort();
      }
    }
  }
  catch (const itk::ExceptionObject &)
  {}
  return 0;
}
