/*=========================================================================
 *
 *  StableMassSpringModels: libFuzzer target for the landmark CSV parser
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// itk::ParseSMSMLandmarks(text, sourceName) on any text must either return the parsed landmark pairs or
// throw itk::ExceptionObject. Built only when a header in Modules/Registration/include declares it (see
// CMakeLists.txt beside this file).
#include SMSM_LANDMARK_HEADER

#include <cstdint>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t * data, std::size_t size)
{
  const std::string text(reinterpret_cast<const char *>(data), size);
  try
  {
    const auto landmarks = itk::ParseSMSMLandmarks(text, "<fuzz input>");
    (void)landmarks;
  }
  catch (const itk::ExceptionObject &)
  {}
  return 0;
}
