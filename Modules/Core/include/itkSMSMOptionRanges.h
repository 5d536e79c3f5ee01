/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMOptionRanges_h
#define itkSMSMOptionRanges_h

#include <cstddef>
#include <string>
#include <vector>

namespace itk
{

/** A closed range [minimum, maximum] (or (minimum, maximum] when minimumOpen), of whole numbers when whole.
 * \ingroup StableMassSpringModels */
struct SMSMNumberRange
{
  double minimum;
  double maximum;
  bool   minimumOpen;
  bool   whole;
};

/** The ranges of the numeric settings, in one place for the smsm program and the Python package (and
 * Documentation/Limits.md, which lists them).
 * \ingroup StableMassSpringModels */
namespace SMSMRange
{
// Global settings.
inline constexpr SMSMNumberRange Threads{ 0, 1024, false, true };
// Region marking (the generation settings' own ranges are in their table, SMSMGenerationSettings::Table()).
inline constexpr SMSMNumberRange Label{ -1e9, 1e9, false, false };
inline constexpr SMSMNumberRange MinimumComponent{ 0, 1e12, false, false }; // mm^3
// Phantoms and the demo.
inline constexpr SMSMNumberRange Seed{ 0, 4294967295.0, false, true };
inline constexpr SMSMNumberRange PhantomSize{ 1, 1024, false, true };
inline constexpr SMSMNumberRange DemoSize{ 16, 512, false, true };
inline constexpr SMSMNumberRange Spacing{ 0, 100, true, false }; // mm
inline constexpr SMSMNumberRange Scale{ 0, 100, true, false };
inline constexpr SMSMNumberRange Angle{ -360, 360, false, false };       // degrees
inline constexpr SMSMNumberRange Translation{ -1e4, 1e4, false, false }; // mm
inline constexpr SMSMNumberRange Deformation{ 0, 100, false, false };    // mm
inline constexpr SMSMNumberRange DefectFraction{ 0, 0.99, false, false };
inline constexpr SMSMNumberRange Noise{ 0, 10, false, false };
inline constexpr SMSMNumberRange Blur{ 0, 100, false, false }; // mm FWHM
inline constexpr SMSMNumberRange Gaps{ 0, 32, false, true };
// Rendering.
inline constexpr SMSMNumberRange PictureSize{ 16, 8192, false, true }; // pixels
inline constexpr SMSMNumberRange Colour{ 0, 255, false, false };
} // namespace SMSMRange

/** Resource limits (Documentation/Limits.md).
 * \ingroup StableMassSpringModels */
namespace SMSMLimit
{
/** Largest surface a model may have (a face takes about 34 bytes in the model file: 1e6 faces ~ 34 MB). */
inline constexpr double MaximumSurfaceFaces = 1e6;
/** Largest number of volumetric sensors (masses) a model may have. */
inline constexpr double MaximumMasses = 1e6;
} // namespace SMSMLimit

/** One numeric setting as both front ends name it: the smsm command and option ("generate", "--surface-faces";
 * command "" for a global option) and the Python function and keyword ("generate", "surface_faces"; empty when
 * Python has no such setting).
 * \ingroup StableMassSpringModels */
struct SMSMOptionRange
{
  const char *    command;
  const char *    option;
  const char *    pythonFunction;
  const char *    pythonName;
  SMSMNumberRange range;
};

/** The numeric options of the smsm program that are not settings of generation or segmentation (those are in
 * SMSMGenerationSettings::Table() and SMSMSegmentationSettings::Table()), with their ranges; the Python package
 * checks its keywords against the same entries. */
const std::vector<SMSMOptionRange> &
SMSMOptionRanges();

/** Empty when the value is in the range, else what is wrong ("1e+09 is out of range; give a whole number in
 * [4, 1e+06]"). */
std::string
SMSMRangeProblem(double value, const SMSMNumberRange & range);

/** Reads a decimal number ("10", "-2.5", "1e3", "010" is ten): no hexadecimal, no spaces, no trailing text.
 * Returns an empty string and sets value, or says what is wrong; "nan" and "inf" are read (and then refused by
 * SMSMRangeProblem as not finite). */
std::string
SMSMParseDecimal(const std::string & text, double & value);

/** "[0, 1e+06]", "(0, 1000]", "a whole number in [1, 1024]". */
std::string
SMSMRangeText(const SMSMNumberRange & range);

} // end namespace itk

#endif
