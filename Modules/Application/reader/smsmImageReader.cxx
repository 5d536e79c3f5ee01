/*=========================================================================
 *
 *  StableMassSpringModels: the image reading program (smsm-image-reader)
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Started by itk::SMSMReadImageIsolated (posix_spawn), never by a user:
//   smsm-image-reader FD PARENT_PID COMPONENT_TYPE DIMENSION_ONLY PATH [SERIES_UID]
// It reads PATH (an image file or a DICOM folder) as 3D voxels of COMPONENT_TYPE (an itk::IOComponentEnum value)
// with the checks of itk::SMSMReadImage, and sends the image or the error on descriptor FD. A library that
// aborts on a malformed file ends this program, not the caller.
#include "itkSMSMImageIO.h"

#include <cstdlib>
#include <string>
#include <sys/resource.h>
#include <unistd.h>
#ifdef __linux__
#  include <csignal>
#  include <sys/prctl.h>
#endif

namespace
{
template <typename TPixel>
int
Serve(int fd, const itk::SMSMImageReadRequest & request)
{
  using ImageType = itk::Image<TPixel, 3>;
  return itk::SMSMServeImageRead(fd, request.path, [&request](itk::SMSMImageReadChannel & channel) {
    itk::SMSMImageInputDetail::RunRead<ImageType>(request, channel);
  });
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc < 6)
  {
    return 2;
  }
  const int  fd = std::atoi(argv[1]);
  const long parent = std::atol(argv[2]);
#ifdef __linux__
  // Die with the thread that started this reader, and not run on when it is already gone.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
#endif
  if (static_cast<long>(::getppid()) != parent)
  {
    return 6;
  }
  // A reader that dies on a malformed file leaves no core file behind.
  const struct rlimit noCore = { 0, 0 };
  ::setrlimit(RLIMIT_CORE, &noCore);
  itk::SMSMImageReadRequest request;
  request.componentType = std::atoi(argv[3]);
  request.dimensionOnly = std::string(argv[4]) == "1";
  request.path = argv[5];
  request.seriesUID = argc > 6 ? argv[6] : "";
  request.allowIrregularSliceSpacing = argc > 7 && std::string(argv[7]) == "1";
  using C = itk::IOComponentEnum;
  switch (static_cast<C>(request.componentType))
  {
    case C::UCHAR:
      return Serve<unsigned char>(fd, request);
    case C::CHAR:
      return Serve<char>(fd, request);
    case C::USHORT:
      return Serve<unsigned short>(fd, request);
    case C::SHORT:
      return Serve<short>(fd, request);
    case C::UINT:
      return Serve<unsigned int>(fd, request);
    case C::INT:
      return Serve<int>(fd, request);
    case C::ULONG:
      return Serve<unsigned long>(fd, request);
    case C::LONG:
      return Serve<long>(fd, request);
    case C::ULONGLONG:
      return Serve<unsigned long long>(fd, request);
    case C::LONGLONG:
      return Serve<long long>(fd, request);
    case C::FLOAT:
      return Serve<float>(fd, request);
    case C::DOUBLE:
      return Serve<double>(fd, request);
    default:
      return itk::SMSMServeImageRead(fd, request.path, [&request](itk::SMSMImageReadChannel &) {
        itkGenericExceptionMacro("Cannot read image '" << request.path << "': pixel type " << request.componentType
                                                       << " is not a real scalar type.");
      });
  }
}
