/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Test helpers (header only): temporary folders, running the smsm program, reading PNG pictures back.
#ifndef itkSMSMTestUtilities_h
#define itkSMSMTestUtilities_h

#include "itkImage.h"
#include "itkImageFileReader.h"
#include "itkPNGImageIO.h"
#include "itkRGBPixel.h"
#include "itksys/SystemTools.hxx"

#include <cstdlib>
#include <fstream>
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
};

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
