/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Subcommands register themselves: each smsm*Command.cxx file defines one (or a few) with
// SMSM_REGISTER_COMMAND, and main() adds them in their order.
#ifndef smsmCommand_h
#define smsmCommand_h

#include <CLI/CLI.hpp>

#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>

namespace smsm
{

/** Options every subcommand understands. */
struct GlobalOptions
{
  bool quiet{ false };
  bool verbose{ false };
  int  threads{ 0 };
  /** Read a DICOM series whose slices are unevenly spaced at their mean spacing instead of refusing it. */
  bool allowIrregularSlices{ false };
  /** Print the command's result as one JSON object on standard output (also with --quiet). */
  bool json{ false };
};

/** A runtime error of a subcommand: main() prints its one-line message and exits with 1. */
class CommandError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

using CommandSetup = std::function<void(CLI::App & app, const GlobalOptions & global)>;

/** Registers a subcommand; `order` decides where it appears in --help. */
bool
RegisterCommand(int order, CommandSetup setup);

/** Prints unless --quiet. */
std::ostream &
Out(const GlobalOptions & global);
/** Where requested JSON goes: standard output even with --quiet (which silences the text, not what was asked
 * for); the text output (Out) otherwise. */
std::ostream &
Out(const GlobalOptions & global, bool json);
/** Prints only with --verbose. */
std::ostream &
Verbose(const GlobalOptions & global);

/** True when standard error is a terminal (progress bars are shown only then). */
bool
IsTerminal();

/** JSON string literal for s: valid UTF-8 is kept, control characters are escaped, and each byte that is not
 * part of valid UTF-8 (a Latin-1 file name) becomes U+FFFD, so that every JSON parser reads the output. */
std::string
JsonString(const std::string & s);

/** A JSON number (10 significant digits), or null for NaN and infinities, which JSON cannot hold. */
std::string
JsonNumber(double value);

/** While alive, SIGINT (Ctrl-C), SIGTERM and SIGHUP only set a flag (Interrupted()) instead of ending the process,
 * so a long step can stop cleanly: an observer of the filter's progress turns the flag into AbortGenerateData, the
 * filter throws itk::ProcessAborted, and the command writes no output. Without a guard (or at a second signal) the
 * handler removes the temporaries of the command's OutputTransaction and exits with 1 (smsmOutputs.h). Guards
 * nest. */
class InterruptGuard
{
public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard &) = delete;
  InterruptGuard &
  operator=(const InterruptGuard &) = delete;
};

/** True when SIGINT, SIGTERM or SIGHUP arrived while an InterruptGuard was alive. */
bool
Interrupted();

/** Throws itk::ProcessAborted with "smsm <command>: interrupted; no output file was written." */
[[noreturn]] void
ThrowInterrupted(const std::string & command);

} // namespace smsm

#define SMSM_REGISTER_COMMAND_CONCAT2(a, b) a##b
#define SMSM_REGISTER_COMMAND_CONCAT(a, b) SMSM_REGISTER_COMMAND_CONCAT2(a, b)
/** Usage at file scope: SMSM_REGISTER_COMMAND(20, [](CLI::App & app, const smsm::GlobalOptions & g) { ... }); */
#define SMSM_REGISTER_COMMAND(order, ...)                                                                              \
  static const bool SMSM_REGISTER_COMMAND_CONCAT(smsmRegistered, __LINE__) = ::smsm::RegisterCommand(order, __VA_ARGS__)

#endif
