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
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>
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
/** Counts the voxels of a NIfTI data file that cannot be used as float32 values: NaN, infinite, or beyond
 * float32's range once scaled by scl_slope and scl_inter. ITK's NIfTI reader (nifti_read_buffer) turns NaN and
 * infinite float voxels into 0 without a word, so they are counted in the file's own bytes. The bytes of the
 * data file are fed in order from its start. */
class NiftiVoxelScan
{
public:
  explicit NiftiVoxelScan(const SMSMNiftiHeader & header)
      : m_Begin(header.dataOffset)
      , m_End(header.dataOffset + header.dataBytes)
      , m_Bytes(header.bitpix / 8)
      , m_Datatype(header.datatype)
      , m_Swapped(header.byteSwapped)
      , m_Slope(header.sclSlope)
      , m_Intercept(header.sclInter)
  {
    // nifti1_io uses the scaling only when scl_slope is finite and not 0.
    m_Scaled = std::isfinite(m_Slope) && m_Slope != 0.0 && (m_Slope != 1.0 || m_Intercept != 0.0);
    const bool floating = m_Datatype == 16 || m_Datatype == 64;
    m_Needed = (floating || m_Scaled) && m_Bytes > 0 && m_Bytes <= 8;
  }

  /** False when no voxel of this datatype and scaling can be non-finite (unscaled integers). */
  bool
  Needed() const
  {
    return m_Needed;
  }

  void
  Feed(const char * data, std::size_t n)
  {
    const std::uint64_t start = m_Position;
    m_Position += n;
    if (!m_Needed || m_Position <= m_Begin || start >= m_End)
    {
      return;
    }
    std::size_t       i = start < m_Begin ? static_cast<std::size_t>(m_Begin - start) : 0;
    const std::size_t last = m_Position > m_End ? n - static_cast<std::size_t>(m_Position - m_End) : n;
    // A voxel split between two pieces is completed first.
    while (m_Partial > 0 && m_Partial < 8 && i < last)
    {
      m_Voxel[m_Partial++] = static_cast<unsigned char>(data[i++]);
      if (m_Partial == m_Bytes)
      {
        Check(m_Voxel);
        m_Partial = 0;
      }
    }
    const auto * bytes = reinterpret_cast<const unsigned char *>(data);
    for (; i + static_cast<std::size_t>(m_Bytes) <= last; i += static_cast<std::size_t>(m_Bytes))
    {
      Check(bytes + i);
    }
    for (; i < last && m_Partial < 8; ++i)
    {
      m_Voxel[m_Partial++] = bytes[i];
    }
  }

  std::uint64_t
  Count() const
  {
    return m_Count;
  }

private:
  template <typename T>
  double
  Value(const unsigned char * voxel) const
  {
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, voxel, sizeof(T));
    if (m_Swapped)
    {
      std::reverse(raw, raw + sizeof(T));
    }
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return static_cast<double>(value);
  }

  void
  Check(const unsigned char * voxel)
  {
    double v = 0.0;
    switch (m_Datatype)
    {
      case 2:
        v = Value<std::uint8_t>(voxel);
        break;
      case 4:
        v = Value<std::int16_t>(voxel);
        break;
      case 8:
        v = Value<std::int32_t>(voxel);
        break;
      case 16:
        v = Value<float>(voxel);
        break;
      case 64:
        v = Value<double>(voxel);
        break;
      case 256:
        v = Value<std::int8_t>(voxel);
        break;
      case 512:
        v = Value<std::uint16_t>(voxel);
        break;
      case 768:
        v = Value<std::uint32_t>(voxel);
        break;
      case 1024:
        v = Value<std::int64_t>(voxel);
        break;
      case 1280:
        v = Value<std::uint64_t>(voxel);
        break;
      default:
        return;
    }
    if (m_Scaled)
    {
      v = v * m_Slope + m_Intercept;
    }
    if (!(std::fabs(v) <= static_cast<double>(std::numeric_limits<float>::max())))
    {
      ++m_Count;
    }
  }

  std::uint64_t m_Begin;
  std::uint64_t m_End;
  int           m_Bytes;
  int           m_Datatype;
  bool          m_Swapped;
  double        m_Slope;
  double        m_Intercept;
  bool          m_Scaled = false;
  bool          m_Needed = false;
  std::uint64_t m_Position = 0;
  std::uint64_t m_Count = 0;
  unsigned char m_Voxel[8] = {};
  int           m_Partial = 0;
};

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
SMSMCountDecompressedBytes(const std::string &                                    fileName,
                           std::uint64_t                                          limit,
                           const std::function<void(const char *, std::size_t)> & consume)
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
    if (consume)
    {
      consume(buffer.data(), static_cast<std::size_t>(got));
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
    std::error_code ec;
    if (std::filesystem::exists(headerFile, ec) && !std::filesystem::is_regular_file(headerFile, ec))
    {
      itkGenericExceptionMacro("Cannot read image '" << fileName << "': its header file '" << headerFile
                                                     << "' is not a regular file (a FIFO or device); give the header "
                                                        "in a file.");
    }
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
    std::error_code ec;
    if (!std::filesystem::is_regular_file(dataFile, ec))
    {
      itkGenericExceptionMacro("Cannot read image '" << fileName << "': its voxel file '" << dataFile
                                                     << "' is not a regular file (a FIFO or device); the voxels "
                                                        "must be in a file.");
    }
  }
  const std::uint64_t needed = header.dataOffset + header.dataBytes;
  const std::uint64_t voxels =
    header.bitpix >= 8 ? header.dataBytes / static_cast<std::uint64_t>(header.bitpix / 8) : 0;
  const auto checkLength = [fileName, needed, header](std::uint64_t have) {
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
    NiftiVoxelScan scan(header);
    if (scan.Needed())
    {
      std::ifstream     in(dataFile, std::ios::binary);
      std::vector<char> buffer(1 << 20);
      while (in)
      {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        scan.Feed(buffer.data(), static_cast<std::size_t>(in.gcount()));
      }
      SMSMCheckNonFiniteCount(fileName, scan.Count(), voxels);
    }
    return;
  }
  const auto checkStream = [dataFile, checkLength, header, fileName, voxels] {
    NiftiVoxelScan scan(header);
    const auto     have = SMSMCountDecompressedBytes(dataFile,
                                                 std::numeric_limits<std::uint64_t>::max(),
                                                 [&scan](const char * data, std::size_t n) { scan.Feed(data, n); });
    checkLength(have);
    SMSMCheckNonFiniteCount(fileName, scan.Count(), voxels);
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

std::vector<std::string>
Words(const std::string & s)
{
  std::istringstream       in(s);
  std::vector<std::string> words;
  std::string              word;
  while (in >> word)
  {
    words.push_back(word);
  }
  return words;
}

/** A whole number from a header field, or `fallback` when the text is not one. */
long long
WholeNumber(const std::string & text, long long fallback)
{
  char *          end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  return end != text.c_str() && *end == '\0' ? v : fallback;
}

/** The number of voxels of `sizes`, refused (naming `fileName`) when a size is below 1 or the image could not be
 * held: more than SMSMMaximumImageVoxels voxels. */
std::uint64_t
CheckedVoxelCount(const std::vector<long long> & sizes, const std::string & fileName, const char * field)
{
  std::uint64_t voxels = 1;
  for (std::size_t i = 0; i < sizes.size(); ++i)
  {
    if (sizes[i] < 1)
    {
      itkGenericExceptionMacro("Cannot read image '" << fileName << "': its " << field << " gives the size " << sizes[i]
                                                     << " along axis " << i + 1
                                                     << "; sizes must be at least 1: the header is damaged.");
    }
    const auto d = static_cast<std::uint64_t>(sizes[i]);
    voxels = voxels <= SMSMMaximumImageVoxels / d ? voxels * d : SMSMMaximumImageVoxels + 1;
  }
  SMSMCheckVoxelCount(voxels, fileName);
  return voxels;
}

/** The canonical form of `path` (symbolic links, `.` and `..` resolved), or empty when it has none. */
std::string
CanonicalPath(const std::string & path)
{
  std::error_code ec;
  const auto      canonical = std::filesystem::canonical(path.empty() ? std::string(".") : path, ec);
  return ec ? std::string() : canonical.string();
}

bool
IsInside(const std::string & path, const std::string & folder)
{
  if (folder.empty() || path.empty())
  {
    return false;
  }
  if (folder == "/")
  {
    return true;
  }
  return path.size() > folder.size() && path.compare(0, folder.size(), folder) == 0 && path[folder.size()] == '/';
}

/** Refuses a voxel file that a header names (`field`) unless it is a regular file (not a FIFO or a device, whose
 * reading may block or never end) inside the header's folder or a folder of SMSM_DATA_FILE_FOLDERS. */
void
CheckDataFileLocation(const std::string & headerFile, const std::string & dataFile, const char * field)
{
  const std::string prefix = "Cannot read image '" + headerFile + "': its voxel file '" + dataFile + "' (" + field;
  std::error_code   ec;
  const auto        status = std::filesystem::status(dataFile, ec);
  if (ec || !std::filesystem::exists(status))
  {
    itkGenericExceptionMacro(<< prefix << ") does not exist.");
  }
  if (!std::filesystem::is_regular_file(status))
  {
    itkGenericExceptionMacro(<< prefix
                             << ") is not a regular file (a folder, FIFO or device); the voxels must be in a file.");
  }
  const std::string real = CanonicalPath(dataFile);
  const std::string folder = CanonicalPath(itksys::SystemTools::GetFilenamePath(headerFile));
  if (IsInside(real, folder))
  {
    return;
  }
  const char * allowed = std::getenv("SMSM_DATA_FILE_FOLDERS");
  if (allowed != nullptr)
  {
    std::istringstream folders(allowed);
    std::string        item;
    while (std::getline(folders, item, ':'))
    {
      if (!item.empty() && IsInside(real, CanonicalPath(item)))
      {
        return;
      }
    }
  }
  itkGenericExceptionMacro(<< prefix << ") lies outside the header's folder '" << folder
                           << "'; move it beside the header, or allow its folder with the environment variable "
                              "SMSM_DATA_FILE_FOLDERS.");
}

/** How voxel data is stored. */
enum class DataEncoding
{
  Raw,
  Compressed, // a zlib or gzip stream
  Text,       // numbers separated by white space or commas
  Hex         // two hexadecimal digits per byte
};

/** The number of data bytes in `file` from byte `offset` on, as `encoding` gives them (for text: values times
 * `elementBytes`), counted up to `limit` (then `limit` is returned). A compressed stream must be complete. */
std::uint64_t
CountDataBytes(const std::string & headerFile,
               const std::string & file,
               std::uint64_t       offset,
               DataEncoding        encoding,
               unsigned int        elementBytes,
               std::uint64_t       limit)
{
  std::ifstream in(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  if (!in)
  {
    return 0;
  }
  if (encoding == DataEncoding::Raw)
  {
    const auto length = static_cast<std::uint64_t>(itksys::SystemTools::FileLength(file));
    return std::min(length > offset ? length - offset : 0, limit);
  }
  std::vector<char> buffer(1 << 18);
  std::uint64_t     total = 0;
  if (encoding == DataEncoding::Text || encoding == DataEncoding::Hex)
  {
    bool          inToken = false;
    std::uint64_t digits = 0;
    while (in && total < limit)
    {
      in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      for (std::streamsize i = 0; i < in.gcount() && total < limit; ++i)
      {
        const auto c = static_cast<unsigned char>(buffer[static_cast<std::size_t>(i)]);
        if (encoding == DataEncoding::Hex)
        {
          digits += std::isxdigit(c) ? 1 : 0;
          total = digits / 2;
          continue;
        }
        const bool separator = std::isspace(c) || c == ',';
        if (!separator && !inToken)
        {
          total += elementBytes;
        }
        inToken = !separator;
      }
    }
    return std::min(total, limit);
  }
  z_stream stream{};
  if (inflateInit2(&stream, 15 + 32) != Z_OK) // 15 + 32: a zlib or a gzip header
  {
    return 0;
  }
  std::vector<char> out(1 << 18);
  int               code = Z_OK;
  bool              ended = false;
  while (total < limit)
  {
    if (stream.avail_in == 0)
    {
      in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      stream.next_in = reinterpret_cast<Bytef *>(buffer.data());
      stream.avail_in = static_cast<uInt>(in.gcount());
      if (stream.avail_in == 0)
      {
        break;
      }
    }
    stream.next_out = reinterpret_cast<Bytef *>(out.data());
    stream.avail_out = static_cast<uInt>(out.size());
    code = inflate(&stream, Z_NO_FLUSH);
    total += out.size() - stream.avail_out;
    if (code == Z_STREAM_END)
    {
      // A gzip file may hold several members one after the other.
      if (stream.avail_in == 0)
      {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        stream.next_in = reinterpret_cast<Bytef *>(buffer.data());
        stream.avail_in = static_cast<uInt>(in.gcount());
      }
      if (stream.avail_in >= 2 && stream.next_in[0] == 0x1f && stream.next_in[1] == 0x8b)
      {
        inflateReset(&stream);
        continue;
      }
      ended = true;
      break;
    }
    if (code != Z_OK && code != Z_BUF_ERROR)
    {
      inflateEnd(&stream);
      itkGenericExceptionMacro("Cannot read image '" << headerFile << "': the compressed voxel data of '" << file
                                                     << "' is damaged (" << (stream.msg ? stream.msg : "zlib error")
                                                     << "); the file is corrupt, get a fresh copy.");
    }
  }
  inflateEnd(&stream);
  if (!ended && total < limit)
  {
    itkGenericExceptionMacro("Cannot read image '" << headerFile << "': the compressed voxel data of '" << file
                                                   << "' is cut short after " << total
                                                   << " bytes; the file is truncated, get a complete copy.");
  }
  return std::min(total, limit);
}

/** Refuses voxel data of another length than the header says: `have` bytes where `needed` are expected (at least
 * `needed` with `atLeast`). */
void
CheckDataLength(const std::string & headerFile,
                const std::string & dataFile,
                std::uint64_t       have,
                std::uint64_t       needed,
                bool                atLeast,
                const char *        format)
{
  const std::string where = dataFile == headerFile ? "it" : "'" + dataFile + "'";
  if (have < needed)
  {
    itkGenericExceptionMacro("Cannot read image '" << headerFile << "': " << where << " holds " << have
                                                   << " bytes of voxel data, but its " << format << " header needs "
                                                   << needed << "; the file is truncated, get a complete copy.");
  }
  if (have > needed && !atLeast)
  {
    itkGenericExceptionMacro("Cannot read image '" << headerFile << "': " << where << " holds more voxel data than the "
                                                   << needed << " bytes its " << format
                                                   << " header says; the header does not describe the data: fix "
                                                      "its sizes or type.");
  }
}

/** The files of a header's list or pattern of voxel files: a printf-like `format` with one %d (flags 0 and a
 * width allowed) for min..max by step. Anything else in the format is refused (it cannot be checked). */
std::vector<std::string>
PatternFiles(const std::string &              headerFile,
             const std::vector<std::string> & words,
             const std::string &              folder,
             const char *                     field)
{
  const std::string & format = words[0];
  const std::size_t   percent = format.find('%');
  std::size_t         at = percent + 1;
  bool                zero = false;
  int                 width = 0;
  if (at < format.size() && format[at] == '0')
  {
    zero = true;
    ++at;
  }
  while (at < format.size() && std::isdigit(static_cast<unsigned char>(format[at])) && width < 100)
  {
    width = 10 * width + (format[at++] - '0');
  }
  const long long min = WholeNumber(words[1], 0);
  const long long max = WholeNumber(words[2], -1);
  const long long step = WholeNumber(words[3], 0);
  if (at >= format.size() || format[at] != 'd' || format.find('%', at) != std::string::npos || step == 0 ||
      (max - min) / step < 0 || (max - min) / step > 100000)
  {
    itkGenericExceptionMacro("Cannot read image '" << headerFile << "': its " << field << " pattern '" << format << " "
                                                   << words[1] << " " << words[2] << " " << words[3]
                                                   << "' is not one %d with a range of up to 100000 files; list the "
                                                      "files or store the voxels in one file.");
  }
  std::vector<std::string> files;
  for (long long i = min; step > 0 ? i <= max : i >= max; i += step)
  {
    std::string number = std::to_string(i < 0 ? -i : i);
    while (static_cast<int>(number.size()) < width - (i < 0 ? 1 : 0))
    {
      number = (zero ? "0" : " ") + number;
    }
    const std::string name = format.substr(0, percent) + (i < 0 ? "-" : "") + number + format.substr(at + 1);
    files.push_back(itksys::SystemTools::FileIsFullPath(name) || folder.empty() ? name : folder + "/" + name);
  }
  return files;
}

/** The voxel files a header names and what is read from each: checked to exist, be regular files within the
 * header's folder, and hold together exactly what the header describes. */
struct DataFiles
{
  std::vector<std::string> files;         // the header itself for attached data
  std::uint64_t            offset = 0;    // bytes skipped at the start of each file (attached: the header)
  bool                     atEnd = false; // the voxels are the last bytes of each file (skip -1)
  DataEncoding             encoding = DataEncoding::Raw;
  unsigned int             elementBytes = 0;
  std::uint64_t            neededBytes = 0; // for all files together
};

void
CheckDataFiles(const std::string & headerFile, const DataFiles & data, const char * format, const char * field)
{
  if (data.files.empty() || data.neededBytes % data.files.size() != 0)
  {
    itkGenericExceptionMacro("Cannot read image '" << headerFile << "': its " << field << " names " << data.files.size()
                                                   << " voxel files, which do not divide its voxels evenly; the "
                                                      "header is damaged or files are missing.");
  }
  const std::uint64_t each = data.neededBytes / data.files.size();
  for (const std::string & file : data.files)
  {
    if (file != headerFile)
    {
      CheckDataFileLocation(headerFile, file, field);
    }
    const std::uint64_t offset =
      data.atEnd ? 0 : data.offset; // with the voxels at the end, the file must hold at least them
    const std::uint64_t have = CountDataBytes(headerFile, file, offset, data.encoding, data.elementBytes, each + 1);
    CheckDataLength(headerFile, file, have, each, data.atEnd, format);
  }
}

/** The files of `words` (a list's lines, or a pattern), relative to the header's folder. */
std::string
InFolder(const std::string & folder, const std::string & name)
{
  return itksys::SystemTools::FileIsFullPath(name) || folder.empty() ? name : folder + "/" + name;
}

/** The fields of a NRRD header that say where its voxels are and how many bytes they take. */
struct NrrdFields
{
  long long                dimension = 0;
  std::vector<long long>   sizes;
  unsigned int             elementBytes = 0;
  std::string              encoding = "raw";
  std::vector<std::string> dataFile;
  std::string              dataFileValue;
  long long                byteSkip = 0;
  long long                lineSkip = 0;
  bool                     ended = false; // a blank line ends the header
};

/** Refuses a 'spacings' field with a spacing that is not finite and positive. */
void
CheckNrrdSpacings(const std::string & value, const std::string & prefix)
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

/** Refuses a 'space directions' field with a vector that is not finite or has length 0. */
void
CheckNrrdDirections(const std::string & value, const std::string & prefix)
{
  std::size_t at = 0;
  for (int axis = 0; (at = value.find('(', at)) != std::string::npos; ++axis)
  {
    const std::size_t close = value.find(')', at);
    std::string       vector = value.substr(at + 1, close == std::string::npos ? std::string::npos : close - at - 1);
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

/** The bytes of one voxel of a NRRD 'type' (0 for a type this check does not know). */
unsigned int
NrrdElementBytes(const std::string & type)
{
  static const std::pair<std::vector<const char *>, unsigned int> types[] = {
    { { "signed char", "int8", "int8_t", "uchar", "unsigned char", "uint8", "uint8_t", "char" }, 1 },
    { { "short",
        "short int",
        "signed short",
        "signed short int",
        "int16",
        "int16_t",
        "ushort",
        "unsigned short",
        "unsigned short int",
        "uint16",
        "uint16_t" },
      2 },
    { { "int", "signed int", "int32", "int32_t", "uint", "unsigned int", "uint32", "uint32_t", "float" }, 4 },
    { { "longlong",
        "long long",
        "long long int",
        "signed long long",
        "signed long long int",
        "int64",
        "int64_t",
        "ulonglong",
        "unsigned long long",
        "unsigned long long int",
        "uint64",
        "uint64_t",
        "double" },
      8 },
  };
  unsigned int bytes = 0;
  for (const auto & t : types)
  {
    for (const char * name : t.first)
    {
      bytes = Lower(type) == name ? t.second : bytes;
    }
  }
  return bytes;
}

/** Reads the header's fields up to its blank line (or a 'data file: LIST', after which the files follow), checking
 * spacings, directions and the dimension on the way. */
NrrdFields
ReadNrrdFields(std::istream & in, const std::string & prefix)
{
  NrrdFields  fields;
  std::string line;
  for (int lines = 0; lines < 4096 && std::getline(in, line); ++lines)
  {
    line = Trim(line);
    if (line.empty())
    {
      fields.ended = true;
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
      CheckNrrdSpacings(value, prefix);
    }
    else if (key == "space directions")
    {
      CheckNrrdDirections(value, prefix);
    }
    else if (key == "dimension")
    {
      fields.dimension = WholeNumber(value, -1);
      if (fields.dimension < 1 || fields.dimension > 16)
      {
        itkGenericExceptionMacro(<< prefix << "its NRRD dimension is '" << value
                                 << "', outside 1..16; the header is damaged.");
      }
    }
    else if (key == "sizes")
    {
      fields.sizes.clear();
      for (const std::string & word : Words(value))
      {
        fields.sizes.push_back(WholeNumber(word, -1));
      }
    }
    else if (key == "type")
    {
      fields.elementBytes = NrrdElementBytes(value);
    }
    else if (key == "encoding")
    {
      fields.encoding = Lower(value);
    }
    else if (key == "data file" || key == "datafile")
    {
      fields.dataFile = Words(value);
      fields.dataFileValue = value;
      if (!fields.dataFile.empty() && fields.dataFile[0] == "LIST")
      {
        break; // the rest of the header names the files
      }
    }
    else if (key == "byte skip")
    {
      fields.byteSkip = WholeNumber(value, -2);
    }
    else if (key == "line skip")
    {
      fields.lineSkip = WholeNumber(value, -1);
    }
  }
  return fields;
}

/** The encoding of a NRRD header's voxels, and the skips it allows. */
DataEncoding
NrrdEncoding(const NrrdFields & fields, const std::string & prefix)
{
  DataEncoding encoding = DataEncoding::Raw;
  if (fields.encoding == "gzip" || fields.encoding == "gz")
  {
    encoding = DataEncoding::Compressed;
  }
  else if (fields.encoding == "ascii" || fields.encoding == "text" || fields.encoding == "txt")
  {
    encoding = DataEncoding::Text;
  }
  else if (fields.encoding == "hex")
  {
    encoding = DataEncoding::Hex;
  }
  else if (fields.encoding != "raw")
  {
    itkGenericExceptionMacro(<< prefix << "its NRRD encoding '" << fields.encoding
                             << "' cannot be checked for completeness; store it raw or gzip-compressed.");
  }
  const long long byteSkip = fields.byteSkip;
  const long long lineSkip = fields.lineSkip;
  if (byteSkip < -1 || lineSkip < 0 || (byteSkip == -1 && encoding != DataEncoding::Raw) ||
      (byteSkip != 0 && (encoding == DataEncoding::Text || encoding == DataEncoding::Hex)) ||
      (lineSkip != 0 && encoding != DataEncoding::Raw))
  {
    itkGenericExceptionMacro(<< prefix << "its NRRD 'byte skip' (" << byteSkip << ") and 'line skip' (" << lineSkip
                             << ") cannot be used with its '" << fields.encoding
                             << "' encoding here; store the voxels without skips.");
  }
  return encoding;
}

/** The voxel files of a 'data file: LIST' header: the rest of the header, one file a line. */
std::vector<std::string>
NrrdListedFiles(std::istream & in, const NrrdFields & fields, const std::string & folder, const std::string & prefix)
{
  std::vector<std::string> files;
  const long long subdim = fields.dataFile.size() > 1 ? WholeNumber(fields.dataFile[1], 0) : fields.dimension - 1;
  for (std::string line; std::getline(in, line);)
  {
    line = Trim(line);
    if (!line.empty())
    {
      files.push_back(InFolder(folder, line));
    }
  }
  std::uint64_t expected = 1;
  for (long long axis = std::max(0LL, subdim); axis < fields.dimension; ++axis)
  {
    expected *= static_cast<std::uint64_t>(fields.sizes[static_cast<std::size_t>(axis)]);
  }
  if (subdim < 1 || subdim > fields.dimension || files.size() != expected)
  {
    itkGenericExceptionMacro(<< prefix << "its NRRD 'data file: LIST' names " << files.size()
                             << " files, but its sizes need " << expected
                             << "; the header is damaged or files are missing.");
  }
  return files;
}

/** The offset of the voxels in the one voxel file after the header's 'line skip' lines (and its byte skip). */
void
SkipNrrdLines(DataFiles & data, const NrrdFields & fields, const std::string & fileName, const std::string & prefix)
{
  for (const std::string & file : data.files)
  {
    std::ifstream skip(file, std::ios::binary);
    skip.seekg(static_cast<std::streamoff>(file == fileName ? data.offset : 0));
    std::string   ignored;
    std::uint64_t at = file == fileName ? data.offset : 0;
    for (long long i = 0; i < fields.lineSkip && std::getline(skip, ignored); ++i)
    {
      at += ignored.size() + 1;
    }
    if (data.files.size() == 1)
    {
      data.offset = at + static_cast<std::uint64_t>(fields.byteSkip > 0 ? fields.byteSkip : 0);
    }
  }
  if (data.files.size() != 1)
  {
    itkGenericExceptionMacro(<< prefix
                             << "its NRRD 'line skip' with several voxel files cannot be checked; "
                                "store the voxels in one file.");
  }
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
  const std::string folder = itksys::SystemTools::GetFilenamePath(fileName);
  const NrrdFields  fields = ReadNrrdFields(in, prefix);
  if (fields.dimension < 1 || fields.elementBytes == 0 ||
      static_cast<long long>(fields.sizes.size()) != fields.dimension)
  {
    return; // ITK's reader refuses an incomplete header
  }
  const std::uint64_t voxels = CheckedVoxelCount(fields.sizes, fileName, "NRRD sizes");
  DataFiles           data;
  data.elementBytes = fields.elementBytes;
  data.neededBytes = voxels * fields.elementBytes;
  data.encoding = NrrdEncoding(fields, prefix);
  data.atEnd = fields.byteSkip == -1;
  data.offset = static_cast<std::uint64_t>(fields.byteSkip > 0 ? fields.byteSkip : 0);
  const auto & dataFile = fields.dataFile;
  if (dataFile.empty())
  {
    if (!fields.ended)
    {
      return; // no blank line ends the header: ITK's reader says so
    }
    data.files.push_back(fileName);
    const std::streamoff start = in.tellg();
    data.offset += start >= 0 ? static_cast<std::uint64_t>(start) : 0;
  }
  else if (dataFile[0] == "LIST")
  {
    data.files = NrrdListedFiles(in, fields, folder, prefix);
  }
  else if (dataFile.size() >= 4 && dataFile[0].find('%') != std::string::npos)
  {
    data.files = PatternFiles(fileName, dataFile, folder, "NRRD data file");
  }
  else
  {
    data.files.push_back(InFolder(folder, fields.dataFileValue));
  }
  if (fields.lineSkip > 0)
  {
    SkipNrrdLines(data, fields, fileName, prefix);
  }
  CheckDataFiles(fileName, data, "NRRD", "NRRD data file");
}

void
CheckMetaImageHeader(const std::string & fileName)
{
  std::ifstream          in(fileName, std::ios::binary);
  std::string            line;
  std::vector<long long> sizes;
  long long              dimensions = 0;
  long long              channels = 1;
  unsigned int           elementBytes = 0;
  bool                   compressed = false;
  long long              headerSize = 0;
  std::string            dataFile;
  const std::string      prefix = "Cannot read image '" + fileName + "': ";
  const std::string      folder = itksys::SystemTools::GetFilenamePath(fileName);
  for (int lines = 0; lines < 4096 && std::getline(in, line); ++lines)
  {
    const std::size_t equal = line.find('=');
    if (equal == std::string::npos)
    {
      continue;
    }
    const std::string key = Trim(line.substr(0, equal));
    const std::string value = Trim(line.substr(equal + 1));
    if (key == "NDims")
    {
      dimensions = WholeNumber(value, -1);
      if (dimensions < 1 || dimensions > 10)
      {
        itkGenericExceptionMacro(<< prefix << "its MetaImage NDims is '" << value
                                 << "', outside 1..10; the header is damaged.");
      }
    }
    else if (key == "DimSize")
    {
      sizes.clear();
      for (const std::string & word : Words(value))
      {
        sizes.push_back(WholeNumber(word, -1));
      }
    }
    else if (key == "ElementNumberOfChannels")
    {
      channels = WholeNumber(value, -1);
    }
    else if (key == "CompressedData")
    {
      compressed = Lower(value) == "true";
    }
    else if (key == "HeaderSize")
    {
      headerSize = WholeNumber(value, -2);
    }
    else if (key == "ElementType")
    {
      static const std::pair<const char *, unsigned int> types[] = {
        { "MET_CHAR", 1 },  { "MET_UCHAR", 1 },  { "MET_SHORT", 2 },     { "MET_USHORT", 2 },
        { "MET_INT", 4 },   { "MET_UINT", 4 },   { "MET_LONG_LONG", 8 }, { "MET_ULONG_LONG", 8 },
        { "MET_FLOAT", 4 }, { "MET_DOUBLE", 8 }, { "MET_LONG", 4 },      { "MET_ULONG", 4 },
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
  if (dataFile.empty() || elementBytes == 0 || channels < 1 || dimensions < 1 ||
      static_cast<long long>(sizes.size()) < dimensions)
  {
    return; // ITK's reader judges an incomplete header
  }
  sizes.resize(static_cast<std::size_t>(dimensions));
  const std::uint64_t voxels = CheckedVoxelCount(sizes, fileName, "MetaImage DimSize");
  if (static_cast<std::uint64_t>(channels) > SMSMMaximumImageVoxels / voxels)
  {
    SMSMCheckVoxelCount(SMSMMaximumImageVoxels + 1, fileName);
  }
  DataFiles data;
  data.elementBytes = elementBytes;
  data.neededBytes = voxels * static_cast<std::uint64_t>(channels) * elementBytes;
  data.encoding = compressed ? DataEncoding::Compressed : DataEncoding::Raw;
  if (headerSize < -1)
  {
    itkGenericExceptionMacro(<< prefix << "its MetaImage HeaderSize is not -1 or a size; the header is damaged.");
  }
  const std::vector<std::string> words = Words(dataFile);
  if (dataFile == "LOCAL")
  {
    data.files.push_back(fileName);
    const std::streamoff end = in.tellg();
    data.offset = end >= 0 ? static_cast<std::uint64_t>(end) : 0;
  }
  else if (!words.empty() && words[0] == "LIST")
  {
    long long fileDimensions = dimensions - 1;
    if (words.size() > 1)
    {
      fileDimensions = WholeNumber(words[1].substr(0, words[1].size() - (Lower(words[1]).back() == 'd' ? 1 : 0)), 0);
    }
    while (std::getline(in, line))
    {
      for (const std::string & word : Words(line))
      {
        data.files.push_back(InFolder(folder, word));
      }
    }
    std::uint64_t expected = 1;
    for (long long axis = std::max(0LL, fileDimensions); axis < dimensions; ++axis)
    {
      expected *= static_cast<std::uint64_t>(sizes[static_cast<std::size_t>(axis)]);
    }
    if (fileDimensions < 1 || fileDimensions > dimensions || data.files.size() != expected)
    {
      itkGenericExceptionMacro(<< prefix << "its MetaImage 'ElementDataFile = LIST' names " << data.files.size()
                               << " slice files, but its DimSize needs " << expected
                               << "; the header is damaged or files are missing.");
    }
  }
  else if (words.size() >= 4 && words[0].find('%') != std::string::npos)
  {
    data.files = PatternFiles(fileName, words, folder, "MetaImage ElementDataFile");
  }
  else
  {
    data.files.push_back(InFolder(folder, dataFile));
  }
  if (compressed && data.files.size() != 1)
  {
    itkGenericExceptionMacro(<< prefix << "its compressed voxels in " << data.files.size()
                             << " files cannot be checked for completeness; store them in one file.");
  }
  if (data.files.front() != fileName)
  {
    data.atEnd = headerSize == -1;
    data.offset = headerSize > 0 ? static_cast<std::uint64_t>(headerSize) : 0;
    if (data.atEnd && compressed)
    {
      itkGenericExceptionMacro(<< prefix
                               << "its MetaImage HeaderSize = -1 with compressed data cannot be "
                                  "checked; store the voxels without it.");
    }
  }
  CheckDataFiles(fileName, data, "MetaImage", "MetaImage ElementDataFile");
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
SMSMCheckVoxelCount(std::uint64_t voxels, const std::string & fileName)
{
  if (voxels > SMSMMaximumImageVoxels)
  {
    itkGenericExceptionMacro("Cannot read image '" << fileName << "': its header gives more than "
                                                   << SMSMMaximumImageVoxels
                                                   << " voxels (2^32), far beyond any scan; the header is damaged.");
  }
  // The voxels as float32, twice while the reading process hands them over.
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long pageSize = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && pageSize > 0)
  {
    const double needed = 8.0 * static_cast<double>(voxels);
    const double memory = static_cast<double>(pages) * static_cast<double>(pageSize);
    if (needed > memory)
    {
      itkGenericExceptionMacro("Cannot read image '" << fileName << "': its " << voxels << " voxels need "
                                                     << std::ceil(needed / 1e9) << " GB to read, more than the "
                                                     << std::floor(memory / 1e9)
                                                     << " GB of this machine's memory; crop or resample it first.");
    }
  }
}

void
SMSMCheckImagePath(const std::string & fileName)
{
  std::error_code ec;
  const auto      status = std::filesystem::status(fileName, ec);
  if (ec || !std::filesystem::exists(status))
  {
    itkGenericExceptionMacro("Cannot read image '" << fileName << "': no such file or folder.");
  }
  if (!std::filesystem::is_regular_file(status) && !std::filesystem::is_directory(status))
  {
    itkGenericExceptionMacro("Cannot read image '" << fileName
                                                   << "': it is not a regular file or a folder (a FIFO, device or "
                                                      "socket, whose reading may never end); give an image file.");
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
  std::uint64_t voxels = 1;
  for (unsigned int i = 0; i < n; ++i)
  {
    if (io.GetDimensions(i) < 1)
    {
      itkGenericExceptionMacro(<< prefix << "its size along axis " << i + 1 << " is 0; the file is damaged.");
    }
    const std::uint64_t d = io.GetDimensions(i);
    voxels = voxels <= SMSMMaximumImageVoxels / d ? voxels * d : SMSMMaximumImageVoxels + 1;
  }
  SMSMCheckVoxelCount(voxels, fileName);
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

void
SMSMCheckNonFiniteCount(const std::string & fileName, std::uint64_t count, std::uint64_t total)
{
  if (count == 0)
  {
    return;
  }
  itkGenericExceptionMacro("Cannot read image '" << fileName << "': " << count << " of its " << total << " voxels "
                                                 << (count == 1 ? "is" : "are")
                                                 << " not finite (NaN, infinite, or beyond float32's range of "
                                                    "3.4e38); replace them with finite values (for example 0) and "
                                                    "save the image again.");
}

std::uint64_t
SMSMCountNonFiniteVoxels(const float * voxels, std::size_t n)
{
  std::uint64_t count = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    count += std::isfinite(voxels[i]) ? 0 : 1;
  }
  return count;
}

std::uint64_t
SMSMCountNonFiniteVoxels(const double * voxels, std::size_t n)
{
  constexpr double largest = std::numeric_limits<float>::max();
  std::uint64_t    count = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    count += std::fabs(voxels[i]) <= largest ? 0 : 1;
  }
  return count;
}

} // end namespace itk
