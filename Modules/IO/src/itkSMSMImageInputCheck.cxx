/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMImageInputCheck.h"

#include "itkMacro.h"
#include "itk_zlib.h"
#include "itksys/SystemTools.hxx"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

namespace itk
{
namespace
{
constexpr std::size_t NIfTI1HeaderSize = 348;
constexpr std::size_t NIfTI2HeaderSize = 540;

/** Reads fixed-size little- or big-endian fields from a header buffer (memcpy, so no alignment is assumed). */
class HeaderBytes
{
public:
  HeaderBytes(const unsigned char * bytes, bool swapped)
      : m_Bytes(bytes)
      , m_Swapped(swapped)
  {}

  template <typename T>
  T
  Get(std::size_t offset) const
  {
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, m_Bytes + offset, sizeof(T));
    if (m_Swapped)
    {
      std::reverse(raw, raw + sizeof(T));
    }
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return value;
  }

private:
  const unsigned char * m_Bytes;
  bool                  m_Swapped;
};

std::int32_t
Swap32(std::int32_t v)
{
  unsigned char raw[4];
  std::memcpy(raw, &v, 4);
  std::reverse(raw, raw + 4);
  std::memcpy(&v, raw, 4);
  return v;
}

std::string
Lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool
EndsWith(const std::string & s, const std::string & suffix)
{
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/** The name and byte size of a NIfTI datatype that holds real scalars, or nullptr for the others. */
struct NiftiType
{
  int          code;
  int          bits;
  const char * name;
  bool         realScalar;
};

const NiftiType *
FindNiftiType(int code)
{
  static const NiftiType types[] = {
    { 1, 1, "binary (1 bit)", false },  { 2, 8, "uint8", true },          { 4, 16, "int16", true },
    { 8, 32, "int32", true },           { 16, 32, "float32", true },      { 32, 64, "complex64", false },
    { 64, 64, "float64", true },        { 128, 24, "RGB24", false },      { 256, 8, "int8", true },
    { 512, 16, "uint16", true },        { 768, 32, "uint32", true },      { 1024, 64, "int64", true },
    { 1280, 64, "uint64", true },       { 1536, 128, "float128", false }, { 1792, 128, "complex128", false },
    { 2048, 256, "complex256", false }, { 2304, 32, "RGBA32", false },
  };
  for (const NiftiType & t : types)
  {
    if (t.code == code)
    {
      return &t;
    }
  }
  return nullptr;
}

std::string
Ordinal(int axis)
{
  static const char * names[] = { "first (x)", "second (y)", "third (z)" };
  return axis >= 0 && axis < 3 ? names[axis] : std::to_string(axis + 1);
}

/** Refuses a spacing or origin beyond float32 (3.4e38): NIfTI stores both as float32, so such an image could not
 * be written back with its geometry (ITK writes such a spacing as 1). */
void
CheckFloatRange(double spacing, double origin, int axis, const std::string & prefix)
{
  constexpr double largest = std::numeric_limits<float>::max();
  if (spacing > largest)
  {
    itkGenericExceptionMacro(<< prefix << "its voxel spacing along the " << Ordinal(axis) << " axis is " << spacing
                             << ", beyond 3.4e+38 (the largest a NIfTI file holds); fix the header.");
  }
  if (std::fabs(origin) > largest)
  {
    itkGenericExceptionMacro(<< prefix << "its origin along the " << Ordinal(axis) << " axis is " << origin
                             << ", beyond 3.4e+38 (the largest a NIfTI file holds); fix the header.");
  }
}
} // namespace

SMSMNiftiHeader
SMSMParseNiftiHeader(const void * data, std::size_t length, const std::string & fileName)
{
  const auto * bytes = static_cast<const unsigned char *>(data);
  if (length < NIfTI1HeaderSize)
  {
    itkGenericExceptionMacro("Cannot read image '" << fileName << "': its NIfTI header is cut short (" << length
                                                   << " of 348 bytes); the file is truncated or not NIfTI.");
  }
  std::int32_t sizeofHdr;
  std::memcpy(&sizeofHdr, bytes, 4);
  SMSMNiftiHeader header;
  if (sizeofHdr == 348 || sizeofHdr == 540)
  {
    header.byteSwapped = false;
  }
  else if (Swap32(sizeofHdr) == 348 || Swap32(sizeofHdr) == 540)
  {
    header.byteSwapped = true;
    sizeofHdr = Swap32(sizeofHdr);
  }
  else
  {
    itkGenericExceptionMacro("Cannot read image '" << fileName
                                                   << "': it is not a NIfTI or Analyze file (the header size field is "
                                                   << sizeofHdr << ", not 348 or 540).");
  }
  const HeaderBytes h(bytes, header.byteSwapped);
  if (sizeofHdr == 540)
  {
    if (length < NIfTI2HeaderSize)
    {
      itkGenericExceptionMacro("Cannot read image '" << fileName << "': its NIfTI-2 header is cut short (" << length
                                                     << " of 540 bytes); the file is truncated.");
    }
    header.version = 2;
    const char * magic = reinterpret_cast<const char *>(bytes + 4);
    if (std::memcmp(magic, "n+2", 4) == 0)
    {
      header.singleFile = true;
    }
    else if (std::memcmp(magic, "ni2", 4) == 0)
    {
      header.singleFile = false;
    }
    else
    {
      itkGenericExceptionMacro("Cannot read image '" << fileName
                                                     << "': its 540-byte header has no NIfTI-2 magic ('n+2' or "
                                                        "'ni2'); the file is damaged.");
    }
    header.datatype = h.Get<std::int16_t>(12);
    header.bitpix = h.Get<std::int16_t>(14);
    for (int i = 0; i < 8; ++i)
    {
      header.dim[i] = h.Get<std::int64_t>(16 + 8 * i);
      header.pixdim[i] = h.Get<double>(104 + 8 * i);
    }
    header.voxOffset = static_cast<double>(h.Get<std::int64_t>(168));
    header.sclSlope = h.Get<double>(176);
    header.sclInter = h.Get<double>(184);
    header.qformCode = h.Get<std::int32_t>(344);
    header.sformCode = h.Get<std::int32_t>(348);
    for (int i = 0; i < 3; ++i)
    {
      header.quatern[i] = h.Get<double>(352 + 8 * i);
      header.qoffset[i] = h.Get<double>(376 + 8 * i);
      for (int j = 0; j < 4; ++j)
      {
        header.srow[i][j] = h.Get<double>(400 + 32 * i + 8 * j);
      }
    }
    return header;
  }
  const char * magic = reinterpret_cast<const char *>(bytes + 344);
  if (std::memcmp(magic, "n+1", 4) == 0)
  {
    header.singleFile = true;
  }
  else if (std::memcmp(magic, "ni1", 4) == 0)
  {
    header.singleFile = false;
  }
  else
  {
    header.analyze = true;
    header.singleFile = false;
  }
  for (int i = 0; i < 8; ++i)
  {
    header.dim[i] = h.Get<std::int16_t>(40 + 2 * i);
    header.pixdim[i] = h.Get<float>(76 + 4 * i);
  }
  header.datatype = h.Get<std::int16_t>(70);
  header.bitpix = h.Get<std::int16_t>(72);
  header.voxOffset = h.Get<float>(108);
  header.sclSlope = h.Get<float>(112);
  header.sclInter = h.Get<float>(116);
  if (!header.analyze)
  {
    header.qformCode = h.Get<std::int16_t>(252);
    header.sformCode = h.Get<std::int16_t>(254);
    for (int i = 0; i < 3; ++i)
    {
      header.quatern[i] = h.Get<float>(256 + 4 * i);
      header.qoffset[i] = h.Get<float>(268 + 4 * i);
      for (int j = 0; j < 4; ++j)
      {
        header.srow[i][j] = h.Get<float>(280 + 16 * i + 4 * j);
      }
    }
  }
  return header;
}

void
SMSMCheckNiftiHeader(SMSMNiftiHeader & header, const std::string & fileName, unsigned int dimension)
{
  const std::string  prefix = "Cannot read image '" + fileName + "': ";
  const std::int64_t n = header.dim[0];
  if (n < 1 || n > 7)
  {
    itkGenericExceptionMacro(<< prefix << "its NIfTI header says dim[0] = " << n
                             << " dimensions, outside 1..7; the header is damaged.");
  }
  for (std::int64_t i = 1; i <= n; ++i)
  {
    if (header.dim[i] < 1)
    {
      itkGenericExceptionMacro(<< prefix << "its NIfTI header gives dim[" << i << "] = " << header.dim[i]
                               << ", a size below 1; the header is damaged (a 2D image has dim[0] = 2, "
                                  "and Stable Mass-Spring Models need a 3D volume).");
    }
  }
  std::int64_t usedDimensions = n;
  while (usedDimensions > static_cast<std::int64_t>(dimension) && header.dim[usedDimensions] == 1)
  {
    --usedDimensions;
  }
  if (usedDimensions != static_cast<std::int64_t>(dimension))
  {
    if (n >= 5 && header.dim[5] > 1 && usedDimensions >= 5)
    {
      itkGenericExceptionMacro(<< prefix << "it holds " << header.dim[5]
                               << " values per voxel (NIfTI dim[5], a vector image); Stable Mass-Spring "
                                  "Models need one real value per voxel: extract one component first.");
    }
    itkGenericExceptionMacro(<< prefix << "the image has " << usedDimensions << " dimensions (NIfTI dim[0] = " << n
                             << "); Stable Mass-Spring Models work on " << dimension << "D volumes.");
  }
  const NiftiType * type = FindNiftiType(header.datatype);
  if (type == nullptr)
  {
    itkGenericExceptionMacro(<< prefix << "its NIfTI datatype " << header.datatype
                             << " is not a NIfTI pixel type; the header is damaged.");
  }
  if (!type->realScalar)
  {
    itkGenericExceptionMacro(<< prefix << "its pixels are " << type->name << " (NIfTI datatype " << type->code
                             << "), not real scalars; convert it to one real value per voxel (for "
                                "example the magnitude, or one channel) first.");
  }
  if (header.bitpix != type->bits)
  {
    itkGenericExceptionMacro(<< prefix << "its NIfTI header says bitpix = " << header.bitpix << " for datatype "
                             << type->name << " (" << type->bits << " bits); the header is damaged.");
  }
  for (unsigned int i = 1; i <= dimension; ++i)
  {
    const double s = header.pixdim[i];
    if (!std::isfinite(s) || s <= 0.0)
    {
      itkGenericExceptionMacro(<< prefix << "its voxel spacing along the " << Ordinal(static_cast<int>(i) - 1)
                               << " axis (NIfTI pixdim[" << i << "]) is " << s
                               << "; a spacing must be finite and positive (orientation belongs in the "
                                  "qform or sform): fix the header, e.g. with nibabel or 3D Slicer.");
    }
  }
  // 2^62 bounds the offset well inside what a 64-bit count holds (and what any file holds).
  if (!std::isfinite(header.voxOffset) || header.voxOffset < 0.0 || header.voxOffset > 4.6e18)
  {
    itkGenericExceptionMacro(<< prefix << "its NIfTI vox_offset is " << header.voxOffset << "; the header is damaged.");
  }
  const std::size_t headerSize = header.version == 2 ? NIfTI2HeaderSize : NIfTI1HeaderSize;
  std::uint64_t     offset = static_cast<std::uint64_t>(header.voxOffset);
  if (header.singleFile && !header.analyze && offset < headerSize)
  {
    itkGenericExceptionMacro(<< prefix << "its NIfTI vox_offset (" << header.voxOffset << ") lies inside the "
                             << headerSize << "-byte header; the header is damaged.");
  }
  header.dataOffset = offset;
  if (std::isinf(header.sclSlope) ||
      (std::isfinite(header.sclSlope) && header.sclSlope != 0.0 && !std::isfinite(header.sclInter)))
  {
    itkGenericExceptionMacro(<< prefix << "its NIfTI intensity scaling (scl_slope " << header.sclSlope << ", scl_inter "
                             << header.sclInter << ") is not finite; fix the header.");
  }
  if (header.qformCode > 0)
  {
    for (int i = 0; i < 3; ++i)
    {
      if (!std::isfinite(header.quatern[i]) || !std::isfinite(header.qoffset[i]))
      {
        itkGenericExceptionMacro(<< prefix
                                 << "its NIfTI qform (orientation quaternion and offset) holds a value "
                                    "that is not finite; fix the header.");
      }
    }
  }
  if (header.sformCode > 0)
  {
    for (int i = 0; i < 3; ++i)
    {
      for (int j = 0; j < 4; ++j)
      {
        if (!std::isfinite(header.srow[i][j]))
        {
          itkGenericExceptionMacro(<< prefix << "its NIfTI sform (srow_"
                                   << "xyz"[i] << "[" << j << "] = " << header.srow[i][j]
                                   << ") is not finite; fix the header.");
        }
      }
    }
    if (header.qformCode <= 0)
    {
      // Without a qform the sform alone gives the orientation: its axes must be of non-zero length and
      // orthogonal, or no direction cosines can be taken from it.
      double axis[3][3];
      for (int j = 0; j < 3; ++j)
      {
        double norm = 0.0;
        for (int i = 0; i < 3; ++i)
        {
          norm += header.srow[i][j] * header.srow[i][j];
        }
        norm = std::sqrt(norm);
        if (!(norm > 0.0))
        {
          itkGenericExceptionMacro(<< prefix << "its NIfTI sform has a zero-length " << Ordinal(j)
                                   << " axis; fix the header.");
        }
        for (int i = 0; i < 3; ++i)
        {
          axis[j][i] = header.srow[i][j] / norm;
        }
      }
      for (int a = 0; a < 3; ++a)
      {
        for (int b = a + 1; b < 3; ++b)
        {
          const double dot = axis[a][0] * axis[b][0] + axis[a][1] * axis[b][1] + axis[a][2] * axis[b][2];
          if (std::fabs(dot) > 1e-4)
          {
            itkGenericExceptionMacro(<< prefix << "its NIfTI sform axes are not orthogonal (sheared; cosine " << dot
                                     << " between the " << Ordinal(a) << " and " << Ordinal(b)
                                     << " axes), so it has no orthonormal direction cosines; resample "
                                        "it to an orthogonal grid or fix the header.");
          }
        }
      }
    }
  }
  // Size in bytes, refusing a product that does not fit 64 bits.
  std::uint64_t bytes = static_cast<std::uint64_t>(header.bitpix / 8);
  for (std::int64_t i = 1; i <= n; ++i)
  {
    const auto d = static_cast<std::uint64_t>(header.dim[i]);
    if (bytes > std::numeric_limits<std::uint64_t>::max() / d)
    {
      itkGenericExceptionMacro(<< prefix
                               << "its NIfTI header gives sizes whose product overflows 64 bits; the header "
                                  "is damaged.");
    }
    bytes *= d;
  }
  if (offset > std::numeric_limits<std::uint64_t>::max() - bytes)
  {
    itkGenericExceptionMacro(<< prefix << "its NIfTI vox_offset is too large; the header is damaged.");
  }
  header.dataBytes = bytes;
}

namespace
{
/** zlib's error text without the file name it starts with. */
std::string
GzipReason(const char * text, const std::string & fileName)
{
  std::string why = text != nullptr ? text : "";
  if (why.compare(0, fileName.size() + 2, fileName + ": ") == 0)
  {
    why = why.substr(fileName.size() + 2);
  }
  return why;
}
} // namespace

std::uint64_t
SMSMCountDecompressedBytes(const std::string & fileName, std::uint64_t limit)
{
  gzFile file = gzopen(fileName.c_str(), "rb");
  if (file == nullptr)
  {
    itkGenericExceptionMacro("Cannot read image '" << fileName << "': it cannot be opened.");
  }
  std::vector<char> buffer(1 << 18);
  std::uint64_t     total = 0;
  while (total < limit)
  {
    const int got = gzread(file, buffer.data(), static_cast<unsigned int>(buffer.size()));
    if (got < 0)
    {
      int               code = Z_OK;
      const char *      text = gzerror(file, &code);
      const std::string why = GzipReason(text, fileName);
      gzclose(file);
      itkGenericExceptionMacro("Cannot read image '" << fileName << "': its gzip data is damaged (" << why
                                                     << "); the file is corrupt, get a fresh copy.");
    }
    if (got == 0)
    {
      // End of data: a gzip stream cut short reports Z_BUF_ERROR here rather than from gzread.
      int          code = Z_OK;
      const char * text = gzerror(file, &code);
      if (code != Z_OK)
      {
        const std::string why = GzipReason(text, fileName);
        gzclose(file);
        itkGenericExceptionMacro("Cannot read image '" << fileName << "': its gzip data is cut short (" << why
                                                       << "); the file is truncated, get a complete copy.");
      }
      break;
    }
    total += static_cast<std::uint64_t>(got);
  }
  gzclose(file);
  return std::min(total, limit);
}

bool
SMSMIsNiftiFileName(const std::string & fileName)
{
  const std::string lower = Lower(fileName);
  for (const char * ext : { ".nii", ".nii.gz", ".hdr", ".img", ".img.gz" })
  {
    if (EndsWith(lower, ext))
    {
      return true;
    }
  }
  return false;
}

void
SMSMCheckNiftiFile(const std::string & fileName, unsigned int dimension, std::function<void()> * dataCheck)
{
  const std::string lower = Lower(fileName);
  // The header file and the data file: one .nii(.gz), or an .hdr with its .img (or .img.gz).
  std::string headerFile = fileName;
  if (EndsWith(lower, ".img"))
  {
    headerFile = fileName.substr(0, fileName.size() - 4) + ".hdr";
  }
  else if (EndsWith(lower, ".img.gz"))
  {
    headerFile = fileName.substr(0, fileName.size() - 7) + ".hdr";
    if (!itksys::SystemTools::FileExists(headerFile) && itksys::SystemTools::FileExists(headerFile + ".gz"))
    {
      headerFile += ".gz";
    }
  }
  unsigned char headerBytes[NIfTI2HeaderSize] = {};
  std::size_t   got = 0;
  {
    gzFile file = gzopen(headerFile.c_str(), "rb");
    if (file == nullptr)
    {
      itkGenericExceptionMacro("Cannot read image '" << fileName << "': its header file '" << headerFile
                                                     << "' cannot be opened.");
    }
    const int n = gzread(file, headerBytes, static_cast<unsigned int>(sizeof(headerBytes)));
    gzclose(file);
    got = n > 0 ? static_cast<std::size_t>(n) : 0;
  }
  SMSMNiftiHeader header = SMSMParseNiftiHeader(headerBytes, got, fileName);
  SMSMCheckNiftiHeader(header, fileName, dimension);

  std::string dataFile = fileName;
  if (!header.singleFile)
  {
    const std::string base = headerFile.substr(0, headerFile.size() - (EndsWith(Lower(headerFile), ".gz") ? 7 : 4));
    dataFile = base + ".img";
    if (!itksys::SystemTools::FileExists(dataFile, true) && itksys::SystemTools::FileExists(base + ".img.gz", true))
    {
      dataFile = base + ".img.gz";
    }
    if (!itksys::SystemTools::FileExists(dataFile, true))
    {
      itkGenericExceptionMacro("Cannot read image '" << fileName << "': its header says the voxels are in a separate "
                                                     << "file, and '" << base << ".img' does not exist.");
    }
  }
  const std::uint64_t needed = header.dataOffset + header.dataBytes;
  const auto          checkLength = [fileName, needed, header](std::uint64_t have) {
    if (have >= needed)
    {
      return;
    }
    if (header.dataOffset >= have)
    {
      itkGenericExceptionMacro("Cannot read image '" << fileName << "': its voxels start at byte " << header.dataOffset
                                                     << " (NIfTI vox_offset), beyond the end of "
                                                     << "its " << have
                                                     << " bytes of data; the header is damaged or the file truncated.");
    }
    itkGenericExceptionMacro("Cannot read image '" << fileName << "': it holds " << (have - header.dataOffset)
                                                   << " bytes of voxel data, but its header (" << header.dim[1] << "x"
                                                   << header.dim[2] << "x" << header.dim[3] << ", " << header.bitpix
                                                   << " bits) needs " << header.dataBytes
                                                   << "; the file is truncated, get a complete copy.");
  };
  // A gzip stream is known by its magic bytes, whatever the name says (ITK's NIfTI reader reads both ways); a cut
  // or corrupt stream is found only at its end. Plain files are measured.
  bool gzipped = false;
  {
    std::ifstream in(dataFile, std::ios::binary);
    char          magic[2] = { 0, 0 };
    gzipped = static_cast<bool>(in.read(magic, 2)) && magic[0] == '\x1f' && magic[1] == '\x8b';
  }
  if (dataCheck != nullptr)
  {
    *dataCheck = nullptr;
  }
  if (!gzipped)
  {
    checkLength(static_cast<std::uint64_t>(itksys::SystemTools::FileLength(dataFile)));
    return;
  }
  const auto checkStream = [dataFile, checkLength] {
    checkLength(SMSMCountDecompressedBytes(dataFile, std::numeric_limits<std::uint64_t>::max()));
  };
  if (dataCheck != nullptr)
  {
    *dataCheck = checkStream;
    return;
  }
  checkStream();
}

namespace
{
std::string
Trim(const std::string & s)
{
  const std::size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos)
  {
    return std::string();
  }
  const std::size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

void
CheckNrrdHeader(const std::string & fileName)
{
  std::ifstream in(fileName, std::ios::binary);
  std::string   line;
  if (!std::getline(in, line) || line.compare(0, 4, "NRRD") != 0)
  {
    return; // not a NRRD header: ITK says what it is not
  }
  const std::string prefix = "Cannot read image '" + fileName + "': ";
  for (int lines = 0; lines < 4096 && std::getline(in, line); ++lines)
  {
    line = Trim(line);
    if (line.empty())
    {
      break;
    }
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos || line[0] == '#')
    {
      continue;
    }
    const std::string key = Lower(Trim(line.substr(0, colon)));
    std::string       value = Trim(line.substr(colon + 1));
    if (!value.empty() && value[0] == '=')
    {
      continue; // a key/value pair, not a field
    }
    if (key == "spacings")
    {
      std::istringstream values(value);
      std::string        item;
      for (int axis = 0; values >> item; ++axis)
      {
        char *       end = nullptr;
        const double s = std::strtod(item.c_str(), &end);
        if (end == item.c_str() || *end != '\0' || !std::isfinite(s) || s <= 0.0)
        {
          itkGenericExceptionMacro(<< prefix << "its NRRD spacing along axis " << axis + 1 << " is '" << item
                                   << "'; a spacing must be finite and positive: fix the 'spacings' field.");
        }
      }
    }
    else if (key == "space directions")
    {
      std::size_t at = 0;
      for (int axis = 0; (at = value.find('(', at)) != std::string::npos; ++axis)
      {
        const std::size_t close = value.find(')', at);
        std::string vector = value.substr(at + 1, close == std::string::npos ? std::string::npos : close - at - 1);
        std::replace(vector.begin(), vector.end(), ',', ' ');
        std::istringstream values(vector);
        std::string        item;
        double             norm = 0.0;
        while (values >> item)
        {
          char *       end = nullptr;
          const double v = std::strtod(item.c_str(), &end);
          if (end == item.c_str() || !std::isfinite(v))
          {
            itkGenericExceptionMacro(<< prefix << "its NRRD space direction of axis " << axis + 1 << " holds '" << item
                                     << "', not a finite number: fix the 'space directions' field.");
          }
          norm += v * v;
        }
        if (!(norm > 0.0))
        {
          itkGenericExceptionMacro(<< prefix << "its NRRD space direction of axis " << axis + 1
                                   << " has length 0 (a zero spacing): fix the 'space directions' field.");
        }
        at = close == std::string::npos ? value.size() : close;
      }
    }
  }
}

void
CheckMetaImageHeader(const std::string & fileName)
{
  std::ifstream in(fileName, std::ios::binary);
  std::string   line;
  std::uint64_t elements = 1;
  int           dimensions = 0;
  int           channels = 1;
  int           elementBytes = 0;
  bool          compressed = false;
  long long     headerSize = 0;
  std::string   dataFile;
  for (int lines = 0; lines < 4096 && std::getline(in, line); ++lines)
  {
    const std::size_t equal = line.find('=');
    if (equal == std::string::npos)
    {
      continue;
    }
    const std::string  key = Trim(line.substr(0, equal));
    const std::string  value = Trim(line.substr(equal + 1));
    std::istringstream values(value);
    if (key == "NDims")
    {
      values >> dimensions;
    }
    else if (key == "DimSize")
    {
      long long d = 0;
      elements = 1;
      while (values >> d)
      {
        elements = d > 0 && elements <= std::numeric_limits<std::uint64_t>::max() / static_cast<std::uint64_t>(d)
                     ? elements * static_cast<std::uint64_t>(d)
                     : 0;
      }
    }
    else if (key == "ElementNumberOfChannels")
    {
      values >> channels;
    }
    else if (key == "CompressedData")
    {
      compressed = Lower(value) == "true";
    }
    else if (key == "HeaderSize")
    {
      values >> headerSize;
    }
    else if (key == "ElementType")
    {
      static const std::pair<const char *, int> types[] = {
        { "MET_CHAR", 1 }, { "MET_UCHAR", 1 },     { "MET_SHORT", 2 },      { "MET_USHORT", 2 }, { "MET_INT", 4 },
        { "MET_UINT", 4 }, { "MET_LONG_LONG", 8 }, { "MET_ULONG_LONG", 8 }, { "MET_FLOAT", 4 },  { "MET_DOUBLE", 8 },
      };
      for (const auto & t : types)
      {
        if (value == t.first)
        {
          elementBytes = t.second;
        }
      }
    }
    else if (key == "ElementDataFile")
    {
      dataFile = value;
      break;
    }
  }
  if (dataFile.empty() || compressed || elementBytes == 0 || elements == 0 || channels < 1 || dimensions < 1)
  {
    return; // ITK's reader judges these (a compressed stream cut short fails to inflate there)
  }
  const std::uint64_t needed =
    elements * static_cast<std::uint64_t>(channels) * static_cast<std::uint64_t>(elementBytes);
  std::uint64_t have = 0;
  std::string   where = fileName;
  if (dataFile == "LOCAL")
  {
    const std::streamoff end = in.tellg();
    const auto           length = static_cast<std::uint64_t>(itksys::SystemTools::FileLength(fileName));
    have = end >= 0 && static_cast<std::uint64_t>(end) <= length ? length - static_cast<std::uint64_t>(end) : 0;
  }
  else if (dataFile.find(' ') == std::string::npos && dataFile.find('%') == std::string::npos && dataFile != "LIST")
  {
    if (headerSize < 0)
    {
      return; // the voxels are the last bytes of the file: no size to compare
    }
    const std::string directory = itksys::SystemTools::GetFilenamePath(fileName);
    where = itksys::SystemTools::FileIsFullPath(dataFile) || directory.empty() ? dataFile : directory + "/" + dataFile;
    if (!itksys::SystemTools::FileExists(where, true))
    {
      itkGenericExceptionMacro(<< "Cannot read image '" << fileName << "': its voxel file '" << where
                               << "' (MetaImage ElementDataFile) does not exist.");
    }
    const auto length = static_cast<std::uint64_t>(itksys::SystemTools::FileLength(where));
    have = length > static_cast<std::uint64_t>(headerSize) ? length - static_cast<std::uint64_t>(headerSize) : 0;
  }
  else
  {
    return; // a list of slice files: ITK's reader checks each
  }
  if (have < needed)
  {
    itkGenericExceptionMacro(<< "Cannot read image '" << fileName
                             << "': " << (where == fileName ? "it" : "'" + where + "'") << " holds " << have
                             << " bytes of voxel data, but its MetaImage header needs " << needed
                             << "; the file is truncated, get a complete copy.");
  }
}
} // namespace

void
SMSMCheckTextHeaderFile(const std::string & fileName)
{
  const std::string lower = Lower(fileName);
  if (EndsWith(lower, ".nrrd") || EndsWith(lower, ".nhdr"))
  {
    CheckNrrdHeader(fileName);
  }
  else if (EndsWith(lower, ".mha") || EndsWith(lower, ".mhd"))
  {
    CheckMetaImageHeader(fileName);
  }
}

void
SMSMCheckImageIOInformation(const ImageIOBase & io, const std::string & fileName, unsigned int dimension)
{
  const std::string  prefix = "Cannot read image '" + fileName + "': ";
  const unsigned int n = io.GetNumberOfDimensions();
  unsigned int       used = n;
  while (used > dimension && io.GetDimensions(used - 1) == 1)
  {
    --used;
  }
  if (used != dimension)
  {
    itkGenericExceptionMacro(<< prefix << "the image has " << used << " dimensions; Stable Mass-Spring Models work on "
                             << dimension << "D volumes.");
  }
  for (unsigned int i = 0; i < n; ++i)
  {
    if (io.GetDimensions(i) < 1)
    {
      itkGenericExceptionMacro(<< prefix << "its size along axis " << i + 1 << " is 0; the file is damaged.");
    }
  }
  const auto pixel = io.GetPixelType();
  const auto component = io.GetComponentType();
  const bool scalarPixel =
    pixel == IOPixelEnum::SCALAR || (io.GetNumberOfComponents() == 1 && pixel != IOPixelEnum::COMPLEX);
  if (!scalarPixel || io.GetNumberOfComponents() != 1)
  {
    itkGenericExceptionMacro(<< prefix << "its pixels are " << ImageIOBase::GetPixelTypeAsString(pixel) << " with "
                             << io.GetNumberOfComponents()
                             << " components, not real scalars; convert it to one real value per voxel "
                                "(for example the magnitude, or one channel) first.");
  }
  if (component == IOComponentEnum::UNKNOWNCOMPONENTTYPE)
  {
    itkGenericExceptionMacro(<< prefix << "its pixel component type is unknown; the file is damaged.");
  }
  for (unsigned int i = 0; i < dimension; ++i)
  {
    const double s = io.GetSpacing(i);
    if (!std::isfinite(s) || s <= 0.0)
    {
      itkGenericExceptionMacro(<< prefix << "its voxel spacing along the " << Ordinal(static_cast<int>(i))
                               << " axis is " << s << "; a spacing must be finite and positive: fix the header.");
    }
    if (!std::isfinite(io.GetOrigin(i)))
    {
      itkGenericExceptionMacro(<< prefix << "its origin is not finite; fix the header.");
    }
    CheckFloatRange(s, io.GetOrigin(i), static_cast<int>(i), prefix);
  }
  double direction[9];
  for (unsigned int c = 0; c < 3; ++c)
  {
    const std::vector<double> column = io.GetDirection(c);
    for (unsigned int r = 0; r < 3; ++r)
    {
      direction[3 * r + c] = r < column.size() ? column[r] : (r == c ? 1.0 : 0.0);
    }
  }
  const std::uint64_t size[3] = { io.GetDimensions(0), io.GetDimensions(1), io.GetDimensions(2) };
  const double        spacing[3] = { io.GetSpacing(0), io.GetSpacing(1), io.GetSpacing(2) };
  const double        origin[3] = { io.GetOrigin(0), io.GetOrigin(1), io.GetOrigin(2) };
  SMSMCheckImageGeometry(size, spacing, origin, direction, fileName);
}

void
SMSMCheckImageGeometry(const std::uint64_t size[3],
                       const double        spacing[3],
                       const double        origin[3],
                       const double        direction[9],
                       const std::string & fileName)
{
  const std::string prefix = "Cannot read image '" + fileName + "': ";
  for (int i = 0; i < 3; ++i)
  {
    if (size[i] < 1)
    {
      itkGenericExceptionMacro(<< prefix << "its size along the " << Ordinal(i) << " axis is 0; the file is damaged.");
    }
    if (!std::isfinite(spacing[i]) || spacing[i] <= 0.0)
    {
      itkGenericExceptionMacro(<< prefix << "its voxel spacing along the " << Ordinal(i) << " axis is " << spacing[i]
                               << "; a spacing must be finite and positive: fix the header (for a DICOM "
                                  "series, check that the slices have distinct positions).");
    }
    if (!std::isfinite(origin[i]))
    {
      itkGenericExceptionMacro(<< prefix << "its origin is not finite; fix the header.");
    }
    CheckFloatRange(spacing[i], origin[i], i, prefix);
  }
  for (int i = 0; i < 9; ++i)
  {
    if (!std::isfinite(direction[i]))
    {
      itkGenericExceptionMacro(<< prefix << "its direction cosines are not finite; fix the header.");
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    for (int b = a; b < 3; ++b)
    {
      double dot = 0.0;
      for (int r = 0; r < 3; ++r)
      {
        dot += direction[3 * r + a] * direction[3 * r + b];
      }
      const double expected = a == b ? 1.0 : 0.0;
      if (std::fabs(dot - expected) > 1e-4)
      {
        itkGenericExceptionMacro(<< prefix << "its direction cosines are not orthonormal (axes "
                                 << (a == b ? "of length other than 1" : "not orthogonal")
                                 << "); resample it to an orthogonal grid or fix the header.");
      }
    }
  }
}

std::string
SMSMCleanLibraryMessage(const std::string & text)
{
  std::istringstream lines(text);
  std::string        line;
  std::string        out;
  while (std::getline(lines, line))
  {
    // Drop ITK's "itk::ERROR: Class(0x...): " prefix and NRRD's chain of "[nrrd] fn: trouble ..." lines.
    const std::size_t error = line.find("ERROR: ");
    if (error != std::string::npos)
    {
      const std::size_t close = line.find("): ", error);
      line = close != std::string::npos ? line.substr(close + 3) : line.substr(error + 7);
    }
    if (line.find("] ") != std::string::npos && line.find('[') != std::string::npos &&
        line.find("trouble") != std::string::npos)
    {
      continue;
    }
    std::string clean;
    for (std::size_t i = 0; i < line.size(); ++i)
    {
      // Pointer addresses (0x55d0c...) say nothing to a user.
      if (line[i] == '0' && i + 1 < line.size() && (line[i + 1] == 'x' || line[i + 1] == 'X') && i + 2 < line.size() &&
          std::isxdigit(static_cast<unsigned char>(line[i + 2])))
      {
        i += 2;
        while (i < line.size() && std::isxdigit(static_cast<unsigned char>(line[i])))
        {
          ++i;
        }
        --i;
        continue;
      }
      const auto c = static_cast<unsigned char>(line[i]);
      clean += (c < 0x20 || c == 0x7f) ? ' ' : static_cast<char>(c);
    }
    // Source locations ("/usr/include/.../itkFoo.hxx:123:") are of no use either.
    const std::size_t colon = clean.find(".hxx:");
    if (colon != std::string::npos || clean.find(".cxx:") != std::string::npos)
    {
      continue;
    }
    while (!clean.empty() && (clean.back() == ' ' || clean.back() == '.' || clean.back() == ':'))
    {
      clean.pop_back();
    }
    std::size_t start = clean.find_first_not_of(' ');
    if (start == std::string::npos)
    {
      continue;
    }
    clean = clean.substr(start);
    if (!out.empty())
    {
      out += "; ";
    }
    out += clean;
  }
  if (out.size() > 200)
  {
    out = out.substr(0, 197) + "...";
  }
  return out;
}

} // end namespace itk
