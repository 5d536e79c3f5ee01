/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMIsolatedImageRead.h"

#include "itkMacro.h"

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace itk
{
namespace
{
// Records on the pipe from the child: one type byte, an 8-byte length, then the payload.
constexpr char StageRecord = 'S';    // payload: what is read next
constexpr char ErrorRecord = 'E';    // payload: the message of the exception the reading threw
constexpr char GeometryRecord = 'G'; // payload: an SMSMImageGeometry
constexpr char PixelRecord = 'P';    // payload: geometry.bytes bytes of pixels
constexpr char DoneRecord = 'D';     // no payload

bool
WriteAll(int fd, const void * data, std::size_t n)
{
  const auto * p = static_cast<const char *>(data);
  while (n > 0)
  {
    const ssize_t w = ::write(fd, p, n > (1u << 20) ? (1u << 20) : n);
    if (w < 0 && errno == EINTR)
    {
      continue;
    }
    if (w <= 0)
    {
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

/** Reads exactly n bytes; false at end of file or on error. */
bool
ReadAll(int fd, void * data, std::size_t n)
{
  auto * p = static_cast<char *>(data);
  while (n > 0)
  {
    const ssize_t r = ::read(fd, p, n > (1u << 20) ? (1u << 20) : n);
    if (r < 0 && errno == EINTR)
    {
      continue;
    }
    if (r <= 0)
    {
      return false;
    }
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

bool
WriteRecord(int fd, char type, const void * payload, std::uint64_t length)
{
  char head[9];
  head[0] = type;
  std::memcpy(head + 1, &length, 8);
  return WriteAll(fd, head, 9) && (length == 0 || WriteAll(fd, payload, static_cast<std::size_t>(length)));
}

/** The channel in the child: records on the pipe. */
class PipeChannel : public SMSMImageReadChannel
{
public:
  explicit PipeChannel(int fd)
      : m_Fd(fd)
  {}

  void
  SetStage(const std::string & what) override
  {
    WriteRecord(m_Fd, StageRecord, what.data(), what.size());
  }

  void
  SendImage(const SMSMImageGeometry & geometry, const void * pixels) override
  {
    if (!WriteRecord(m_Fd, GeometryRecord, &geometry, sizeof(geometry)) ||
        !WriteRecord(m_Fd, PixelRecord, pixels, geometry.bytes) || !WriteRecord(m_Fd, DoneRecord, nullptr, 0))
    {
      ::_exit(3);
    }
  }

private:
  int m_Fd;
};

/** The channel in the calling process (SMSM_READ_IMAGES_IN_PROCESS=1): straight to the caller's buffer. */
class DirectChannel : public SMSMImageReadChannel
{
public:
  explicit DirectChannel(const std::function<void *(const SMSMImageGeometry &)> & allocate)
      : m_Allocate(allocate)
  {}

  void
  SetStage(const std::string &) override
  {}

  void
  SendImage(const SMSMImageGeometry & geometry, const void * pixels) override
  {
    void * buffer = m_Allocate(geometry);
    if (geometry.bytes > 0)
    {
      std::memcpy(buffer, pixels, static_cast<std::size_t>(geometry.bytes));
    }
  }

private:
  const std::function<void *(const SMSMImageGeometry &)> & m_Allocate;
};

std::string
SignalName(int sig)
{
  switch (sig)
  {
    case SIGABRT:
      return "SIGABRT, a failed assertion";
    case SIGSEGV:
      return "SIGSEGV, a memory fault";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE, an arithmetic fault";
    case SIGILL:
      return "SIGILL";
    case SIGKILL:
      return "SIGKILL, perhaps out of memory";
    default:
      return "signal " + std::to_string(sig);
  }
}

/** Kills and reaps the child (when still running); returns its wait status. */
int
Reap(pid_t child, bool kill)
{
  if (kill)
  {
    ::kill(child, SIGKILL);
  }
  int status = 0;
  while (::waitpid(child, &status, 0) < 0)
  {
    if (errno != EINTR)
    {
      return 0;
    }
  }
  return status;
}
} // namespace

void
SMSMReadImageIsolated(const std::string &                                      path,
                      const std::function<void(SMSMImageReadChannel &)> &      read,
                      const std::function<void *(const SMSMImageGeometry &)> & allocate)
{
  const char * inProcess = std::getenv("SMSM_READ_IMAGES_IN_PROCESS");
  if (inProcess != nullptr && std::string(inProcess) == "1")
  {
    DirectChannel channel(allocate);
    read(channel);
    return;
  }
  int fds[2];
  if (::pipe(fds) != 0)
  {
    itkGenericExceptionMacro("Cannot read image '" << path << "': no pipe for the reading process ("
                                                   << std::strerror(errno) << ").");
  }
  const pid_t child = ::fork();
  if (child < 0)
  {
    const int error = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    itkGenericExceptionMacro("Cannot read image '" << path << "': cannot start the reading process ("
                                                   << std::strerror(error) << ").");
  }
  if (child == 0)
  {
    // The child: read, send, and leave without running the parent's atexit handlers or destructors.
    ::close(fds[0]);
    for (int sig : { SIGINT, SIGTERM, SIGHUP, SIGPIPE })
    {
      std::signal(sig, SIG_DFL);
    }
    // A reader that dies on a malformed file leaves no core file behind.
    const struct rlimit noCore = { 0, 0 };
    ::setrlimit(RLIMIT_CORE, &noCore);
    const int null = ::open("/dev/null", O_RDWR);
    if (null >= 0)
    {
      ::dup2(null, STDOUT_FILENO);
      ::dup2(null, STDERR_FILENO);
      ::close(null);
    }
    PipeChannel channel(fds[1]);
    int         code = 0;
    try
    {
      read(channel);
    }
    catch (const ExceptionObject & e)
    {
      const std::string message = e.GetDescription();
      code = WriteRecord(fds[1], ErrorRecord, message.data(), message.size()) ? 0 : 4;
    }
    catch (const std::bad_alloc &)
    {
      const std::string message = "Cannot read image '" + path + "': not enough memory to hold it.";
      code = WriteRecord(fds[1], ErrorRecord, message.data(), message.size()) ? 0 : 4;
    }
    catch (const std::exception & e)
    {
      const std::string message = "Cannot read image '" + path + "': " + e.what() + ".";
      code = WriteRecord(fds[1], ErrorRecord, message.data(), message.size()) ? 0 : 4;
    }
    catch (...)
    {
      code = 5;
    }
    ::close(fds[1]);
    ::_exit(code);
  }

  // The parent: read the records until the image is complete, an error comes, or the pipe ends.
  ::close(fds[1]);
  std::string       stage;
  std::string       error;
  bool              done = false;
  bool              protocol = true;
  SMSMImageGeometry geometry;
  void *            buffer = nullptr;
  try
  {
    while (!done && error.empty())
    {
      char head[9];
      if (!ReadAll(fds[0], head, 9))
      {
        break;
      }
      std::uint64_t length;
      std::memcpy(&length, head + 1, 8);
      const char type = head[0];
      if (type == StageRecord || type == ErrorRecord)
      {
        if (length > (1u << 16))
        {
          protocol = false;
          break;
        }
        std::string text(static_cast<std::size_t>(length), '\0');
        if (!ReadAll(fds[0], &text[0], text.size()))
        {
          break;
        }
        (type == StageRecord ? stage : error) = text.empty() && type == ErrorRecord ? "?" : text;
      }
      else if (type == GeometryRecord && length == sizeof(geometry) && buffer == nullptr)
      {
        if (!ReadAll(fds[0], &geometry, sizeof(geometry)))
        {
          break;
        }
        buffer = allocate(geometry);
      }
      else if (type == PixelRecord && length == geometry.bytes && (buffer != nullptr || length == 0))
      {
        if (length > 0 && !ReadAll(fds[0], buffer, static_cast<std::size_t>(length)))
        {
          break;
        }
      }
      else if (type == DoneRecord && length == 0 && (buffer != nullptr || geometry.bytes == 0))
      {
        done = true;
      }
      else
      {
        protocol = false;
        break;
      }
    }
  }
  catch (...)
  {
    ::close(fds[0]);
    Reap(child, true);
    throw;
  }
  ::close(fds[0]);
  const int status = Reap(child, !done && error.empty());
  if (!error.empty())
  {
    ExceptionObject e(__FILE__, __LINE__, error, ITK_LOCATION);
    throw e;
  }
  if (done && protocol)
  {
    return;
  }
  const std::string where = stage.empty() || stage == path ? std::string() : " while reading " + stage;
  if (WIFSIGNALED(status))
  {
    const int sig = WTERMSIG(status);
    if (sig == SIGINT || sig == SIGTERM || sig == SIGHUP)
    {
      itkGenericExceptionMacro("Reading image '" << path << "' was interrupted.");
    }
    itkGenericExceptionMacro("Cannot read image '" << path << "': an image library crashed on malformed data" << where
                                                   << " (" << SignalName(sig)
                                                   << "); the file is damaged or not a valid image: replace it"
                                                   << (stage.empty() || stage == path ? "" : " or remove it") << ".");
  }
  itkGenericExceptionMacro("Cannot read image '" << path << "': the reading process ended without an image" << where
                                                 << " (exit status " << (WIFEXITED(status) ? WEXITSTATUS(status) : -1)
                                                 << ").");
}

} // end namespace itk
