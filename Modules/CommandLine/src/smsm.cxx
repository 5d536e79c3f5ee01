/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmOptions.h"
#include "smsmOutputs.h"
#include "smsmSettingOptions.h"

#include "itkMacro.h"
#include "itkMultiThreaderBase.h"
#include "itkOutputWindow.h"
#include "itkSMSMIsolatedImageRead.h"
#include "itkSMSMMessage.h"

#include <vtkLogger.h>
#include <vtkObject.h>
#include <vtkOutputWindow.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <unistd.h>

#ifndef SMSM_VERSION
#  define SMSM_VERSION "unknown"
#endif

namespace smsm
{
namespace
{
std::multimap<int, CommandSetup> &
Registry()
{
  static std::multimap<int, CommandSetup> registry;
  return registry;
}

class NullBuffer : public std::streambuf
{
protected:
  int
  overflow(int c) override
  {
    return c;
  }
};
NullBuffer   g_NullBuffer;
std::ostream g_Null(&g_NullBuffer);

/** Output windows that print nothing: ITK's and VTK's own warnings do not reach the terminal (the commands report
 * what matters in their one-line messages). */
class SilentItkOutputWindow : public itk::OutputWindow
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(SilentItkOutputWindow);
  using Self = SilentItkOutputWindow;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  void
  DisplayText(const char *) override
  {}

protected:
  SilentItkOutputWindow() = default;
  ~SilentItkOutputWindow() override = default;
};

/** The subcommand named on the command line when it is not a known one (empty otherwise). */
std::string
UnknownCommand(const CLI::App & app, int argc, char ** argv)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string argument = argv[i];
    if (argument.empty() || argument[0] == '-')
    {
      if (argument == "--threads")
      {
        ++i;
      }
      continue;
    }
    for (const CLI::App * sub : app.get_subcommands({}))
    {
      if (sub->check_name(argument))
      {
        return {};
      }
    }
    return argument;
  }
  return {};
}

std::string
CommandNames(const CLI::App & app)
{
  std::string names;
  for (const CLI::App * sub : app.get_subcommands({}))
  {
    if (sub->get_group().empty())
    {
      continue; // hidden
    }
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  return names;
}
} // namespace

bool
RegisterCommand(int order, CommandSetup setup)
{
  Registry().emplace(order, std::move(setup));
  return true;
}

std::ostream &
Out(const GlobalOptions & global)
{
  return global.quiet ? g_Null : std::cout;
}

std::ostream &
Verbose(const GlobalOptions & global)
{
  return (global.verbose && !global.quiet) ? std::cerr : g_Null;
}

bool
IsTerminal()
{
  return ::isatty(STDERR_FILENO) != 0;
}

std::ostream &
Out(const GlobalOptions & global, bool json)
{
  return json ? std::cout : Out(global);
}

namespace
{
/** Length of the valid UTF-8 sequence starting at text[i] (1 to 4), or 0 when the bytes there are not one. */
std::size_t
Utf8SequenceLength(const std::string & text, std::size_t i)
{
  const auto          byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  std::size_t         length = 0;
  unsigned int        low = 0x80;
  unsigned int        high = 0xbf;
  if (lead >= 0xc2 && lead <= 0xdf)
  {
    length = 2;
  }
  else if (lead >= 0xe0 && lead <= 0xef)
  {
    length = 3;
    low = lead == 0xe0 ? 0xa0 : 0x80;  // no overlong forms
    high = lead == 0xed ? 0x9f : 0xbf; // no UTF-16 surrogates
  }
  else if (lead >= 0xf0 && lead <= 0xf4)
  {
    length = 4;
    low = lead == 0xf0 ? 0x90 : 0x80;
    high = lead == 0xf4 ? 0x8f : 0xbf; // at most U+10FFFF
  }
  if (length == 0 || i + length > text.size())
  {
    return 0;
  }
  if (byte(i + 1) < low || byte(i + 1) > high)
  {
    return 0;
  }
  for (std::size_t k = 2; k < length; ++k)
  {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xbf)
    {
      return 0;
    }
  }
  return length;
}
} // namespace

std::string
JsonString(const std::string & s)
{
  std::ostringstream out;
  out << '"';
  for (std::size_t i = 0; i < s.size(); ++i)
  {
    const char c = s[i];
    const auto u = static_cast<unsigned char>(c);
    switch (c)
    {
      case '"':
        out << "\\\"";
        break;
      case '\\':
        out << "\\\\";
        break;
      case '\n':
        out << "\\n";
        break;
      case '\t':
        out << "\\t";
        break;
      default:
        if (u < 0x20 || u == 0x7f)
        {
          out << "\\u" << std::hex << std::setw(4) << std::setfill('0') << static_cast<int>(u) << std::dec;
        }
        else if (u < 0x80)
        {
          out << c;
        }
        else if (const std::size_t length = Utf8SequenceLength(s, i))
        {
          out << s.substr(i, length);
          i += length - 1;
        }
        else
        {
          out << "\\ufffd"; // a byte that is not UTF-8 (a Latin-1 file name): the replacement character
        }
    }
  }
  out << '"';
  return out.str();
}

std::string
JsonNumber(double value)
{
  if (!std::isfinite(value))
  {
    return "null";
  }
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.10g", value);
  return buffer;
}

} // namespace smsm

int
main(int argc, char ** argv)
{
  smsm::InstallSignalHandlers();
  // A signal stops an image read in progress (the reading program is killed), not only the next iteration.
  itk::SMSMSetImageReadInterruptCheck(&smsm::Interrupted);
  CLI::App app{ "smsm: Stable Mass-Spring Models. Generate a model from one sample segmentation, then segment "
                "new 3D images by letting the model adapt to them." };
  app.set_version_flag("--version", std::string("smsm ") + SMSM_VERSION);
  app.require_subcommand(1);
  // The global options also work after the subcommand ("smsm segment ... --quiet").
  app.fallthrough();
  smsm::GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "Print nothing but errors");
  app.add_flag("-v,--verbose", global.verbose, "Print details of every step");
  app.add_flag("--json", global.json, "Print the command's result as JSON on standard output (also with --quiet)");
  app.add_option("--threads", global.threads, "Number of threads (0: all cores)")
    ->transform(smsm::InRange(smsm::range::Threads));
  app.add_flag("--allow-irregular-slices",
               global.allowIrregularSlices,
               "Read a DICOM series whose slices are unevenly spaced (a missing slice) at their mean spacing "
               "instead of refusing it");
  // VTK's log lines (with colour codes) and warnings never reach the terminal: the commands check what VTK would
  // complain about (writable folders, ...) and report it in one line.
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  vtkObject::GlobalWarningDisplayOff();
  // ITK's warnings (itkWarningMacro of a filter) as the program's own one-line messages, without ITK's source
  // paths and addresses; --quiet replaces this window with a silent one.
  {
    auto window = itk::SMSMOneLineOutputWindow::New();
    window->SetCallback(
      [](const std::string & line) { std::cerr << "smsm: warning: " << smsm::WithOptionNames(line) << std::endl; });
    itk::OutputWindow::SetInstance(window);
  }
  for (auto & entry : smsm::Registry())
  {
    entry.second(app, global);
  }
  app.parse_complete_callback([&global]() {
    if (global.quiet)
    {
      itk::Object::GlobalWarningDisplayOff();
      itk::OutputWindow::SetInstance(smsm::SilentItkOutputWindow::New());
    }
    if (global.threads > 0)
    {
      itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(global.threads);
      itk::MultiThreaderBase::SetGlobalMaximumNumberOfThreads(global.threads);
    }
  });
  try
  {
    app.parse(argc, argv);
  }
  catch (const CLI::CallForHelp & e)
  {
    return app.exit(e);
  }
  catch (const CLI::CallForAllHelp & e)
  {
    return app.exit(e);
  }
  catch (const CLI::CallForVersion & e)
  {
    return app.exit(e);
  }
  catch (const CLI::ParseError & e)
  {
    const std::string unknown = smsm::UnknownCommand(app, argc, argv);
    if (!unknown.empty())
    {
      std::cerr << "smsm: usage error: unknown command '" << smsm::Printable(unknown, 40)
                << "'; commands are: " << smsm::CommandNames(app) << " (see smsm --help)" << std::endl;
      return 2;
    }
    std::cerr << "smsm: usage error: " << itk::SMSMOneLineMessage(e.what()) << " (see smsm --help)" << std::endl;
    return 2;
  }
  catch (const itk::ExceptionObject & e)
  {
    // The library names settings ("placement = rest"); the program's users know them as options.
    std::cerr << "smsm: error: " << smsm::WithOptionNames(itk::SMSMOneLineMessage(e.GetDescription())) << std::endl;
    return 1;
  }
  catch (const std::bad_alloc &)
  {
    std::cerr << "smsm: error: out of memory; give smaller inputs or parameters (see Documentation/Limits.md)"
              << std::endl;
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << "smsm: error: " << itk::SMSMOneLineMessage(e.what()) << std::endl;
    return 1;
  }
  // What went to standard output (JSON, a summary) may have been redirected to a file on a full disk.
  errno = 0;
  std::cout.flush();
  if (std::fflush(stdout) != 0 || std::ferror(stdout) != 0 || !std::cout)
  {
    const int error = errno;
    std::cerr << "smsm: error: cannot write to standard output"
              << (error != 0 ? std::string(": ") + std::strerror(error) : std::string())
              << "; the printed output is incomplete" << std::endl;
    return 1;
  }
  return 0;
}
