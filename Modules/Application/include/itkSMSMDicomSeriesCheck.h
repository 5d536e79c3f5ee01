/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMDicomSeriesCheck_h
#define itkSMSMDicomSeriesCheck_h

#include <string>
#include <vector>

namespace itk
{

/** The files of the DICOM series of `folder` that SMSMReadImage reads, in GDCM's order (sorted along the slice
 * normal). With `seriesUID` empty the folder must hold exactly one series; otherwise the series is named by its
 * SeriesInstanceUID (or by GDCM's series identifier). A SeriesInstanceUID whose files GDCM splits into several
 * series (slices of different sizes, thickness or numbers) is refused.
 *
 * Throws an itk::ExceptionObject naming the folder when it holds no series, when it holds several and none is
 * named (the message lists every SeriesInstanceUID in full with its number of slices, so that the user can copy
 * one), when the named one is not there, or when one series mixes slices GDCM tells apart.
 * \ingroup StableMassSpringModels */
std::vector<std::string>
SMSMSelectDicomSeries(const std::string & folder, const std::string & seriesUID);

/** Checks the files of one DICOM series before ITK stacks them into a volume, where ITK and GDCM would read
 * silently wrong data:
 * - every file: Rows, Columns, BitsAllocated and SamplesPerPixel given; a native (uncompressed) pixel data
 *   element of exactly Rows x Columns x frames x samples x BitsAllocated / 8 bytes (one byte of padding
 *   allowed), so a slice cut short or Rows/Columns that do not match the data are refused; with a compressed
 *   (encapsulated) transfer syntax, pixel data stored as fragments (a JPEG syntax over raw data is refused);
 *   in a series of several files, ImagePositionPatient (3 finite numbers), ImageOrientationPatient (6 finite
 *   numbers: two orthogonal unit vectors, within 1e-3) and PixelSpacing (2 finite positive numbers) present and
 *   valid (a single, perhaps multi-frame, file keeps its geometry checks to ITK's reading);
 * - the series: every slice with the first one's Rows, Columns, bits, samples, pixel representation,
 *   orientation (within 1e-3) and PixelSpacing (within 0.1%); slice positions that advance along the slice
 *   normal with no in-plane shift (within 5% of a pixel); no two slices at the same position; and, unless
 *   `allowIrregularSliceSpacing`, steps between neighbouring slices equal within 1% (and 0.005 mm), so a
 *   missing slice is found. With `allowIrregularSliceSpacing` the slices are stacked at their mean spacing
 *   (the distance from the first to the last over the number of steps), as ITK does.
 *
 * Throws an itk::ExceptionObject that names `folder` and the file at fault, says what is wrong and what to do.
 * Run it where a malformed file may crash GDCM (SMSMReadImage runs it in its reading process).
 * \ingroup StableMassSpringModels */
void
SMSMCheckDicomSeries(const std::vector<std::string> & files,
                     const std::string &              folder,
                     bool                             allowIrregularSliceSpacing = false);

} // end namespace itk

#endif
