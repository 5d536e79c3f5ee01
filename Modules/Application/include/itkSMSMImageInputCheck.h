/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMImageInputCheck_h
#define itkSMSMImageInputCheck_h

#include "itkImageIOBase.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace itk
{

/** \brief What a NIfTI-1, NIfTI-2 or Analyze 7.5 header says, as parsed by SMSMParseNiftiHeader.
 *
 * The values are the header's own, before ITK's reader substitutes defaults (a spacing of 0 or NaN becomes 1
 * there, a negative one flips an axis).
 * \ingroup StableMassSpringModels */
struct SMSMNiftiHeader
{
  int           version = 1;       // 1 (NIfTI-1 or Analyze 7.5) or 2 (NIfTI-2)
  bool          analyze = false;   // no NIfTI magic: an Analyze 7.5 header
  bool          singleFile = true; // "n+1"/"n+2": header and data in one file; "ni1"/"ni2": .hdr + .img
  bool          byteSwapped = false;
  std::int64_t  dim[8] = {};
  int           datatype = 0;
  int           bitpix = 0;
  double        pixdim[8] = {};
  double        voxOffset = 0.0;
  double        sclSlope = 0.0;
  double        sclInter = 0.0;
  int           qformCode = 0;
  int           sformCode = 0;
  double        quatern[3] = {}; // b, c, d
  double        qoffset[3] = {};
  double        srow[3][4] = {};
  std::uint64_t dataBytes = 0;  // product of dim[1..dim[0]] times bitpix / 8
  std::uint64_t dataOffset = 0; // where the voxels start in the data file
};

/** Parses the first `length` bytes of a NIfTI-1 (348-byte), NIfTI-2 (540-byte) or Analyze 7.5 header, in
 * either byte order. Throws an itk::ExceptionObject naming `fileName` when the bytes are too short or the
 * header size field is neither 348 nor 540 in either byte order. */
SMSMNiftiHeader
SMSMParseNiftiHeader(const void * bytes, std::size_t length, const std::string & fileName);

/** Refuses, with an itk::ExceptionObject naming `fileName`, a header an SMSM command would read wrongly: a
 * dim[0] outside 1..7, a used dimension of size 0 or less, fewer than `dimension` dimensions or more than
 * `dimension` with a size above 1 (time series, vector components), pixels that are not real scalars
 * (complex, RGB, RGBA, binary, 128-bit float), a bitpix that does not match the datatype, a spacing that is
 * not finite and positive, a vox_offset that is not finite or lies inside the header, non-finite scaling, a
 * qform or sform with non-finite values, and an sform (used when qform_code is 0) whose axes are not
 * orthogonal. Fills in `header.dataBytes` and `header.dataOffset`. */
void
SMSMCheckNiftiHeader(SMSMNiftiHeader & header, const std::string & fileName, unsigned int dimension = 3);

/** Counts the bytes of a gzip (or plain) file through zlib, up to `limit` bytes (then it stops and returns
 * `limit`), handing each decompressed piece to `consume` when given. Throws an itk::ExceptionObject naming
 * `fileName` when the gzip stream is cut short, fails its CRC or is otherwise damaged. */
std::uint64_t
SMSMCountDecompressedBytes(const std::string &                                    fileName,
                           std::uint64_t                                          limit,
                           const std::function<void(const char *, std::size_t)> & consume = nullptr);

/** True for the names ITK's NIfTI reader reads: .nii, .nii.gz, .hdr, .img, .img.gz (any case). */
bool
SMSMIsNiftiFileName(const std::string & fileName);

/** Checks a NIfTI or Analyze file before ITK reads it: the header (SMSMCheckNiftiHeader) and that the data
 * holds at least as many bytes as the header says (for .gz files the decompressed stream, which must also be
 * complete and pass its CRC). Throws an itk::ExceptionObject naming `fileName`.
 *
 * With `dataCheck`, a gzip stream is not decompressed here: the header is checked, and *dataCheck is set to
 * the check of the stream (it throws the same messages), which the caller runs while ITK decompresses the
 * same stream, and must run before it uses the voxels. Otherwise *dataCheck is left empty. */
void
SMSMCheckNiftiFile(const std::string &     fileName,
                   unsigned int            dimension = 3,
                   std::function<void()> * dataCheck = nullptr);

/** Checks the text header of a NRRD (.nrrd, .nhdr) or MetaImage (.mha, .mhd) file before ITK reads it, where
 * ITK would substitute defaults, read silently short, read what it should not, or never return:
 * - a NRRD spacing that is not finite and positive (ITK makes a NaN spacing 1 mm), a NRRD space direction that
 *   is not finite or of zero length;
 * - a NRRD dimension outside 1..16, a MetaImage NDims outside 1..10, sizes below 1 or of more voxels than
 *   SMSMCheckVoxelCount allows;
 * - voxel data of another length than the sizes and type say, in every storage: attached or detached, raw,
 *   gzip or zlib compressed (the stream decompressed and complete), NRRD text and hex, MetaImage HeaderSize
 *   (-1: at least the voxels), lists and numbered patterns of slice files (each file, and their number). ITK's
 *   readers leave missing voxels zero or constant and ignore extra data. What cannot be checked is refused
 *   (NRRD bzip2, compressed lists of files);
 * - a voxel file that is not a regular file (a FIFO or device blocks or never ends) or lies outside the
 *   header's folder (a header could name any file as its data), unless its folder is one of the
 *   colon-separated list in the environment variable SMSM_DATA_FILE_FOLDERS.
 * Other files are left alone. Throws an itk::ExceptionObject naming `fileName`. */
void
SMSMCheckTextHeaderFile(const std::string & fileName);

/** The most voxels an image may have (2^32, 16 GB as float32): a header that gives more is damaged. */
constexpr std::uint64_t SMSMMaximumImageVoxels = std::uint64_t{ 1 } << 32;

/** Refuses, naming `fileName`, an image of more than SMSMMaximumImageVoxels voxels, or of more than fit this
 * machine's physical memory as float32 twice (the reading process hands a copy over). */
void
SMSMCheckVoxelCount(std::uint64_t voxels, const std::string & fileName);

/** Refuses, naming `fileName`, a path that does not exist or is neither a regular file nor a folder: a FIFO,
 * device or socket, whose reading may block or never end. Symbolic links are followed. */
void
SMSMCheckImagePath(const std::string & fileName);

/** Checks what an ImageIO says after ReadImageInformation: `dimension` dimensions (more are accepted when
 * their size is 1), sizes of at least 1, one real scalar component, a finite positive spacing, a finite
 * origin and an orthonormal direction. Throws an itk::ExceptionObject naming `fileName`. */
void
SMSMCheckImageIOInformation(const ImageIOBase & io, const std::string & fileName, unsigned int dimension = 3);

/** Checks the geometry of a 3D image as read: sizes of at least 1, finite positive spacing, finite origin,
 * orthonormal direction (columns of unit length and orthogonal within 1e-4). Throws an
 * itk::ExceptionObject naming `fileName`. */
void
SMSMCheckImageGeometry(const std::uint64_t size[3],
                       const double        spacing[3],
                       const double        origin[3],
                       const double        direction[9],
                       const std::string & fileName);

/** The number of voxels that are NaN or infinite (float), or beyond float32's range (double): the values the
 * module cannot use, since it computes in float32. */
std::uint64_t
SMSMCountNonFiniteVoxels(const float * voxels, std::size_t n);
std::uint64_t
SMSMCountNonFiniteVoxels(const double * voxels, std::size_t n);

/** Refuses an image with `count` (of `total`) voxels that are not finite: an itk::ExceptionObject naming
 * `fileName`, the count, and what to do. Does nothing when `count` is 0. A non-finite intensity has no meaning
 * for the module's metrics (mutual information, profiles, Otsu, Dice), so such an image is refused rather
 * than masked. */
void
SMSMCheckNonFiniteCount(const std::string & fileName, std::uint64_t count, std::uint64_t total);

} // end namespace itk

#endif
