/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"

#include "itkMacro.h"
#include "itkMultiThreaderBase.h"

#include <algorithm>
#include <csignal>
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

std::string
OneLine(std::string text)
{
  // ITK prefixes exception descriptions with "ITK ERROR: " and often "ClassName(0x...): ".
  const std::string prefix = "ITK ERROR: ";
  if (text.compare(0, prefix.size(), prefix) == 0)
  {
    text.erase(0, prefix.size());
  }
  const auto open = text.find("(0x");
  const auto close = text.find("): ");
  if (open != std::string::npos && close != std::string::npos && open < close && text.find(' ') > open)
  {
    text.erase(0, close + 3);
  }
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && (text.back() == ' ' || text.back() == '.'))
  {
    text.pop_back();
  }
  return text;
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

namespace
{
volatile std::sig_atomic_t g_Interrupted = 0;

extern "C" void
OnInterrupt(int)
{
  g_Interrupted = 1;
}
} // namespace

InterruptGuard::InterruptGuard()
    : m_Int(std::signal(SIGINT, OnInterrupt))
    , m_Term(std::signal(SIGTERM, OnInterrupt))
{
  g_Interrupted = 0;
}

InterruptGuard::~InterruptGuard()
{
  std::signal(SIGINT, m_Int == SIG_ERR ? SIG_DFL : m_Int);
  std::signal(SIGTERM, m_Term == SIG_ERR ? SIG_DFL : m_Term);
  g_Interrupted = 0;
}

bool
Interrupted()
{
  return g_Interrupted != 0;
}

void
ThrowInterrupted(const std::string & command)
{
  itk::ProcessAborted e(__FILE__, __LINE__);
  e.SetDescription("smsm " + command + ": interrupted; no output file was written.");
  throw e;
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
  CLI::App app{ "smsm: Stable Mass-Spring Models. Generate a model from one sample segmentation, then segment "
                "new 3D images by letting the model adapt to them." };
  app.set_version_flag("--version", std::string("smsm ") + SMSM_VERSION);
  app.require_subcommand(1);
  smsm::GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "Print nothing but errors");
  app.add_flag("-v,--verbose", global.verbose, "Print details of every step");
  app.add_option("--threads", global.threads, "Number of threads (0: all cores)")->check(CLI::NonNegativeNumber);
  for (auto & entry : smsm::Registry())
  {
    entry.second(app, global);
  }
  app.parse_complete_callback([&global]() {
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
    std::cerr << "smsm: usage error: " << smsm::OneLine(e.what()) << " (see smsm --help)" << std::endl;
    return 2;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "smsm: error: " << smsm::OneLine(e.GetDescription()) << std::endl;
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << "smsm: error: " << smsm::OneLine(e.what()) << std::endl;
    return 1;
  }
  return 0;
}
