/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The ranges of every numeric option and the resource limits, in one place (Documentation/Limits.md lists them,
// Documentation/Parameters.md gives their meaning), and the CLI11 validator that enforces them: a value that is
// not a finite number in its range is a usage error (exit code 2) naming the option and the range.
#ifndef smsmOptions_h
#define smsmOptions_h

#include <CLI/CLI.hpp>

#include <cstddef>
#include <string>

namespace smsm
{

/** A closed range [minimum, maximum] (or (minimum, maximum] when minimumOpen), of whole numbers when whole. */
struct NumberRange
{
  double minimum;
  double maximum;
  bool   minimumOpen;
  bool   whole;
};

/** Validator for a numeric option: the text must be a finite number inside the range. */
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

namespace range
{
// Global options.
inline constexpr NumberRange Threads{ 0, 1024, false, true };
// segment
inline constexpr NumberRange Iterations{ 0, 100000000, false, true };
inline constexpr NumberRange Weight{ 0, 1e6, false, false }; // spring, torsion, intensity, contour weights
inline constexpr NumberRange Damping{ 0, 1e6, false, false };
inline constexpr NumberRange TimeStep{ 1e-9, 1e6, false, false }; // the filter's own clamp
inline constexpr NumberRange MaximumScaleChange{ 0, 10, false, false };
inline constexpr NumberRange ProfileCorrelation{ -1, 0.99, false, false };
// generate and mark-regions
inline constexpr NumberRange Label{ -1e9, 1e9, false, false };
inline constexpr NumberRange SensorSpacing{ 0, 1000, true, false }; // mm
inline constexpr NumberRange Intensity{ -1e30, 1e30, false, false };
inline constexpr NumberRange Tolerance{ 0, 1e30, false, false };
inline constexpr NumberRange PruneFactor{ 1, 100, false, false };
inline constexpr NumberRange MinimumComponent{ 0, 1e12, false, false }; // mm^3
inline constexpr NumberRange Polarity{ -1, 1, false, true };
inline constexpr NumberRange SurfaceEdge{ 0, 1000, true, false }; // mm
inline constexpr NumberRange SurfaceFaces{ 4, 1e6, false, true }; // = limits::MaximumSurfaceFaces
// phantom and demo
inline constexpr NumberRange Seed{ 0, 4294967295.0, false, true };
inline constexpr NumberRange PhantomSize{ 1, 1024, false, true };
inline constexpr NumberRange DemoSize{ 16, 512, false, true };
inline constexpr NumberRange Spacing{ 0, 100, true, false }; // mm
inline constexpr NumberRange Scale{ 0, 100, true, false };
inline constexpr NumberRange Angle{ -360, 360, false, false };       // degrees
inline constexpr NumberRange Translation{ -1e4, 1e4, false, false }; // mm
inline constexpr NumberRange Deformation{ 0, 100, false, false };    // mm
inline constexpr NumberRange DefectFraction{ 0, 0.99, false, false };
inline constexpr NumberRange Noise{ 0, 10, false, false };
inline constexpr NumberRange Blur{ 0, 100, false, false }; // mm FWHM
inline constexpr NumberRange Gaps{ 0, 32, false, true };
// render, render-slices
inline constexpr NumberRange PictureSize{ 16, 8192, false, true }; // pixels
inline constexpr NumberRange Colour{ 0, 255, false, false };
} // namespace range

namespace limits
{
/** Largest surface a model may have (a face takes about 34 bytes in the model file: 1e6 faces ~ 34 MB). */
inline constexpr double MaximumSurfaceFaces = 1e6;
/** Largest number of volumetric sensors (masses) a model may have. */
inline constexpr double MaximumMasses = 1e6;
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
