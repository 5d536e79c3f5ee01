/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMFileWrite.h"

#include "itkMacro.h"
#include "itksys/Directory.hxx"
#include "itksys/SystemTools.hxx"

#include <atomic>
#include <mutex>
#include <vector>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

namespace itk
{
namespace
{
std::string
Cause(int error, const std::string & path, double bytes)
{
  std::string       text = std::strerror(error);
  const std::string more = SMSMWriteFailureCause(path, bytes);
  if (!more.empty())
  {
    text += " (" + more + ")";
  }
  else if (error == ENOSPC || error == EDQUOT)
  {
    text += " (the disk is full: free some space or write elsewhere)";
  }
  return text;
}

[[noreturn]] void
Fail(const std::string & what, const std::string & fileName, const std::string & cause)
{
  itkGenericExceptionMacro("Cannot write " << what << " '" << fileName << "': " << cause
                                           << "; no file was written under that name");
}
} // namespace

std::string
SMSMTemporaryFileName(const std::string & fileName)
{
  static std::atomic<unsigned long> counter{ 0 };
  const std::string                 directory = itksys::SystemTools::GetFilenamePath(fileName);
  return (directory.empty() ? std::string() : directory + "/") + ".writing-" +
         std::to_string(static_cast<long>(::getpid())) + "-" + std::to_string(counter++) + "-" +
         itksys::SystemTools::GetFilenameName(fileName);
}

std::string
SMSMWriteFailureCause(const std::string & path, double bytes)
{
  struct rlimit limit;
  if (::getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
      bytes >= static_cast<double>(limit.rlim_cur))
  {
    return "the file size limit (ulimit -f) of " + std::to_string(static_cast<unsigned long long>(limit.rlim_cur)) +
           " bytes is reached";
  }
  std::string directory = itksys::SystemTools::GetFilenamePath(path);
  if (directory.empty())
  {
    directory = ".";
  }
  struct statvfs disk;
  if (::statvfs(directory.c_str(), &disk) == 0 && disk.f_bavail == 0)
  {
    return "the disk is full: free some space or write elsewhere";
  }
  return {};
}

void
SMSMWriteFileContents(const std::string & fileName, const void * data, std::size_t size, const std::string & what)
{
  const std::string temporary = SMSMTemporaryFileName(fileName);
  const int         fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0)
  {
    Fail(what, fileName, std::strerror(errno));
  }
  const auto * bytes = static_cast<const char *>(data);
  std::size_t  written = 0;
  int          error = 0;
  while (written < size)
  {
    const ssize_t n = ::write(fd, bytes + written, size - written);
    if (n < 0 && errno == EINTR)
    {
      continue;
    }
    if (n <= 0)
    {
      error = n < 0 ? errno : EIO;
      break;
    }
    written += static_cast<std::size_t>(n);
  }
  if (error == 0 && ::fsync(fd) != 0 && errno != EINVAL && errno != EROFS)
  {
    error = errno; // EINVAL, EROFS: a special file that cannot be synchronised (not a failed write)
  }
  if (::close(fd) != 0 && error == 0 && errno != EINTR)
  {
    error = errno;
  }
  if (error != 0)
  {
    const std::string cause = Cause(error, temporary, static_cast<double>(size));
    std::remove(temporary.c_str());
    Fail(what, fileName, cause);
  }
  if (std::rename(temporary.c_str(), fileName.c_str()) != 0)
  {
    const std::string cause = std::strerror(errno);
    std::remove(temporary.c_str());
    Fail(what, fileName, cause);
  }
}

void
SMSMWriteFileContents(const std::string & fileName, const std::string & text, const std::string & what)
{
  SMSMWriteFileContents(fileName, text.data(), text.size(), what);
}

void
SMSMSyncWrittenFile(const std::string & path, const std::string & userName, const std::string & what)
{
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
  {
    Fail(what, userName, std::string("the writer left no file (") + std::strerror(errno) + ")");
  }
  struct stat  status;
  const double size = ::fstat(fd, &status) == 0 ? static_cast<double>(status.st_size) : 0.0;
  int          error = 0;
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS)
  {
    error = errno;
  }
  ::close(fd);
  if (error != 0)
  {
    Fail(what, userName, Cause(error, path, size));
  }
}

namespace
{
std::mutex g_StandardErrorMutex;
}

std::string
SMSMUnreadableFileReason(const std::string & path)
{
  struct stat status;
  if (::stat(path.c_str(), &status) != 0)
  {
    return errno == EACCES ? "permission denied: a folder on its path may not be entered by this user"
                           : "no such file or folder";
  }
  if (::access(path.c_str(), S_ISDIR(status.st_mode) ? (R_OK | X_OK) : R_OK) != 0)
  {
    return "permission denied: this user may not read it (check its permissions)";
  }
  return "it cannot be read";
}

SMSMQuietStandardError::SMSMQuietStandardError()
{
  g_StandardErrorMutex.lock();
  std::fflush(stderr);
  const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (null >= 0)
  {
    m_Saved = ::dup(STDERR_FILENO);
    if (m_Saved >= 0)
    {
      ::dup2(null, STDERR_FILENO);
    }
    ::close(null);
  }
}

SMSMQuietStandardError::~SMSMQuietStandardError()
{
  std::fflush(stderr);
  if (m_Saved >= 0)
  {
    ::dup2(m_Saved, STDERR_FILENO);
    ::close(m_Saved);
  }
  g_StandardErrorMutex.unlock();
}

void
SMSMRemoveFolder(const std::string & folder)
{
  itksys::Directory directory;
  if (directory.Load(folder))
  {
    for (unsigned long i = 0; i < directory.GetNumberOfFiles(); ++i)
    {
      const std::string name = directory.GetFile(i);
      if (name != "." && name != "..")
      {
        std::remove((folder + "/" + name).c_str());
      }
    }
  }
  ::rmdir(folder.c_str());
}

void
SMSMMoveFolderContents(const std::string & from, const std::string & to, const std::string & lastName)
{
  itksys::Directory directory;
  if (!directory.Load(from))
  {
    itkGenericExceptionMacro("Cannot write into '" << to << "': the temporary folder is gone.");
  }
  std::vector<std::string> names;
  for (unsigned long i = 0; i < directory.GetNumberOfFiles(); ++i)
  {
    const std::string name = directory.GetFile(i);
    if (name != "." && name != ".." && name != lastName)
    {
      names.push_back(name);
    }
  }
  names.push_back(lastName);
  std::vector<std::string> moved;
  for (const std::string & name : names)
  {
    const std::string target = (to.empty() ? std::string() : to + "/") + name;
    if (std::rename((from + "/" + name).c_str(), target.c_str()) != 0)
    {
      const std::string cause = std::strerror(errno);
      for (const std::string & done : moved)
      {
        std::remove(done.c_str());
      }
      SMSMRemoveFolder(from);
      itkGenericExceptionMacro("Cannot write '" << target << "': renaming the temporary file failed (" << cause
                                                << "); no file was written under that name");
    }
    moved.push_back(target);
  }
  ::rmdir(from.c_str());
}

} // end namespace itk
