/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMLandmarkFile_h
#define itkSMSMLandmarkFile_h

#include "itkPoint.h"

#include <cstddef>
#include <string>
#include <vector>

namespace itk
{

/** The most landmarks one landmark file may hold. Landmarks are a handful of hand-placed points that fix
 * the initial transform of a segmentation; a file with more than this is not a landmark file (an image or
 * a point cloud given by mistake) and is refused up front. */
constexpr std::size_t SMSMMaximumNumberOfLandmarks = 100000;

/** Parses the text of a landmark file: one landmark per line, "x,y,z" in millimetres (physical space).
 *
 * - Fields are separated by ',', ';', a tab, or spaces; spaces around a separator are ignored, and one
 *   trailing separator is allowed ("1,2,3,"). Two separators with nothing between them ("1,,2,3") are an
 *   error, not a skipped column. A field may be in double quotes ("1.5").
 * - Numbers are decimal floating point in the C locale ("-2.5", "1e-3", "+4"); NaN, infinity, numbers out
 *   of the range of double, hexadecimal and numbers followed by other characters ("3mm") are refused.
 * - Lines end with "\n", "\r\n" or "\r"; line numbers in messages count from 1 on that basis. A UTF-8 byte
 *   order mark at the start is skipped.
 * - Blank lines are skipped; '#' starts a comment that runs to the end of the line (a line starting with
 *   '#' is a comment line).
 * - The first line with content is a header and is skipped when none of its fields is a number (for
 *   example "x,y,z" or "x_mm;y_mm;z_mm"). A first line with a number in it is data and must be valid:
 *   "1,2" is an error, not a header.
 * - Every other line must hold exactly three finite numbers.
 *
 * Throws itk::ExceptionObject naming sourceName and the line, for example
 * "Landmark file 'a.csv', line 3: expected three numbers x,y,z (mm), found '1,2'.", when a line is not three
 * numbers; "Landmark file 'a.csv' holds no landmarks (x,y,z lines)." when there are none; and a message
 * naming SMSMMaximumNumberOfLandmarks when there are more than that.
 * \ingroup StableMassSpringModels */
std::vector<Point<double, 3>>
ParseSMSMLandmarks(const std::string & text, const std::string & sourceName);

/** Reads a landmark file (see ParseSMSMLandmarks for the format). Throws itk::ExceptionObject
 * "Cannot read landmark file '...': no such file or not readable." when the file cannot be opened or is a
 * folder, and refuses a file larger than any landmark file (more than 64 MiB) without reading it.
 * \ingroup StableMassSpringModels */
std::vector<Point<double, 3>>
ReadSMSMLandmarks(const std::string & fileName);

} // end namespace itk

#endif
