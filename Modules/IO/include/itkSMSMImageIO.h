/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMImageIO_h
#define itkSMSMImageIO_h

#include "itkImage.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkImageSeriesReader.h"
#include "itkGDCMImageIO.h"
#include "itkGDCMSeriesFileNames.h"
#include "itkImageIOFactory.h"
#include "itksys/SystemTools.hxx"

#include <cstdio>
#include <string>
#include <unistd.h>
#include <vector>

namespace itk
{

/** Reads the header of an image file and returns its number of dimensions; throws with a clear message
 * when the file is missing or not an image ITK can read. */
inline unsigned int
SMSMReadImageDimension(const std::string & fileName)
{
  if (!itksys::SystemTools::FileExists(fileName))
  {
    itkGenericExceptionMacro("Cannot read image '" << fileName << "': no such file or folder.");
  }
  ImageIOBase::Pointer io = ImageIOFactory::CreateImageIO(fileName.c_str(), ImageIOFactory::IOFileModeEnum::ReadMode);
  if (io.IsNull())
  {
    itkGenericExceptionMacro("Cannot read image '" << fileName
                                                   << "': ITK does not recognise its format (NIfTI .nii/.nii.gz, "
                                                      "NRRD .nrrd/.nhdr, MetaImage .mha/.mhd and DICOM are read).");
  }
  io->SetFileName(fileName);
  io->ReadImageInformation();
  return io->GetNumberOfDimensions();
}

/** Reads a 3D image from any ITK-readable file (NIfTI, NRRD, MetaImage, ...) or from a folder holding a
 * DICOM series. In a folder with several series, the one with the most slices is read, or the one named
 * by seriesUID. Throws an itk::ExceptionObject that says what is wrong (missing file, unknown format,
 * not 3D, no DICOM series, unknown series UID). */
template <typename TImage>
typename TImage::Pointer
SMSMReadImage(const std::string & path, const std::string & seriesUID = "")
{
  static_assert(TImage::ImageDimension == 3, "SMSMReadImage reads 3D images");
  if (path.empty())
  {
    itkGenericExceptionMacro("No image file name given.");
  }
  if (itksys::SystemTools::FileIsDirectory(path))
  {
    auto names = GDCMSeriesFileNames::New();
    names->SetUseSeriesDetails(true);
    names->SetDirectory(path);
    const auto & uids = names->GetSeriesUIDs();
    if (uids.empty())
    {
      itkGenericExceptionMacro("Cannot read image folder '" << path << "': it holds no DICOM series.");
    }
    // With series details on, GDCM's identifiers are the SeriesInstanceUID followed by further tags (series
    // number, ...), so a series is named either by its identifier or by the SeriesInstanceUID of its files.
    std::string chosen;
    std::size_t mostSlices = 0;
    std::string known;
    for (const std::string & uid : uids)
    {
      const std::vector<std::string> & files = names->GetFileNames(uid);
      const std::size_t                n = files.size();
      std::string                      instanceUID;
      if (!files.empty())
      {
        auto header = GDCMImageIO::New();
        header->SetFileName(files.front());
        try
        {
          header->ReadImageInformation();
          header->GetValueFromTag("0020|000e", instanceUID);
        }
        catch (const ExceptionObject &)
        {
          instanceUID.clear();
        }
        while (!instanceUID.empty() && (instanceUID.back() == ' ' || instanceUID.back() == '\0'))
        {
          instanceUID.pop_back();
        }
      }
      known += " " + (instanceUID.empty() ? uid : instanceUID) + " (" + std::to_string(n) + " slices)";
      const bool named = !seriesUID.empty() && (uid == seriesUID || instanceUID == seriesUID);
      if ((seriesUID.empty() || named) && n > mostSlices)
      {
        chosen = uid;
        mostSlices = n;
      }
    }
    if (chosen.empty())
    {
      itkGenericExceptionMacro("DICOM folder '" << path << "' has no series with UID '" << seriesUID
                                                << "'; its series are:" << known);
    }
    using ReaderType = ImageSeriesReader<TImage>;
    auto reader = ReaderType::New();
    reader->SetImageIO(GDCMImageIO::New());
    reader->SetFileNames(names->GetFileNames(chosen));
    reader->Update();
    return reader->GetOutput();
  }
  const unsigned int dimension = SMSMReadImageDimension(path);
  if (dimension != 3)
  {
    itkGenericExceptionMacro("Image '" << path << "' has " << dimension
                                       << " dimensions; Stable Mass-Spring Models work on 3D volumes.");
  }
  auto reader = ImageFileReader<TImage>::New();
  reader->SetFileName(path);
  reader->Update();
  return reader->GetOutput();
}

/** Writes an image; the file appears under its name only when complete (written to a temporary name in
 * the same folder first, then renamed). */
template <typename TImage>
void
SMSMWriteImage(const TImage * image, const std::string & fileName, bool compress = true)
{
  // Keep the full extension (.nii.gz) at the end of the temporary name so ITK picks the same format.
  const std::string directory = itksys::SystemTools::GetFilenamePath(fileName);
  const std::string name = itksys::SystemTools::GetFilenameName(fileName);
  const std::string temporary = (directory.empty() ? std::string() : directory + "/") + ".writing-" +
                                std::to_string(static_cast<long>(::getpid())) + "-" + name;
  auto writer = ImageFileWriter<TImage>::New();
  writer->SetInput(image);
  writer->SetFileName(temporary);
  writer->SetUseCompression(compress);
  try
  {
    writer->Update();
  }
  catch (...)
  {
    std::remove(temporary.c_str());
    throw;
  }
  if (std::rename(temporary.c_str(), fileName.c_str()) != 0)
  {
    std::remove(temporary.c_str());
    itkGenericExceptionMacro("Cannot write image '" << fileName << "': renaming the temporary file failed.");
  }
}

} // end namespace itk

#endif
