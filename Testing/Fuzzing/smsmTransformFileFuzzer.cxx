/*=========================================================================
 *
 *  StableMassSpringModels: libFuzzer target for initial-placement transform files
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The fuzz input is written to a temporary .tfm (ITK's text transform format), read the way an initial
// transform is read (itk::TransformFileReaderTemplate<double>), and every 3-D transform read is applied to
// a point. Reading must either succeed or throw (itk::ExceptionObject, or a std::exception from ITK 5.2's
// text reader); no crash, hang or leak.
#include "itkTransformFileReader.h"
#include "itkTransformFactoryBase.h"
#include "itkTransformIOFactory.h"
#include "itkTransform.h"

#include <cstdint>
#include <exception>
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

namespace
{
const std::string &
TemporaryFile()
{
  static const std::string name = [] {
    const char * dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/smsm-fuzz-transform-" +
           std::to_string(static_cast<long>(::getpid())) + ".tfm";
  }();
  return name;
}
} // namespace

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t * data, std::size_t size)
{
  {
    std::ofstream out(TemporaryFile(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
  }
  using ReaderType = itk::TransformFileReaderTemplate<double>;
  auto reader = ReaderType::New();
  reader->SetFileName(TemporaryFile());
  try
  {
    reader->Update();
  }
  catch (const itk::ExceptionObject &)
  {
    return 0;
  }
  catch (const std::exception &)
  {
    // ITK 5.2's text transform reader throws std::out_of_range (not itk::ExceptionObject) for some malformed
    // lines (found by this target: "Transform: AffineTransforodm_uble_3_3" followed by a bad "Parameter3:"
    // line, see Testing/Fuzzing/Regression/transform). smsm's main() reports any std::exception as an error;
    // library code that reads transforms must catch std::exception as well.
    return 0;
  }
  using Transform3D = itk::Transform<double, 3, 3>;
  for (const auto & base : *reader->GetTransformList())
  {
    if (auto * transform = dynamic_cast<Transform3D *>(base.GetPointer()))
    {
      Transform3D::InputPointType point;
      point[0] = 10.0;
      point[1] = -20.0;
      point[2] = 30.0;
      try
      {
        (void)transform->TransformPoint(point);
      }
      catch (const itk::ExceptionObject &)
      {
        // e.g. a B-spline whose coefficients were never set
      }
    }
  }
  return 0;
}
