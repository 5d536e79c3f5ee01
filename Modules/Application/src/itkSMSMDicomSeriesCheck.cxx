/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMDicomSeriesCheck.h"

#include "itkGDCMSeriesFileNames.h"
#include "itkMacro.h"

#include "gdcmAttribute.h"
#include "gdcmReader.h"
#include "gdcmSequenceOfFragments.h"
#include "gdcmTransferSyntax.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

namespace itk
{
namespace
{
/** What the checks need of one slice file. */
struct DicomSlice
{
  std::string           file;
  unsigned int          rows = 0;
  unsigned int          columns = 0;
  unsigned int          bitsAllocated = 0;
  unsigned int          samples = 0;
  unsigned int          representation = 0;
  std::array<double, 3> position{};
  std::array<double, 6> orientation{};
  std::array<double, 2> spacing{};
};

std::string
Trimmed(std::string text)
{
  while (!text.empty() && (text.back() == ' ' || text.back() == '\0'))
  {
    text.pop_back();
  }
  const std::size_t first = text.find_first_not_of(' ');
  return first == std::string::npos ? std::string() : text.substr(first);
}

/** The text of an element of `dataSet`, trimmed; empty when it is absent or has no value. */
std::string
ElementText(const gdcm::DataSet & dataSet, const gdcm::Tag & tag)
{
  if (!dataSet.FindDataElement(tag))
  {
    return {};
  }
  const gdcm::ByteValue * value = dataSet.GetDataElement(tag).GetByteValue();
  return value == nullptr || value->GetPointer() == nullptr
           ? std::string()
           : Trimmed(std::string(value->GetPointer(), value->GetLength()));
}

/** The SeriesInstanceUID of a file (empty when it has none or cannot be read). */
std::string
SeriesInstanceUID(const std::string & file)
{
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  const std::set<gdcm::Tag> tags = { gdcm::Tag(0x0020, 0x000e) };
  if (!reader.ReadSelectedTags(tags))
  {
    return {};
  }
  return ElementText(reader.GetFile().GetDataSet(), gdcm::Tag(0x0020, 0x000e));
}

/** The numbers of a multi-valued decimal string (DS) element; false unless it holds exactly `n` finite numbers. */
template <std::size_t N>
bool
ParseNumbers(const std::string & text, std::array<double, N> & values)
{
  std::size_t start = 0;
  for (std::size_t i = 0; i < N; ++i)
  {
    const std::size_t end = std::min(text.find('\\', start), text.size());
    const std::string item = Trimmed(text.substr(start, end - start));
    char *            stop = nullptr;
    values[i] = std::strtod(item.c_str(), &stop);
    if (item.empty() || stop == nullptr || *stop != '\0' || !std::isfinite(values[i]))
    {
      return false;
    }
    if (i + 1 < N && end == text.size())
    {
      return false;
    }
    start = end + 1;
  }
  return start > text.size();
}

[[noreturn]] void
Refuse(const std::string & folder, const std::string & file, const std::string & what, const std::string & todo)
{
  itkGenericExceptionMacro("Cannot read image folder '" << folder << "': its DICOM file '" << file << "' " << what
                                                        << "; " << todo << ".");
}

/** The bytes of a native pixel data element of declared length `length` that `file` holds: its element header is
 * found by its tag and length (GDCM keeps the declared length of a value cut short by the end of the file). */
std::uint64_t
PixelBytesInFile(const std::string & file, const gdcm::TransferSyntax & syntax, std::uint32_t length)
{
  std::ifstream     stream(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(stream)), std::istreambuf_iterator<char>());
  const bool        big = syntax.GetSwapCode() == gdcm::SwapCode::BigEndian;
  const bool        explicitVR = syntax.GetNegociatedType() == gdcm::TransferSyntax::Explicit;
  const std::string tag = big ? std::string("\x7f\xe0\x00\x10", 4) : std::string("\xe0\x7f\x10\x00", 4);
  const std::size_t header = explicitVR ? 12 : 8;
  for (std::size_t at = bytes.find(tag); at != std::string::npos; at = bytes.find(tag, at + 1))
  {
    if (at + header > bytes.size())
    {
      break;
    }
    std::uint32_t declared = 0;
    for (std::size_t i = 0; i < 4; ++i)
    {
      const auto byte = static_cast<unsigned char>(bytes[at + header - 4 + (big ? i : 3 - i)]);
      declared = (declared << 8) | byte;
    }
    const bool vr = !explicitVR || (bytes[at + 4] == 'O' && (bytes[at + 5] == 'W' || bytes[at + 5] == 'B'));
    if (vr && declared == length)
    {
      return bytes.size() - (at + header);
    }
  }
  return length;
}

/** Reads one file of the series and checks what ITK would read silently wrong in it alone. The geometry elements
 * are required of the slices of a series of several files (ITK builds the volume from them); a single file, which
 * may be a multi-frame image with its geometry per frame, is left to ITK's own checks. */
DicomSlice
ReadSlice(const std::string & file, const std::string & folder, bool requireGeometry = true)
{
  const std::string replace = "replace the file or remove it from the folder";
  gdcm::Reader      reader;
  reader.SetFileName(file.c_str());
  if (!reader.Read())
  {
    Refuse(folder, file, "cannot be read to its end (it is cut short or damaged)", replace);
  }
  const gdcm::File &           dicom = reader.GetFile();
  const gdcm::DataSet &        dataSet = dicom.GetDataSet();
  const gdcm::TransferSyntax & syntax = dicom.GetHeader().GetDataSetTransferSyntax();
  DicomSlice                   slice;
  slice.file = file;
  gdcm::Attribute<0x0028, 0x0010> rows{};
  gdcm::Attribute<0x0028, 0x0011> columns{};
  gdcm::Attribute<0x0028, 0x0100> bits{};
  gdcm::Attribute<0x0028, 0x0002> samples{};
  gdcm::Attribute<0x0028, 0x0103> representation{};
  for (const gdcm::Tag & tag : { rows.GetTag(), columns.GetTag(), bits.GetTag() })
  {
    if (!dataSet.FindDataElement(tag) || dataSet.GetDataElement(tag).IsEmpty())
    {
      Refuse(folder, file, "has no Rows, Columns or BitsAllocated", replace);
    }
  }
  rows.SetFromDataSet(dataSet);
  columns.SetFromDataSet(dataSet);
  bits.SetFromDataSet(dataSet);
  samples.SetValue(1);
  if (dataSet.FindDataElement(samples.GetTag()) && !dataSet.GetDataElement(samples.GetTag()).IsEmpty())
  {
    samples.SetFromDataSet(dataSet);
  }
  if (dataSet.FindDataElement(representation.GetTag()) && !dataSet.GetDataElement(representation.GetTag()).IsEmpty())
  {
    representation.SetFromDataSet(dataSet);
  }
  slice.rows = rows.GetValue();
  slice.columns = columns.GetValue();
  slice.bitsAllocated = bits.GetValue();
  slice.samples = samples.GetValue();
  slice.representation = representation.GetValue();
  if (slice.rows == 0 || slice.columns == 0 || slice.samples == 0 ||
      (slice.bitsAllocated != 1 && (slice.bitsAllocated == 0 || slice.bitsAllocated % 8 != 0)))
  {
    std::ostringstream what;
    what << "has Rows " << slice.rows << ", Columns " << slice.columns << ", BitsAllocated " << slice.bitsAllocated
         << " and SamplesPerPixel " << slice.samples << ", which describe no image";
    Refuse(folder, file, what.str(), replace);
  }
  const std::string framesText = ElementText(dataSet, gdcm::Tag(0x0028, 0x0008));
  const long        frames = framesText.empty() ? 1 : std::strtol(framesText.c_str(), nullptr, 10);
  if (frames < 1)
  {
    Refuse(folder, file, "has NumberOfFrames '" + framesText + "'", replace);
  }

  // The pixel data: native data of exactly the size the header describes, or fragments for a compressed syntax.
  const gdcm::Tag pixelTag(0x7fe0, 0x0010);
  if (!dataSet.FindDataElement(pixelTag))
  {
    Refuse(folder, file, "has no pixel data", replace);
  }
  const gdcm::DataElement & pixels = dataSet.GetDataElement(pixelTag);
  if (syntax.IsEncapsulated())
  {
    if (pixels.GetSequenceOfFragments() == nullptr)
    {
      Refuse(folder,
             file,
             std::string("declares the compressed transfer syntax ") + gdcm::TransferSyntax::GetTSString(syntax) +
               " but holds uncompressed pixel data",
             "fix its transfer syntax or replace the file");
    }
  }
  else
  {
    const gdcm::ByteValue * value = pixels.GetByteValue();
    const std::uint64_t     needed = (static_cast<std::uint64_t>(slice.rows) * slice.columns *
                                    static_cast<std::uint64_t>(frames) * slice.samples * slice.bitsAllocated +
                                  7) /
                                 8;
    std::uint64_t held = value == nullptr ? 0 : static_cast<std::uint64_t>(value->GetLength());
    // GDCM keeps the declared length of a value cut short by the end of the file: count the bytes the file holds.
    if (value != nullptr && syntax != gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian)
    {
      held = std::min(held, PixelBytesInFile(file, syntax, value->GetLength()));
    }
    if (value == nullptr || held < needed || held > needed + 1)
    {
      std::ostringstream what;
      what << "holds " << held << " bytes of pixel data, but its Rows x Columns (" << slice.rows << " x "
           << slice.columns << ", " << frames << (frames == 1 ? " frame" : " frames") << ", " << slice.bitsAllocated
           << " bits" << (slice.samples > 1 ? ", " + std::to_string(slice.samples) + " samples" : std::string())
           << ") need " << needed << (held < needed ? ": it is cut short, or" : ":")
           << " its Rows or Columns are wrong";
      Refuse(folder, file, what.str(), replace);
    }
  }

  // The geometry ITK builds the volume from.
  if (!requireGeometry)
  {
    return slice;
  }
  const std::string position = ElementText(dataSet, gdcm::Tag(0x0020, 0x0032));
  const std::string orientation = ElementText(dataSet, gdcm::Tag(0x0020, 0x0037));
  const std::string spacing = ElementText(dataSet, gdcm::Tag(0x0028, 0x0030));
  const std::string fix = "fix the header or replace the file";
  if (!ParseNumbers(position, slice.position))
  {
    Refuse(folder, file, "has ImagePositionPatient '" + position + "', not three finite numbers", fix);
  }
  if (!ParseNumbers(orientation, slice.orientation))
  {
    Refuse(folder, file, "has ImageOrientationPatient '" + orientation + "', not six finite numbers", fix);
  }
  const auto & o = slice.orientation;
  const double rowLength = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
  const double columnLength = std::sqrt(o[3] * o[3] + o[4] * o[4] + o[5] * o[5]);
  const double dot = o[0] * o[3] + o[1] * o[4] + o[2] * o[5];
  if (std::abs(rowLength - 1.0) > 1e-3 || std::abs(columnLength - 1.0) > 1e-3 || std::abs(dot) > 1e-3)
  {
    Refuse(folder,
           file,
           "has ImageOrientationPatient '" + orientation + "', not two orthogonal unit vectors (zero or damaged)",
           fix);
  }
  if (!ParseNumbers(spacing, slice.spacing) || !(slice.spacing[0] > 0.0) || !(slice.spacing[1] > 0.0))
  {
    Refuse(folder, file, "has PixelSpacing '" + spacing + "', not two finite positive numbers", fix);
  }
  return slice;
}

/** Refuses the first slice whose size, pixel format, orientation or pixel spacing differ from the first one's. */
void
CheckAlike(const std::vector<DicomSlice> & slices, const std::string & folder)
{
  const DicomSlice & first = slices.front();
  const std::string  remove = "remove the slices that do not belong to the volume";
  for (const DicomSlice & s : slices)
  {
    if (s.rows != first.rows || s.columns != first.columns || s.bitsAllocated != first.bitsAllocated ||
        s.samples != first.samples || s.representation != first.representation)
    {
      std::ostringstream what;
      what << "is a slice of " << s.rows << " x " << s.columns << " pixels of " << s.bitsAllocated << " bits, but '"
           << first.file << "' one of " << first.rows << " x " << first.columns << " pixels of " << first.bitsAllocated
           << " bits";
      Refuse(folder, s.file, what.str(), remove);
    }
    for (std::size_t i = 0; i < 6; ++i)
    {
      if (std::abs(s.orientation[i] - first.orientation[i]) > 1e-3)
      {
        Refuse(folder, s.file, "has another orientation (ImageOrientationPatient) than '" + first.file + "'", remove);
      }
    }
    for (std::size_t i = 0; i < 2; ++i)
    {
      if (std::abs(s.spacing[i] - first.spacing[i]) > 1e-3 * first.spacing[i])
      {
        Refuse(folder, s.file, "has another PixelSpacing than '" + first.file + "'", remove);
      }
    }
  }
}

/** Reads every file and refuses the first that differs from the first file (CheckAlike). */
void
CheckSlicesAlike(const std::vector<std::string> & files, const std::string & folder)
{
  std::vector<DicomSlice> slices;
  for (const std::string & file : files)
  {
    slices.push_back(ReadSlice(file, folder));
  }
  CheckAlike(slices, folder);
}

std::string
Mm(double value)
{
  std::ostringstream text;
  text.precision(6);
  text << value << " mm";
  return text.str();
}
} // namespace

std::vector<std::string>
SMSMSelectDicomSeries(const std::string & folder, const std::string & seriesUID)
{
  auto names = GDCMSeriesFileNames::New();
  names->SetUseSeriesDetails(true);
  names->SetDirectory(folder);
  const std::vector<std::string> & identifiers = names->GetSeriesUIDs();
  if (identifiers.empty())
  {
    itkGenericExceptionMacro("Cannot read image folder '" << folder << "': it holds no DICOM series.");
  }
  // With series details on, GDCM's identifiers are the SeriesInstanceUID followed by further tags (series
  // number, slice thickness, rows, columns, ...): one SeriesInstanceUID may be split into several identifiers.
  struct Series
  {
    std::vector<std::string> identifiers;
    std::size_t              slices = 0;
  };
  std::map<std::string, Series> series;
  std::vector<std::string>      order;
  for (const std::string & identifier : identifiers)
  {
    const std::vector<std::string> & files = names->GetFileNames(identifier);
    std::string                      uid = files.empty() ? std::string() : SeriesInstanceUID(files.front());
    uid = uid.empty() ? identifier : uid;
    if (series.find(uid) == series.end())
    {
      order.push_back(uid);
    }
    series[uid].identifiers.push_back(identifier);
    series[uid].slices += files.size();
  }
  std::string known;
  for (const std::string & uid : order)
  {
    known += (known.empty() ? " " : "; ") + uid + " (" + std::to_string(series[uid].slices) + " slices)";
  }
  std::string chosen;
  if (seriesUID.empty())
  {
    if (order.size() > 1)
    {
      itkGenericExceptionMacro("Cannot read image folder '"
                               << folder << "': it holds " << order.size() << " DICOM series, and which one to read "
                               << "is not said; name one by its SeriesInstanceUID (smsm: --series-uid UID), one of:"
                               << known << ".");
    }
    chosen = order.front();
  }
  else if (series.find(seriesUID) != series.end())
  {
    chosen = seriesUID;
  }
  else
  {
    for (const std::string & identifier : identifiers)
    {
      if (identifier == seriesUID)
      {
        return names->GetFileNames(identifier);
      }
    }
    itkGenericExceptionMacro("DICOM folder '" << folder << "' has no series with UID '" << seriesUID
                                              << "'; its series are:" << known << ".");
  }
  const Series & found = series[chosen];
  if (found.identifiers.size() > 1)
  {
    // GDCM told the slices of one series apart: name a slice that differs from the others, if the checks of
    // single slices can tell which.
    std::vector<std::string> groups = found.identifiers;
    std::stable_sort(groups.begin(), groups.end(), [&](const std::string & a, const std::string & b) {
      return names->GetFileNames(a).size() > names->GetFileNames(b).size();
    });
    std::vector<std::string> all;
    for (const std::string & identifier : groups)
    {
      const std::vector<std::string> & files = names->GetFileNames(identifier);
      all.insert(all.end(), files.begin(), files.end());
    }
    CheckSlicesAlike(all, folder);
    std::string parts;
    for (const std::string & identifier : found.identifiers)
    {
      parts += (parts.empty() ? "" : ", ") + std::to_string(names->GetFileNames(identifier).size());
    }
    itkGenericExceptionMacro("Cannot read image folder '"
                             << folder << "': its DICOM series " << chosen
                             << " mixes slices of different sizes, thickness or series numbers (groups of " << parts
                             << " slices); remove the slices that do not belong to the volume.");
  }
  return names->GetFileNames(found.identifiers.front());
}

void
SMSMCheckDicomSeries(const std::vector<std::string> & files,
                     const std::string &              folder,
                     bool                             allowIrregularSliceSpacing)
{
  std::vector<DicomSlice> slices;
  slices.reserve(files.size());
  for (const std::string & file : files)
  {
    slices.push_back(ReadSlice(file, folder, files.size() > 1));
  }
  if (slices.size() < 2)
  {
    return;
  }
  CheckAlike(slices, folder);
  const DicomSlice & first = slices.front();
  const std::string  remove = "remove the slices that do not belong to the volume";
  // Positions along the slice normal, in the order ITK stacks the files.
  const auto &                o = first.orientation;
  const std::array<double, 3> normal = { o[1] * o[5] - o[2] * o[4],
                                         o[2] * o[3] - o[0] * o[5],
                                         o[0] * o[4] - o[1] * o[3] };
  const double                pixel = std::min(first.spacing[0], first.spacing[1]);
  std::vector<double>         along(slices.size());
  for (std::size_t k = 0; k < slices.size(); ++k)
  {
    double                shift[3];
    std::array<double, 3> offset;
    for (unsigned int d = 0; d < 3; ++d)
    {
      offset[d] = slices[k].position[d] - first.position[d];
    }
    along[k] = offset[0] * normal[0] + offset[1] * normal[1] + offset[2] * normal[2];
    double inPlane = 0.0;
    for (unsigned int d = 0; d < 3; ++d)
    {
      shift[d] = offset[d] - along[k] * normal[d];
      inPlane += shift[d] * shift[d];
    }
    if (std::sqrt(inPlane) > 0.05 * pixel)
    {
      Refuse(folder,
             slices[k].file,
             "is shifted by " + Mm(std::sqrt(inPlane)) + " within the slice plane against '" + first.file +
               "' (a tilted or sheared series, which a volume of this orientation cannot hold)",
             "resample the series or " + remove);
    }
  }
  // The reference step is the median one, so that the slice after a gap is the one named.
  std::vector<double> steps(along.size() - 1);
  for (std::size_t k = 0; k + 1 < along.size(); ++k)
  {
    steps[k] = along[k + 1] - along[k];
  }
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double tolerance = std::max(0.005, 0.01 * std::abs(median));
  for (std::size_t k = 0; k < steps.size(); ++k)
  {
    const double step = steps[k];
    if (std::abs(step) <= tolerance)
    {
      Refuse(folder,
             slices[k + 1].file,
             "lies at the position of '" + slices[k].file + "' (" + Mm(std::abs(step)) +
               " from it along the slice normal)",
             "remove the duplicate slice");
    }
    if ((step > 0.0) != (median > 0.0))
    {
      Refuse(folder, slices[k + 1].file, "is out of order along the slice normal", "fix its ImagePositionPatient");
    }
    if (!allowIrregularSliceSpacing && std::abs(step - median) > tolerance)
    {
      Refuse(folder,
             slices[k + 1].file,
             "lies " + Mm(std::abs(step)) + " from the slice before it ('" + slices[k].file +
               "'), but the series' slices are " + Mm(std::abs(median)) +
               " apart: a slice is missing or the spacing is irregular",
             "add the missing slice, or read the series at its mean spacing by allowing irregular slice spacing "
             "(smsm: --allow-irregular-slices)");
    }
  }
}

} // end namespace itk
