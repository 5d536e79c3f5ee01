/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Test helpers (header only): exception messages, temporary folders, running the smsm program, reading PNG pictures
// back.
#ifndef itkSMSMTestUtilities_h
#define itkSMSMTestUtilities_h

#include "itkImage.h"
#include "itkImageFileReader.h"
#include "itkPNGImageIO.h"
#include "itkRGBPixel.h"
#include "itkSMSMMessage.h"
#include "itksys/SystemTools.hxx"

#include <csignal>
#include <cstdlib>
#include <fcntl.h>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace itk
{
namespace SMSMTest
{

/** A fresh folder under the system's temporary folder, removed by the destructor. */
class TemporaryFolder
{
public:
  explicit TemporaryFolder(const std::string & prefix = "smsm-test")
  {
    const char *      base = std::getenv("TMPDIR");
    std::string       pattern = std::string(base && base[0] ? base : "/tmp") + "/" + prefix + "-XXXXXX";
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (::mkdtemp(buffer.data()) != nullptr)
    {
      m_Path = buffer.data();
    }
  }
  ~TemporaryFolder()
  {
    if (!m_Path.empty() && std::getenv("SMSM_KEEP_TEST_FILES") == nullptr)
    {
      itksys::SystemTools::RemoveADirectory(m_Path);
    }
  }
  TemporaryFolder(const TemporaryFolder &) = delete;
  TemporaryFolder &
  operator=(const TemporaryFolder &) = delete;
  const std::string &
  Path() const
  {
    return m_Path;
  }
  std::string
  File(const std::string & name) const
  {
    return m_Path + "/" + name;
  }

private:
  std::string m_Path;
};

/** Result of running a shell command: exit code (or -1 when killed) and the combined output. */
struct CommandResult
{
  int         exitCode{ -1 };
  std::string output;
  /** RunCommandAndSignal: the marker came and the signal was sent. */
  bool signalled{ false };
};

/** The one-line message (as the front ends show it) of the itk::ExceptionObject that `call` throws, or "(no
 * exception)". */
inline std::string
ExceptionMessage(const std::function<void()> & call)
{
  try
  {
    call();
  }
  catch (const ExceptionObject & e)
  {
    return SMSMOneLineMessage(e.GetDescription());
  }
  return "(no exception)";
}

inline std::string
ReadTextFile(const std::string & file)
{
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/** Runs `command` with /bin/sh, stdout and stderr captured into a file in `folder`. */
inline CommandResult
RunCommand(const std::string & command, const std::string & folder)
{
  const std::string log = folder + "/command-output.txt";
  const int         status = std::system((command + " > '" + log + "' 2>&1").c_str());
  CommandResult     result;
  if (status != -1 && WIFEXITED(status))
  {
    result.exitCode = WEXITSTATUS(status);
  }
  result.output = ReadTextFile(log);
  return result;
}

/** Runs `command` with /bin/sh (exec: the signal reaches the program itself) in `folder`, its standard output and
 * error into `log`, and sends `signal` once `marker` appears in that output: at a point the program says it has
 * reached, so the signal comes during the work that follows the marker whatever the machine's speed, and never
 * before the program set its handlers. exitCode is the program's exit status, 128 + the signal that ended it, or
 * -1 when it did not end (it is then killed: a guard against a hang of 5 minutes before the marker and 2 minutes
 * after it, not a measure of speed). signalled is false when the program ended before the marker. */
inline CommandResult
RunCommandAndSignal(const std::string & command,
                    const std::string & folder,
                    const std::string & marker,
                    int                 signal,
                    const std::string & log)
{
  std::ofstream(log, std::ios::trunc).close(); // no earlier text can be taken for the marker
  const pid_t child = ::fork();
  if (child == 0)
  {
    const int out = ::open(log.c_str(), O_WRONLY | O_TRUNC);
    if (out < 0 || ::chdir(folder.c_str()) != 0)
    {
      ::_exit(127);
    }
    ::dup2(out, STDOUT_FILENO);
    ::dup2(out, STDERR_FILENO);
    ::execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char *>(nullptr));
    ::_exit(127);
  }
  CommandResult result;
  int           status = 0;
  int           waited = 0; // in steps of 5 ms
  for (;;)
  {
    if (::waitpid(child, &status, WNOHANG) == child)
    {
      result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    if (!result.signalled && ReadTextFile(log).find(marker) != std::string::npos)
    {
      ::kill(child, signal);
      result.signalled = true;
      waited = 0;
    }
    if (++waited > (result.signalled ? 24000 : 60000))
    {
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      break;
    }
    ::usleep(5000);
  }
  result.output = ReadTextFile(log);
  return result;
}

inline bool
ProgramInPath(const std::string & program)
{
  return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0;
}

using RGBImageType = Image<RGBPixel<unsigned char>, 2>;

/** Reads a PNG with ITK's PNG reader (set explicitly: the PNG factory need not be registered). */
inline RGBImageType::Pointer
ReadPNG(const std::string & file)
{
  auto reader = ImageFileReader<RGBImageType>::New();
  reader->SetImageIO(PNGImageIO::New());
  reader->SetFileName(file);
  reader->Update();
  return reader->GetOutput();
}

/** Number of pixels that differ from `background` by more than `tolerance` in some channel. */
inline std::size_t
CountDifferentPixels(const RGBImageType * image, const RGBPixel<unsigned char> & background, int tolerance = 8)
{
  std::size_t       count = 0;
  const std::size_t n = image->GetLargestPossibleRegion().GetNumberOfPixels();
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto & p = image->GetBufferPointer()[i];
    for (unsigned int c = 0; c < 3; ++c)
    {
      if (std::abs(static_cast<int>(p[c]) - static_cast<int>(background[c])) > tolerance)
      {
        ++count;
        break;
      }
    }
  }
  return count;
}

/** Number of pixels exactly of this colour. */
inline std::size_t
CountColour(const RGBImageType * image, unsigned char r, unsigned char g, unsigned char b)
{
  std::size_t       count = 0;
  const std::size_t n = image->GetLargestPossibleRegion().GetNumberOfPixels();
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto & p = image->GetBufferPointer()[i];
    count += (p[0] == r && p[1] == g && p[2] == b);
  }
  return count;
}

} // namespace SMSMTest
} // namespace itk

#endif
