/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMIsolatedImageRead_h
#define itkSMSMIsolatedImageRead_h

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace itk
{

/** \brief The geometry of a 3D image handed from the reading process to the caller.
 * \ingroup StableMassSpringModels */
struct SMSMImageGeometry
{
  unsigned int  dimensions = 3;
  std::uint64_t size[3] = { 0, 0, 0 };
  double        spacing[3] = { 1.0, 1.0, 1.0 };
  double        origin[3] = { 0.0, 0.0, 0.0 };
  double        direction[9] = { 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 }; // row-major
  std::uint64_t bytes = 0;                                                      // size of the pixel buffer that follows
};

/** \class SMSMImageReadChannel
 * \brief What the reading code (run by SMSMReadImageIsolated) tells the caller: the file it is about to
 * open, and at the end the image.
 * \ingroup StableMassSpringModels */
class SMSMImageReadChannel
{
public:
  virtual ~SMSMImageReadChannel() = default;
  /** Names what is read next (a file of a folder), so that a reader that dies names it. */
  virtual void
  SetStage(const std::string & what) = 0;
  /** Hands over the image: its geometry and `geometry.bytes` bytes of pixels (nullptr when bytes is 0). */
  virtual void
  SendImage(const SMSMImageGeometry & geometry, const void * pixels) = 0;
};

/** \brief What the reading process is asked to read.
 * \ingroup StableMassSpringModels */
struct SMSMImageReadRequest
{
  std::string path;                  // an image file or a DICOM folder
  std::string seriesUID;             // for a DICOM folder: the series to read (empty: the one with most files)
  bool        dimensionOnly = false; // only the number of dimensions of the file's header
  int         componentType = 0;     // the pixel type asked for, an itk::IOComponentEnum value
  bool        allowIrregularSliceSpacing = false; // a DICOM series with uneven slice steps is read at the mean step
};

/** Reads `request` in a separate process and hands what it sends to the caller: the geometry to `allocate`,
 * which returns a buffer of geometry.bytes bytes, then the pixels into that buffer.
 *
 * Why a separate process: the image libraries under ITK abort the whole process on some malformed files
 * (GDCM's assertions on a damaged DICOM meta header or element, for example), and a file's structure cannot be
 * fully validated before every such library sees it. A reader that dies by a signal, or exits without sending
 * an image, becomes an itk::ExceptionObject that names the path (and the stage the reader had reached); an
 * exception thrown inside the reader comes back with its message. The reader's standard output and error go to
 * /dev/null, so library diagnostics (HDF5's error stack, GDCM and ITK warnings) never reach the user.
 *
 * The reader is the program smsm-image-reader (posix_spawn, then exec), which runs `read` through
 * SMSMServeImageRead: a new program shares no lock, thread or memory with the caller, so reads may run from
 * many threads at once (fork() in a process with threads could copy a lock another thread held and hang). It is
 * looked up in the environment variable SMSM_IMAGE_READER, beside the module's library (the build tree) and in
 * the libexec folder of its installation. The reader dies with the thread that started it (Linux's
 * PR_SET_PDEATHSIG), and the caller kills and reaps it when the read is interrupted (see
 * SMSMSetImageReadInterruptCheck) or fails. The cost is one process start per image (a few ms) and a copy of
 * the pixels through a pipe; the pixels exist twice while the reader lives.
 *
 * With the environment variable SMSM_READ_IMAGES_IN_PROCESS=1, `read` runs in the calling process instead
 * (for a debugger): the same checks, but no protection from a library that aborts.
 */
void
SMSMReadImageIsolated(const SMSMImageReadRequest &                             request,
                      const std::function<void(SMSMImageReadChannel &)> &      read,
                      const std::function<void *(const SMSMImageGeometry &)> & allocate);

/** The reading program's side of SMSMReadImageIsolated: runs `read` and sends what it gives, or the message of
 * the exception it throws, on file descriptor `fd`. Returns the program's exit code. */
int
SMSMServeImageRead(int fd, const std::string & path, const std::function<void(SMSMImageReadChannel &)> & read);

/** Sets the function that SMSMReadImageIsolated calls about every 100 ms while it waits for the reader: when it
 * returns true, the reader is killed and the read throws itk::ProcessAborted ("... was interrupted"). A front end
 * sets it once (the smsm program: its SIGINT/SIGTERM/SIGHUP flag; Python: pending signals); nullptr removes it. */
void
SMSMSetImageReadInterruptCheck(bool (*check)());

} // end namespace itk

#endif
