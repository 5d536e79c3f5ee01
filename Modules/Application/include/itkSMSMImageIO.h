/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMImageIO_h
#define itkSMSMImageIO_h

#include "itkCastImageFilter.h"
#include "itkImage.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkImageSeriesReader.h"
#include "itkGDCMImageIO.h"
#include "itkGDCMSeriesFileNames.h"
#include "itkImageIOFactory.h"
#include "itkSMSMDicomSeriesCheck.h"
#include "itkSMSMFileWrite.h"
#include "itkSMSMImageInputCheck.h"
#include "itkSMSMIsolatedImageRead.h"
#include "itkSMSMMessage.h"
#include "itksys/Directory.hxx"
#include "itksys/SystemTools.hxx"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <sys/stat.h>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <type_traits>
#include <unistd.h>
#include <vector>

namespace itk
{

namespace SMSMImageInputDetail
{
/** Throws the one-line message for a library exception met while reading `path`. */
[[noreturn]] inline void
ThrowLibraryError(const std::string & path, const char * what, const ExceptionObject & e)
{
  const std::string reason = SMSMOneLineMessage(e.GetDescription());
  itkGenericExceptionMacro("Cannot read image '" << path << "': " << what
                                                 << (reason.empty() ? std::string() : " (" + reason + ")")
                                                 << "; the file is damaged or not a valid image.");
}

/** The ImageIO that reads `path`, with its information read and checked (3D, real scalar pixels, finite
 * positive spacing, finite origin, orthonormal direction unless `dimensionOnly`). With `dataCheck`, the check
 * of a NIfTI file's gzip stream is handed back to run beside the read (see SMSMCheckNiftiFile). */
inline ImageIOBase::Pointer
OpenImageFile(const std::string & path, bool dimensionOnly, std::function<void()> * dataCheck = nullptr)
{
  if (!dimensionOnly && SMSMIsNiftiFileName(path))
  {
    SMSMCheckNiftiFile(path, 3, dataCheck);
  }
  // Also for the dimensions alone: ITK's MetaImage reader never returns from NDims = 1000000.
  SMSMCheckTextHeaderFile(path);
  ImageIOBase::Pointer io = ImageIOFactory::CreateImageIO(path.c_str(), ImageIOFactory::IOFileModeEnum::ReadMode);
  if (io.IsNull())
  {
    itkGenericExceptionMacro("Cannot read image '" << path
                                                   << "': ITK does not recognise its format (NIfTI .nii/.nii.gz, "
                                                      "NRRD .nrrd/.nhdr, MetaImage .mha/.mhd and DICOM are read).");
  }
  io->SetFileName(path);
  try
  {
    io->ReadImageInformation();
  }
  catch (const ExceptionObject & e)
  {
    ThrowLibraryError(path, "its header cannot be read", e);
  }
  if (!dimensionOnly)
  {
    SMSMCheckImageIOInformation(*io, path, 3);
  }
  return io;
}

template <typename TImage>
SMSMImageGeometry
GeometryOf(const TImage * image)
{
  SMSMImageGeometry geometry;
  const auto        size = image->GetLargestPossibleRegion().GetSize();
  for (unsigned int i = 0; i < 3; ++i)
  {
    geometry.size[i] = size[i];
    geometry.spacing[i] = image->GetSpacing()[i];
    geometry.origin[i] = image->GetOrigin()[i];
    for (unsigned int j = 0; j < 3; ++j)
    {
      geometry.direction[3 * i + j] = image->GetDirection()[i][j];
    }
  }
  geometry.bytes = static_cast<std::uint64_t>(image->GetLargestPossibleRegion().GetNumberOfPixels()) *
                   sizeof(typename TImage::PixelType);
  return geometry;
}

/** Refuses an image of floating-point voxels with any that are NaN, infinite or beyond float32's range. */
template <typename TImage>
void
CheckFiniteVoxels(const TImage * image, const std::string & path)
{
  if constexpr (std::is_floating_point<typename TImage::PixelType>::value)
  {
    const std::size_t n = image->GetLargestPossibleRegion().GetNumberOfPixels();
    SMSMCheckNonFiniteCount(path, SMSMCountNonFiniteVoxels(image->GetBufferPointer(), n), n);
  }
}

/** Checks the image as read (geometry, finite voxels) and hands it to the caller. */
template <typename TImage>
void
SendImage(const TImage * image, const std::string & path, SMSMImageReadChannel & channel)
{
  const SMSMImageGeometry geometry = GeometryOf(image);
  SMSMCheckImageGeometry(geometry.size, geometry.spacing, geometry.origin, geometry.direction, path);
  CheckFiniteVoxels(image, path);
  channel.SendImage(geometry, image->GetBufferPointer());
}

/** Reads one image file into a TImage, checked as SMSMReadImage describes. */
template <typename TImage>
typename TImage::Pointer
ReadFileImage(const std::string & path, ImageIOBase * io, std::function<void()> & dataCheck)
{
  auto reader = ImageFileReader<TImage>::New();
  reader->SetImageIO(io);
  reader->SetFileName(path);
  // A gzip stream is checked to its end (ITK's reader accepts a cut or corrupt one) on a thread of its own while
  // ITK decompresses it: the wait is one decompression, not two. The check's verdict comes first.
  std::exception_ptr checkError;
  std::thread        checker;
  if (dataCheck)
  {
    checker = std::thread([&dataCheck, &checkError] {
      try
      {
        dataCheck();
      }
      catch (...)
      {
        checkError = std::current_exception();
      }
    });
  }
  std::exception_ptr readError;
  try
  {
    reader->Update();
  }
  catch (...)
  {
    readError = std::current_exception();
  }
  if (checker.joinable())
  {
    checker.join();
  }
  if (checkError)
  {
    std::rethrow_exception(checkError);
  }
  if (readError)
  {
    try
    {
      std::rethrow_exception(readError);
    }
    catch (const ExceptionObject & e)
    {
      ThrowLibraryError(path, "its voxels cannot be read", e);
    }
  }
  return reader->GetOutput();
}

/** Reads one image file (run in the reading process). Floating-point voxels are checked to be finite before
 * they are converted to an integer pixel type, where NaN and infinity have no value. */
template <typename TImage>
void
ReadFile(const std::string & path, SMSMImageReadChannel & channel)
{
  Object::GlobalWarningDisplayOff();
  std::function<void()>      dataCheck;
  const ImageIOBase::Pointer io = OpenImageFile(path, false, &dataCheck);
  const auto                 component = io->GetComponentType();
  if (!std::is_floating_point<typename TImage::PixelType>::value &&
      (component == IOComponentEnum::FLOAT || component == IOComponentEnum::DOUBLE))
  {
    using DoubleImageType = Image<double, 3>;
    const auto read = ReadFileImage<DoubleImageType>(path, io, dataCheck);
    CheckFiniteVoxels(read.GetPointer(), path);
    auto cast = CastImageFilter<DoubleImageType, TImage>::New();
    cast->SetInput(read);
    cast->Update();
    SendImage(cast->GetOutput(), path, channel);
    return;
  }
  SendImage(ReadFileImage<TImage>(path, io, dataCheck).GetPointer(), path, channel);
}

/** Reads the DICOM series of a folder (run in the reading process). Every file is first opened alone, under
 * its own name as the stage, so that a file the DICOM library cannot survive is named; then the series is chosen
 * (SMSMSelectDicomSeries) and its files checked (SMSMCheckDicomSeries) before ITK stacks them. */
template <typename TImage>
void
ReadDicomFolder(const std::string &    path,
                const std::string &    seriesUID,
                bool                   allowIrregularSliceSpacing,
                SMSMImageReadChannel & channel)
{
  Object::GlobalWarningDisplayOff();
  {
    itksys::Directory directory;
    directory.Load(path);
    std::vector<std::string> files;
    for (unsigned long i = 0; i < directory.GetNumberOfFiles(); ++i)
    {
      const std::string file = path + "/" + directory.GetFile(i);
      if (itksys::SystemTools::FileIsDirectory(file))
      {
        continue;
      }
      // The DICOM library opens every file of the folder: a FIFO or device there would block it or never end.
      std::error_code ec;
      if (!std::filesystem::is_regular_file(file, ec))
      {
        itkGenericExceptionMacro("Cannot read image folder '" << path << "': it holds '" << directory.GetFile(i)
                                                              << "', which is not a regular file (a FIFO, device "
                                                                 "or socket); remove it from the folder.");
      }
      files.push_back(file);
    }
    std::sort(files.begin(), files.end());
    auto probe = GDCMImageIO::New();
    for (const std::string & file : files)
    {
      channel.SetStage("'" + file + "'");
      probe->CanReadFile(file.c_str());
    }
  }
  channel.SetStage("the DICOM files of '" + path + "'");
  const std::vector<std::string> files = SMSMSelectDicomSeries(path, seriesUID);
  SMSMCheckDicomSeries(files, path, allowIrregularSliceSpacing);
  {
    // The first file's information: pixels must be real scalars (an RGB series is refused, not averaged).
    auto header = GDCMImageIO::New();
    header->SetFileName(files.front());
    channel.SetStage("'" + files.front() + "'");
    try
    {
      header->ReadImageInformation();
    }
    catch (const ExceptionObject & e)
    {
      ThrowLibraryError(files.front(), "its DICOM header cannot be read", e);
    }
    if (header->GetNumberOfComponents() != 1 || header->GetPixelType() != IOPixelEnum::SCALAR)
    {
      itkGenericExceptionMacro("Cannot read image folder '"
                               << path << "': its DICOM series has "
                               << ImageIOBase::GetPixelTypeAsString(header->GetPixelType())
                               << " pixels, not real scalars; convert it to a greyscale series first.");
    }
  }
  channel.SetStage("the " + std::to_string(files.size()) + " files of the DICOM series in '" + path + "'");
  using ReaderType = ImageSeriesReader<TImage>;
  auto reader = ReaderType::New();
  reader->SetImageIO(GDCMImageIO::New());
  reader->SetFileNames(files);
  try
  {
    reader->Update();
  }
  catch (const ExceptionObject & e)
  {
    ThrowLibraryError(path, "its DICOM series cannot be read", e);
  }
  SendImage(reader->GetOutput(), path, channel);
}

/** Sends the number of dimensions of an image file's header (run in the reading process). */
inline void
ReadDimension(const std::string & path, SMSMImageReadChannel & channel)
{
  Object::GlobalWarningDisplayOff();
  const ImageIOBase::Pointer io = OpenImageFile(path, true);
  SMSMImageGeometry          geometry;
  geometry.dimensions = io->GetNumberOfDimensions();
  channel.SendImage(geometry, nullptr);
}

/** Carries out `request` as a TImage (run in the reading process): the header's dimensions, a DICOM folder's
 * series or an image file. */
template <typename TImage>
void
RunRead(const SMSMImageReadRequest & request, SMSMImageReadChannel & channel)
{
  if (request.dimensionOnly)
  {
    ReadDimension(request.path, channel);
  }
  else if (itksys::SystemTools::FileIsDirectory(request.path))
  {
    ReadDicomFolder<TImage>(request.path, request.seriesUID, request.allowIrregularSliceSpacing, channel);
  }
  else
  {
    ReadFile<TImage>(request.path, channel);
  }
}

/** The request to read `path` as a TImage. */
template <typename TImage>
SMSMImageReadRequest
RequestFor(const std::string & path, const std::string & seriesUID, bool dimensionOnly)
{
  SMSMImageReadRequest request;
  request.path = path;
  request.seriesUID = seriesUID;
  request.dimensionOnly = dimensionOnly;
  request.componentType = static_cast<int>(ImageIOBase::MapPixelType<typename TImage::PixelType>::CType);
  return request;
}

/** Reads through SMSMReadImageIsolated into a new image of type TImage. */
template <typename TImage>
typename TImage::Pointer
ReadIsolated(const SMSMImageReadRequest & request)
{
  const std::string &      path = request.path;
  typename TImage::Pointer image;
  const auto               read = [&request](SMSMImageReadChannel & channel) { RunRead<TImage>(request, channel); };
  SMSMReadImageIsolated(request, read, [&](const SMSMImageGeometry & geometry) -> void * {
    image = TImage::New();
    typename TImage::SizeType      size;
    typename TImage::SpacingType   spacing;
    typename TImage::PointType     origin;
    typename TImage::DirectionType direction;
    for (unsigned int i = 0; i < 3; ++i)
    {
      size[i] = static_cast<SizeValueType>(geometry.size[i]);
      spacing[i] = geometry.spacing[i];
      origin[i] = geometry.origin[i];
      for (unsigned int j = 0; j < 3; ++j)
      {
        direction[i][j] = geometry.direction[3 * i + j];
      }
    }
    image->SetRegions(size);
    image->SetSpacing(spacing);
    image->SetOrigin(origin);
    image->SetDirection(direction);
    if (geometry.dimensions != 3 ||
        geometry.bytes != static_cast<std::uint64_t>(image->GetLargestPossibleRegion().GetNumberOfPixels()) *
                            sizeof(typename TImage::PixelType))
    {
      itkGenericExceptionMacro("Cannot read image '" << path << "': the reading process sent a malformed image.");
    }
    image->Allocate();
    return image->GetBufferPointer();
  });
  if (image.IsNull())
  {
    itkGenericExceptionMacro("Cannot read image '" << path << "': the reading process sent no image.");
  }
  return image;
}
} // namespace SMSMImageInputDetail

/** Reads the header of an image file and returns its number of dimensions; throws with a clear message
 * when the file is missing or not an image ITK can read. The header is read in a child process
 * (SMSMReadImageIsolated), so a malformed file cannot end the caller. */
inline unsigned int
SMSMReadImageDimension(const std::string & fileName)
{
  if (!itksys::SystemTools::FileExists(fileName))
  {
    itkGenericExceptionMacro("Cannot read image '" << fileName << "': " << SMSMUnreadableFileReason(fileName) << ".");
  }
  SMSMCheckImagePath(fileName);
  unsigned int dimensions = 0;
  using ImageType = Image<float, 3>;
  SMSMReadImageIsolated(
    SMSMImageInputDetail::RequestFor<ImageType>(fileName, "", true),
    [&](SMSMImageReadChannel & channel) { SMSMImageInputDetail::ReadDimension(fileName, channel); },
    [&](const SMSMImageGeometry & geometry) -> void * {
      dimensions = geometry.dimensions;
      return nullptr;
    });
  return dimensions;
}

/** Reads a 3D image from any ITK-readable file (NIfTI, NRRD, MetaImage, ...) or from a folder holding a
 * DICOM series. A folder with several series needs `seriesUID` (its SeriesInstanceUID); a series whose slices
 * are not evenly spaced (a missing slice) is refused unless `allowIrregularSliceSpacing`, which stacks the slices
 * at their mean spacing (SMSMCheckDicomSeries lists the checks of a series).
 *
 * Every image the module reads comes through here, and is checked before and after ITK reads it:
 * - a NIfTI or Analyze header (both byte orders, NIfTI-1 and NIfTI-2) is parsed by SMSMCheckNiftiFile before
 *   ITK sees it: dimensions, real scalar datatype, spacing, vox_offset, qform and sform, and a data part (for
 *   .gz the whole decompressed stream, with its CRC) at least as long as the header says;
 * - a NRRD or MetaImage text header is checked where ITK would substitute defaults or read short
 *   (SMSMCheckTextHeaderFile);
 * - for every format, the ImageIO's information (SMSMCheckImageIOInformation): 3D, one real scalar component,
 *   finite positive spacing, finite origin, orthonormal direction; and the image as read
 *   (SMSMCheckImageGeometry);
 * - the image path and every voxel file a header names must be regular files (a FIFO or device could block or
 *   never end); a header's voxel files must lie in its folder (SMSMCheckTextHeaderFile);
 * - voxels that are NaN, infinite or beyond float32's range are refused with their count, in every format and
 *   for every pixel type (NIfTI's reader would make them 0, the others hand them to the metrics);
 * - the file is read in a separate process (SMSMReadImageIsolated): a library that aborts on a malformed file
 *   (GDCM's assertions) becomes an exception, and library diagnostics do not reach the terminal.
 * Throws an itk::ExceptionObject with a one-line message that names the file, says what is wrong and what to
 * do (missing file, unknown format, not 3D, damaged or truncated file, non-scalar pixels, bad geometry, no
 * DICOM series, several series and none named, unknown series UID, a damaged or inconsistent series). */
template <typename TImage>
typename TImage::Pointer
SMSMReadImage(const std::string & path, const std::string & seriesUID = "", bool allowIrregularSliceSpacing = false)
{
  static_assert(TImage::ImageDimension == 3, "SMSMReadImage reads 3D images");
  static_assert(std::is_arithmetic<typename TImage::PixelType>::value, "SMSMReadImage reads real scalar pixels");
  if (path.empty())
  {
    itkGenericExceptionMacro("No image file name given.");
  }
  if (!itksys::SystemTools::FileExists(path))
  {
    itkGenericExceptionMacro("Cannot read image '" << path << "': " << SMSMUnreadableFileReason(path) << ".");
  }
  SMSMCheckImagePath(path);
  SMSMImageReadRequest request = SMSMImageInputDetail::RequestFor<TImage>(path, seriesUID, false);
  request.allowIrregularSliceSpacing = allowIrregularSliceSpacing;
  return SMSMImageInputDetail::ReadIsolated<TImage>(request);
}

/** Writes an image; the file appears under its name only when complete and checked. ITK's writers do not all
 * report a failed write (NIfTI's gzip stream and MetaImage data on a full disk end as short files), so the file is
 * written to a temporary name in the same folder, flushed to the disk, read back and compared voxel for voxel with
 * the image, and only then renamed. On failure the temporary file is removed, an existing file of that name keeps
 * its content, and an itk::ExceptionObject names the file and the cause (a full disk, the file size limit). */
template <typename TImage>
void
SMSMWriteImage(const TImage * image, const std::string & fileName, bool compress = true)
{
  // A temporary folder beside the file holds the file under its own name (ITK picks the format by the extension;
  // a MetaImage .mhd or NRRD .nhdr header names its data file beside it, under the final name).
  const std::string directory = itksys::SystemTools::GetFilenamePath(fileName);
  const std::string name = itksys::SystemTools::GetFilenameName(fileName);
  const std::string folder = SMSMTemporaryFileName(fileName) + ".d";
  const std::string temporary = folder + "/" + name;
  if (::mkdir(folder.c_str(), 0700) != 0)
  {
    itkGenericExceptionMacro("Cannot write image '" << fileName << "': " << std::strerror(errno)
                                                    << "; no file was written under that name");
  }
  const auto fail = [&](const std::string & cause) {
    double            size = 0.0; // of the largest file written (a data file may be larger than its header)
    itksys::Directory written;
    written.Load(folder);
    for (unsigned long i = 0; i < written.GetNumberOfFiles(); ++i)
    {
      size = std::max(size, static_cast<double>(itksys::SystemTools::FileLength(folder + "/" + written.GetFile(i))));
    }
    const std::string why = SMSMWriteFailureCause(temporary, size);
    SMSMRemoveFolder(folder);
    itkGenericExceptionMacro("Cannot write image '" << fileName << "': " << (why.empty() ? cause : why)
                                                    << "; no file was written under that name");
  };
  auto writer = ImageFileWriter<TImage>::New();
  writer->SetInput(image);
  writer->SetFileName(temporary);
  writer->SetUseCompression(compress);
  try
  {
    const SMSMQuietStandardError quiet; // NIfTI prints its write errors; the message below says what failed
    writer->Update();
  }
  catch (const ExceptionObject & e)
  {
    std::string message = SMSMOneLineMessage(e.GetDescription());
    for (std::size_t at = message.find(temporary); at != std::string::npos; at = message.find(temporary, at + 1))
    {
      message.replace(at, temporary.size(), fileName);
    }
    fail(message);
  }
  catch (...)
  {
    SMSMRemoveFolder(folder);
    throw;
  }
  // Flush every file written (a header and its data file) to the disk, then read back through the checked reader
  // (which refuses short and damaged files) and compare voxel for voxel.
  bool same = false;
  try
  {
    itksys::Directory written;
    written.Load(folder);
    for (unsigned long i = 0; i < written.GetNumberOfFiles(); ++i)
    {
      const std::string file = written.GetFile(i);
      if (file != "." && file != "..")
      {
        SMSMSyncWrittenFile(folder + "/" + file, fileName, "image");
      }
    }
    const typename TImage::Pointer back = SMSMReadImage<TImage>(temporary);
    const auto                     region = image->GetBufferedRegion();
    same = back->GetLargestPossibleRegion().GetSize() == region.GetSize() &&
           std::equal(image->GetBufferPointer(),
                      image->GetBufferPointer() + region.GetNumberOfPixels(),
                      back->GetBufferPointer(),
                      [](typename TImage::PixelType a, typename TImage::PixelType b) {
                        if constexpr (std::is_floating_point<typename TImage::PixelType>::value)
                        {
                          return a == b || (std::isnan(a) && std::isnan(b));
                        }
                        else
                        {
                          return a == b;
                        }
                      });
  }
  catch (const ProcessAborted &)
  {
    SMSMRemoveFolder(folder);
    throw;
  }
  catch (const ExceptionObject & e)
  {
    const std::string text = e.GetDescription();
    if (text.rfind("Cannot write", 0) == 0)
    {
      SMSMRemoveFolder(folder);
      throw;
    }
    same = false;
  }
  if (!same)
  {
    fail("the file on disk does not read back as written (is the disk full?)");
  }
  SMSMMoveFolderContents(folder, directory, name);
}

} // end namespace itk

#endif
