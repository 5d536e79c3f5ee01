/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmOptions.h"
#include "smsmOutputs.h"

#include "itkMacro.h"
#include "itkMultiThreaderBase.h"
#include "itkOutputWindow.h"
#include "itkSMSMMessage.h"

#include <vtkLogger.h>
#include <vtkObject.h>
#include <vtkOutputWindow.h>

#include <algorithm>
#include <cctype>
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

std::string
JsonString(const std::string & s)
{
  std::ostringstream out;
  out << '"';
  for (const char c : s)
  {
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
        if (static_cast<unsigned char>(c) < 0x20)
        {
          out << "\\u" << std::hex << std::setw(4) << std::setfill('0') << static_cast<int>(c) << std::dec;
        }
        else
        {
          out << c;
        }
    }
  }
  out << '"';
  return out.str();
}

} // namespace smsm

int
main(int argc, char ** argv)
{
  smsm::InstallSignalHandlers();
  CLI::App app{ "smsm: Stable Mass-Spring Models. Generate a model from one sample segmentation, then segment "
                "new 3D images by letting the model adapt to them." };
  app.set_version_flag("--version", std::string("smsm ") + SMSM_VERSION);
  app.require_subcommand(1);
  // The global options also work after the subcommand ("smsm segment ... --quiet").
  app.fallthrough();
  smsm::GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "Print nothing but errors");
  app.add_flag("-v,--verbose", global.verbose, "Print details of every step");
  app.add_option("--threads", global.threads, "Number of threads (0: all cores)")
    ->check(smsm::InRange(smsm::range::Threads));
  // VTK's log lines (with colour codes) and warnings never reach the terminal: the commands check what VTK would
  // complain about (writable folders, ...) and report it in one line.
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  vtkObject::GlobalWarningDisplayOff();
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
    std::cerr << "smsm: error: " << itk::SMSMOneLineMessage(e.GetDescription()) << std::endl;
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
  return 0;
}
