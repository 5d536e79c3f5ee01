/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// DICOM series for the tests: a volume with distinct voxel values written one file per slice with ITK's
// GDCMImageIO, with its geometry in every slice's header, and GDCM helpers that patch one element of a file.
#ifndef itkSMSMDicomTestSeries_h
#define itkSMSMDicomTestSeries_h

#include "itkGDCMImageIO.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkImageSeriesWriter.h"
#include "itkMetaDataObject.h"
#include "itkNumericSeriesFileNames.h"

#include "gdcmAttribute.h"
#include "gdcmReader.h"
#include "gdcmWriter.h"
#include "gtest/gtest.h"

#include <cstdio>
#include <functional>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

namespace smsmdicomtest
{
using ImageType = itk::Image<short, 3>;
using SliceType = itk::Image<short, 2>;

inline ImageType::Pointer
MakeVolume(unsigned int nx, unsigned int ny, unsigned int nz, const ImageType::DirectionType & direction)
{
  auto                image = ImageType::New();
  ImageType::SizeType size = { { nx, ny, nz } };
  image->SetRegions(ImageType::RegionType(size));
  ImageType::SpacingType spacing;
  spacing[0] = 0.75;
  spacing[1] = 0.9;
  spacing[2] = 2.5;
  image->SetSpacing(spacing);
  ImageType::PointType origin;
  origin[0] = -12.5;
  origin[1] = 30.25;
  origin[2] = 104.0;
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate();
  itk::ImageRegionIteratorWithIndex<ImageType> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto & i = it.GetIndex();
    // Distinct values per voxel, negative ones too.
    it.Set(static_cast<short>(i[0] * 7 + i[1] * 131 - i[2] * 53 + (i[0] * i[1]) % 17 - 500));
  }
  return image;
}

inline std::string
Join(double a, double b, double c)
{
  std::ostringstream out;
  out << std::setprecision(12) << a << "\\" << b << "\\" << c;
  return out.str();
}

/** Writes the volume as a DICOM series (one file per slice) with its geometry in the per-slice headers. */
inline void
WriteDicomSeries(const ImageType *   image,
                 const std::string & folder,
                 const std::string & prefix,
                 const std::string & seriesUID,
                 int                 seriesNumber)
{
  using WriterType = itk::ImageSeriesWriter<ImageType, SliceType>;
  auto io = itk::GDCMImageIO::New();
  io->KeepOriginalUIDOn();
  const unsigned int nz = image->GetLargestPossibleRegion().GetSize()[2];
  auto               names = itk::NumericSeriesFileNames::New();
  names->SetStartIndex(1);
  names->SetEndIndex(nz);
  names->SetIncrementIndex(1);
  names->SetSeriesFormat(folder + "/" + prefix + "%03d.dcm");

  const auto &      d = image->GetDirection();
  const std::string orientation = Join(d[0][0], d[1][0], d[2][0]) + "\\" + Join(d[0][1], d[1][1], d[2][1]);
  std::vector<itk::MetaDataDictionary> dictionaries(nz);
  WriterType::DictionaryArrayType      pointers;
  const std::string                    studyUID = "1.2.826.0.1.3680043.2.1125.7001";
  for (unsigned int k = 0; k < nz; ++k)
  {
    itk::MetaDataDictionary & dict = dictionaries[k];
    ImageType::IndexType      index = { { 0, 0, static_cast<itk::IndexValueType>(k) } };
    ImageType::PointType      position;
    image->TransformIndexToPhysicalPoint(index, position);
    itk::EncapsulateMetaData<std::string>(dict, "0008|0060", "CT");
    itk::EncapsulateMetaData<std::string>(dict, "0028|0004", "MONOCHROME2");
    itk::EncapsulateMetaData<std::string>(dict, "0008|0016", "1.2.840.10008.5.1.4.1.1.2");
    itk::EncapsulateMetaData<std::string>(dict, "0008|0018", seriesUID + "." + std::to_string(k + 1));
    itk::EncapsulateMetaData<std::string>(dict, "0020|000d", studyUID);
    itk::EncapsulateMetaData<std::string>(dict, "0020|000e", seriesUID);
    itk::EncapsulateMetaData<std::string>(dict, "0020|0011", std::to_string(seriesNumber));
    itk::EncapsulateMetaData<std::string>(dict, "0020|0013", std::to_string(k + 1));
    itk::EncapsulateMetaData<std::string>(dict, "0020|0032", Join(position[0], position[1], position[2]));
    itk::EncapsulateMetaData<std::string>(dict, "0020|0037", orientation);
    std::ostringstream thickness;
    thickness << image->GetSpacing()[2];
    itk::EncapsulateMetaData<std::string>(dict, "0018|0050", thickness.str());
    itk::EncapsulateMetaData<std::string>(dict, "0018|0088", thickness.str());
    std::ostringstream pixelSpacing;
    pixelSpacing << image->GetSpacing()[1] << "\\" << image->GetSpacing()[0];
    itk::EncapsulateMetaData<std::string>(dict, "0028|0030", pixelSpacing.str());
    pointers.push_back(&dict);
  }
  auto writer = WriterType::New();
  writer->SetInput(image);
  writer->SetImageIO(io);
  writer->SetFileNames(names->GetFileNames());
  writer->SetMetaDataDictionaryArray(&pointers);
  writer->Update();
}

/** Rewrites one element of a DICOM file with GDCM (`value` as the element's bytes). */
inline void
PatchElement(const std::string & file, const gdcm::DataElement & element, bool metaHeader = false)
{
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  ASSERT_TRUE(reader.Read()) << file;
  if (metaHeader)
  {
    // The data set is written in explicit VR little endian, the encoding of the compressed syntaxes, so that only
    // the transfer syntax element lies about it.
    reader.GetFile().GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
    reader.GetFile().GetHeader().Replace(element);
  }
  else
  {
    reader.GetFile().GetDataSet().Replace(element);
  }
  gdcm::Writer writer;
  writer.SetFile(reader.GetFile());
  writer.SetFileName(file.c_str());
  writer.CheckFileMetaInformationOff();
  ASSERT_TRUE(writer.Write()) << file;
}

inline gdcm::DataElement
TextElement(std::uint16_t group, std::uint16_t element, gdcm::VR vr, std::string value)
{
  if (value.size() % 2 != 0)
  {
    value += vr == gdcm::VR::UI ? '\0' : ' ';
  }
  gdcm::DataElement e(gdcm::Tag(group, element));
  e.SetVR(vr);
  e.SetByteValue(value.data(), static_cast<gdcm::VL::Type>(value.size()));
  return e;
}

inline void
PatchText(const std::string & file, std::uint16_t group, std::uint16_t element, gdcm::VR vr, const std::string & value)
{
  PatchElement(file, TextElement(group, element, vr, value));
}

inline void
PatchRowsColumns(const std::string & file, unsigned short rows, unsigned short columns)
{
  gdcm::Attribute<0x0028, 0x0010> r{ rows };
  gdcm::Attribute<0x0028, 0x0011> c{ columns };
  PatchElement(file, r.GetAsDataElement());
  PatchElement(file, c.GetAsDataElement());
}

/** One defect of a series: what is done to a freshly written series, and a phrase the message must hold. */
struct SeriesDefect
{
  std::string                                     name;
  std::function<std::string(const std::string &)> apply; // returns the file the message must name ("" for none)
  std::string                                     phrase;
};

inline std::string
SliceFile(const std::string & folder, unsigned int k)
{
  char name[32];
  std::snprintf(name, sizeof(name), "slice%03u.dcm", k);
  return folder + "/" + name;
}
} // namespace smsmdicomtest

#endif
