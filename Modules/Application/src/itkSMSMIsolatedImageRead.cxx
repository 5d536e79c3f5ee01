/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMIsolatedImageRead.h"

#include "itkMacro.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <fcntl.h>
#include <mutex>
#include <poll.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

extern char ** environ;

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

std::atomic<bool (*)()> g_InterruptCheck{ nullptr };

/** Thrown by ReadAll when the interrupt check says so. */
struct ReadInterrupted
{};

/** Waits until `fd` can be read, calling the interrupt check every 100 ms. */
void
WaitReadable(int fd)
{
  for (;;)
  {
    pollfd    p{ fd, POLLIN, 0 };
    const int ready = ::poll(&p, 1, 100);
    if (ready > 0 || (ready < 0 && errno != EINTR))
    {
      return; // data, end of file or an error: read() says which
    }
    bool (*check)() = g_InterruptCheck.load();
    if (check != nullptr && check())
    {
      throw ReadInterrupted();
    }
  }
}

/** Reads exactly n bytes; false at end of file or on error. */
bool
ReadAll(int fd, void * data, std::size_t n)
{
  auto * p = static_cast<char *>(data);
  while (n > 0)
  {
    WaitReadable(fd);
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

/** The reading program: SMSM_IMAGE_READER, else beside the module's library, else in its installation's libexec
 * folder (SMSM_IMAGE_READER_FROM_LIBRARY, relative to the library's folder). Empty when none is found. */
std::string
FindReaderProgram(std::string & looked)
{
  const char * given = std::getenv("SMSM_IMAGE_READER");
  if (given != nullptr && given[0] != '\0')
  {
    looked = given;
    return ::access(given, X_OK) == 0 ? std::string(given) : std::string();
  }
  static const std::string found = [] {
    Dl_info info{};
    if (::dladdr(reinterpret_cast<void *>(&SMSMServeImageRead), &info) == 0 || info.dli_fname == nullptr)
    {
      return std::string();
    }
    std::string folder = info.dli_fname;
    folder = folder.find('/') == std::string::npos ? std::string(".") : folder.substr(0, folder.rfind('/'));
    for (const std::string & candidate : { folder + "/smsm-image-reader",
#ifdef SMSM_IMAGE_READER_FROM_LIBRARY
                                           folder + "/" + SMSM_IMAGE_READER_FROM_LIBRARY + "/smsm-image-reader"
#endif
         })
    {
      if (::access(candidate.c_str(), X_OK) == 0)
      {
        return candidate;
      }
    }
    return std::string();
  }();
  looked = "the library's folder and its libexec folder";
  return found;
}
} // namespace

void
SMSMSetImageReadInterruptCheck(bool (*check)())
{
  g_InterruptCheck.store(check);
}

int
SMSMServeImageRead(int fd, const std::string & path, const std::function<void(SMSMImageReadChannel &)> & read)
{
  PipeChannel channel(fd);
  int         code = 0;
  try
  {
    read(channel);
  }
  catch (const ExceptionObject & e)
  {
    const std::string message = e.GetDescription();
    code = WriteRecord(fd, ErrorRecord, message.data(), message.size()) ? 0 : 4;
  }
  catch (const std::bad_alloc &)
  {
    const std::string message = "Cannot read image '" + path + "': not enough memory to hold it.";
    code = WriteRecord(fd, ErrorRecord, message.data(), message.size()) ? 0 : 4;
  }
  catch (const std::exception & e)
  {
    const std::string message = "Cannot read image '" + path + "': " + e.what() + ".";
    code = WriteRecord(fd, ErrorRecord, message.data(), message.size()) ? 0 : 4;
  }
  catch (...)
  {
    code = 5;
  }
  ::close(fd);
  return code;
}

void
SMSMReadImageIsolated(const SMSMImageReadRequest &                             request,
                      const std::function<void(SMSMImageReadChannel &)> &      read,
                      const std::function<void *(const SMSMImageGeometry &)> & allocate)
{
  const std::string & path = request.path;
  const char *        inProcess = std::getenv("SMSM_READ_IMAGES_IN_PROCESS");
  if (inProcess != nullptr && std::string(inProcess) == "1")
  {
    DirectChannel channel(allocate);
    read(channel);
    return;
  }
  std::string       looked;
  const std::string program = FindReaderProgram(looked);
  if (program.empty())
  {
    itkGenericExceptionMacro("Cannot read image '" << path << "': the image reading program smsm-image-reader is not "
                                                   << "in " << looked
                                                   << "; reinstall the module, or set SMSM_IMAGE_READER to it.");
  }
  // Close-on-exec: a reader that another thread starts at the same time must not hold this pipe open.
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
  {
    itkGenericExceptionMacro("Cannot read image '" << path << "': no pipe for the reading process ("
                                                   << std::strerror(errno) << ").");
  }
  // The reader writes on its descriptor 3; dup2 onto the same number would keep the close-on-exec flag.
  if (fds[1] == 3)
  {
    const int moved = ::fcntl(fds[1], F_DUPFD_CLOEXEC, 10);
    ::close(fds[1]);
    fds[1] = moved;
  }
  const std::string        parent = std::to_string(static_cast<long>(::getpid()));
  const std::string        component = std::to_string(request.componentType);
  std::vector<std::string> arguments = { program,
                                         "3",
                                         parent,
                                         component,
                                         request.dimensionOnly ? "1" : "0",
                                         path,
                                         request.seriesUID,
                                         request.allowIrregularSliceSpacing ? "1" : "0" };
  std::vector<char *>      argv;
  for (std::string & a : arguments)
  {
    argv.push_back(&a[0]);
  }
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t          attributes;
  posix_spawn_file_actions_init(&actions);
  posix_spawnattr_init(&attributes);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 3);
  // Signals the caller ignores or blocks (Python ignores SIGPIPE) are the defaults again in the reader.
  sigset_t defaults;
  sigemptyset(&defaults);
  for (int sig : { SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGQUIT })
  {
    sigaddset(&defaults, sig);
  }
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  pid_t     child = -1;
  const int spawned = ::posix_spawn(&child, program.c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  ::close(fds[1]);
  if (spawned != 0)
  {
    ::close(fds[0]);
    itkGenericExceptionMacro("Cannot read image '" << path << "': cannot start the reading program '" << program
                                                   << "' (" << std::strerror(spawned) << ").");
  }

  // Read the records until the image is complete, an error comes, or the pipe ends.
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
  catch (const ReadInterrupted &)
  {
    ::close(fds[0]);
    Reap(child, true);
    ProcessAborted e(__FILE__, __LINE__);
    e.SetDescription("Reading image '" + path + "' was interrupted.");
    throw e;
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
