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

/** Runs `read` in a child process (fork) and hands what it sends to the caller: the geometry to
 * `allocate`, which returns a buffer of geometry.bytes bytes, then the pixels into that buffer.
 *
 * Why a child process: the image libraries under ITK abort the whole process on some malformed files (GDCM's
 * assertions on a damaged DICOM meta header or element, for example), and a file's structure cannot be fully
 * validated before every such library sees it. A child that dies by a signal, or exits without sending an
 * image, becomes an itk::ExceptionObject that names `path` (and the stage the child had reached); an
 * exception thrown inside `read` comes back with its message. The child's standard output and error go to
 * /dev/null, so library diagnostics (HDF5's error stack, GDCM and ITK warnings) never reach the user.
 *
 * fork() in a process that has threads: the child has only the calling thread. ITK's thread pool stops and
 * restarts its threads around fork (pthread_atfork), glibc's malloc and stdio are fork-safe, and the reading
 * code takes no other lock a parent thread could hold; the child resets SIGINT, SIGTERM, SIGHUP and SIGPIPE
 * to their defaults (so the parent's clean-up handlers never run twice) and ends with _exit (no atexit
 * handlers, no static destructors, no leak check). The cost is one fork and a copy of the pixels through a
 * pipe (a few hundred MB/s); the pixels exist twice while the child lives.
 *
 * With the environment variable SMSM_READ_IMAGES_IN_PROCESS=1, `read` runs in the calling process instead
 * (for a debugger): the same checks, but no protection from a library that aborts.
 */
void
SMSMReadImageIsolated(const std::string &                                      path,
                      const std::function<void(SMSMImageReadChannel &)> &      read,
                      const std::function<void *(const SMSMImageGeometry &)> & allocate);

} // end namespace itk

#endif
