/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The ranges of every numeric option and the resource limits (kept in the library, itkSMSMOptionRanges.h, for the
// command line and the Python package alike; Documentation/Limits.md lists them, Documentation/Parameters.md gives
// their meaning), and the CLI11 validator that enforces them: a value that is
// not a finite number in its range is a usage error (exit code 2) naming the option and the range.
#ifndef smsmOptions_h
#define smsmOptions_h

#include <CLI/CLI.hpp>

#include "itkSMSMOptionRanges.h"

#include <cstddef>
#include <string>

namespace smsm
{

/** A closed range [minimum, maximum] (or (minimum, maximum] when minimumOpen), of whole numbers when whole. */
using NumberRange = itk::SMSMNumberRange;

/** Validator for a numeric option: the text must be a finite decimal number inside the range ("1e3" is a whole
 * number; "010" is ten; "0x10" is refused). It rewrites the text to a plain form CLI11 converts exactly, so use it
 * with transform(), not check(). */
CLI::Validator
InRange(const NumberRange & range);

/** Checks a value given in code (for numbers parsed from lists such as X,Y,Z); throws CLI::ValidationError. */
void
CheckInRange(double value, const NumberRange & range, const std::string & option);

/** "[0, 1e+06]", "(0, 1000]", "whole numbers in [1, 1024]". */
std::string
RangeText(const NumberRange & range);

/** A number in a short form (%g, 6 significant digits): never 300 digits. */
std::string
ShortNumber(double value);

/** Text from a user or a file, safe to print: non-printable bytes as '?', at most maxLength characters. */
std::string
Printable(const std::string & text, std::size_t maxLength = 60);

// The ranges and limits live in the library (itkSMSMOptionRanges.h), where the Python package reads them too.
namespace range = itk::SMSMRange;

namespace limits
{
using itk::SMSMLimit::MaximumMasses;
using itk::SMSMLimit::MaximumSurfaceFaces;
/** Share of the physical memory a command may plan to use for its images. */
inline constexpr double MemoryShare = 0.75;
/** Working memory of a phantom, per voxel: float image, two label images and the blur's buffers. */
inline constexpr double PhantomBytesPerVoxel = 24.0;
} // namespace limits

/** Physical memory of this machine in bytes (0 when unknown). */
double
PhysicalMemory();

/** Throws smsm::CommandError when `bytes` exceed the share of the physical memory a command may use. */
void
CheckMemory(double bytes, const std::string & what);

} // namespace smsm

#endif
