/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMFileWrite_h
#define itkSMSMFileWrite_h

#include <cstddef>
#include <string>

namespace itk
{

/** Writes bytes to a file completely or not at all. They go to a temporary file beside it (".writing-PID-N-name"),
 * every write is checked for its full size, the file is flushed to the disk (fsync) and closed with both results
 * checked, and it is then renamed over fileName. On failure (a full disk, a file size limit, an I/O error) the
 * temporary file is removed, an existing file of that name keeps its content, and an itk::ExceptionObject says
 * "Cannot write <what> 'fileName': <the cause>".
 * \ingroup StableMassSpringModels */
void
SMSMWriteFileContents(const std::string & fileName,
                      const void *        data,
                      std::size_t         size,
                      const std::string & what = "the file");

/** The same for text. */
void
SMSMWriteFileContents(const std::string & fileName, const std::string & text, const std::string & what = "the file");

/** Checks a file that another library (ITK's image and transform writers) has written and closed, as far as the
 * file itself can tell: it exists, and flushing it to the disk (fsync) succeeds, which reports the delayed errors of
 * a full disk or a network file system. Throws "Cannot write <what> 'userName': <the cause>" otherwise.
 * \ingroup StableMassSpringModels */
void
SMSMSyncWrittenFile(const std::string & path, const std::string & userName, const std::string & what);

/** Why writing a file of `bytes` bytes into the folder of `path` may have failed, as far as the system tells: "the
 * disk is full", "the file size limit (ulimit -f) of N bytes is reached"; empty when neither applies.
 * \ingroup StableMassSpringModels */
std::string
SMSMWriteFailureCause(const std::string & path, double bytes);

/** A temporary name beside fileName that keeps its full extension (".nii.gz"), so that writers choosing their
 * format by the extension write the same format: "folder/.writing-PID-N-name.nii.gz".
 * \ingroup StableMassSpringModels */
std::string
SMSMTemporaryFileName(const std::string & fileName);

/** Why a file that is to be read cannot be: "no such file or folder", or "permission denied: this user may not
 * read it (check its permissions)" for a file without read permission, which a plain existence check reports as
 * missing.
 * \ingroup StableMassSpringModels */
std::string
SMSMUnreadableFileReason(const std::string & path);

/** While alive, what libraries print on the process's standard error goes to /dev/null (NIfTI's writer prints "**
 * ERROR: NWAD: wrote only ..." lines); the caller reports the failure in its own one-line message. One at a time.
 * \ingroup StableMassSpringModels */
class SMSMQuietStandardError
{
public:
  SMSMQuietStandardError();
  ~SMSMQuietStandardError();
  SMSMQuietStandardError(const SMSMQuietStandardError &) = delete;
  SMSMQuietStandardError &
  operator=(const SMSMQuietStandardError &) = delete;

private:
  int m_Saved{ -1 };
};

/** Moves every file of the folder `from` into the folder `to` (same names; a file whose name ends in one of the
 * endings last, so that a header appears after its data file), then removes `from`. Throws on failure, after
 * removing what it moved. Used for the temporary folder of a write (a MetaImage .mhd or NRRD .nhdr header has
 * a data file beside it).
 * \ingroup StableMassSpringModels */
void
SMSMMoveFolderContents(const std::string & from, const std::string & to, const std::string & lastName);

/** Removes a folder and the files in it (one level). */
void
SMSMRemoveFolder(const std::string & folder);

} // end namespace itk

#endif
