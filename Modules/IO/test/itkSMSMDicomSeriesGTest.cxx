/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMImageIO.h"
#include "itkSMSMTestUtilities.h"

#include "itkEuler3DTransform.h"
#include "itkGDCMImageIO.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkImageSeriesWriter.h"
#include "itkMetaDataObject.h"
#include "itkNumericSeriesFileNames.h"

#include "gtest/gtest.h"

#include <iomanip>
#include <iostream>
#include <sstream>

namespace
{
using ImageType = itk::Image<short, 3>;
using SliceType = itk::Image<short, 2>;

ImageType::Pointer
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

std::string
Join(double a, double b, double c)
{
  std::ostringstream out;
  out << std::setprecision(12) << a << "\\" << b << "\\" << c;
  return out.str();
}

/** Writes the volume as a DICOM series (one file per slice) with its geometry in the per-slice headers. */
void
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

void
ExpectSameImage(const ImageType * expected, const ImageType * actual, const std::string & what)
{
  SCOPED_TRACE(what);
  ASSERT_EQ(expected->GetLargestPossibleRegion().GetSize(), actual->GetLargestPossibleRegion().GetSize());
  double maxGeometry = 0.0;
  for (unsigned int i = 0; i < 3; ++i)
  {
    maxGeometry = std::max(maxGeometry, std::abs(expected->GetSpacing()[i] - actual->GetSpacing()[i]));
    maxGeometry = std::max(maxGeometry, std::abs(expected->GetOrigin()[i] - actual->GetOrigin()[i]));
    for (unsigned int j = 0; j < 3; ++j)
    {
      maxGeometry = std::max(maxGeometry, std::abs(expected->GetDirection()[i][j] - actual->GetDirection()[i][j]));
    }
  }
  std::cout << what << ": spacing " << actual->GetSpacing() << ", origin " << actual->GetOrigin()
            << ", largest geometry difference " << maxGeometry << std::endl;
  EXPECT_LE(maxGeometry, 1e-4) << "expected direction\n"
                               << expected->GetDirection() << "actual\n"
                               << actual->GetDirection();
  const std::size_t n = expected->GetLargestPossibleRegion().GetNumberOfPixels();
  std::size_t       different = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    different += expected->GetBufferPointer()[i] != actual->GetBufferPointer()[i];
  }
  std::cout << what << ": " << different << " of " << n << " voxels differ" << std::endl;
  EXPECT_EQ(different, 0u);
}

ImageType::DirectionType
Oblique()
{
  auto rotation = itk::Euler3DTransform<double>::New();
  rotation->SetRotation(0.2, -0.1, 0.35);
  ImageType::DirectionType direction;
  direction = rotation->GetMatrix();
  return direction;
}
} // namespace

TEST(SMSMDicomSeries, ReadsTheSameVolumeAsNifti)
{
  itk::SMSMTest::TemporaryFolder folder;
  for (const bool oblique : { false, true })
  {
    ImageType::DirectionType direction;
    direction.SetIdentity();
    if (oblique)
    {
      direction = Oblique();
    }
    const std::string sub = folder.File(oblique ? "oblique" : "axial");
    itksys::SystemTools::MakeDirectory(sub);
    const ImageType::Pointer volume = MakeVolume(32, 28, 20, direction);
    WriteDicomSeries(volume, sub, "slice", "1.2.826.0.1.3680043.2.1125.7001.1", 1);
    itk::SMSMWriteImage(volume.GetPointer(), folder.File(oblique ? "oblique.nii.gz" : "axial.nii.gz"));
    const ImageType::Pointer fromDicom = itk::SMSMReadImage<ImageType>(sub);
    const ImageType::Pointer fromNifti =
      itk::SMSMReadImage<ImageType>(folder.File(oblique ? "oblique.nii.gz" : "axial.nii.gz"));
    ExpectSameImage(volume, fromNifti, oblique ? "oblique NIfTI" : "axial NIfTI");
    ExpectSameImage(volume, fromDicom, oblique ? "oblique DICOM" : "axial DICOM");
    ExpectSameImage(fromNifti, fromDicom, oblique ? "oblique DICOM vs NIfTI" : "axial DICOM vs NIfTI");
  }
}

TEST(SMSMDicomSeries, PicksTheLargestSeriesOrTheNamedOne)
{
  itk::SMSMTest::TemporaryFolder folder;
  ImageType::DirectionType       identity;
  identity.SetIdentity();
  const ImageType::Pointer large = MakeVolume(24, 20, 12, identity);
  const ImageType::Pointer small = MakeVolume(24, 20, 6, identity);
  const std::string        largeUID = "1.2.826.0.1.3680043.2.1125.7002.1";
  const std::string        smallUID = "1.2.826.0.1.3680043.2.1125.7002.2";
  // The small series is written first (its files sort first).
  WriteDicomSeries(small, folder.Path(), "a", smallUID, 2);
  WriteDicomSeries(large, folder.Path(), "b", largeUID, 1);
  const ImageType::Pointer chosen = itk::SMSMReadImage<ImageType>(folder.Path());
  EXPECT_EQ(chosen->GetLargestPossibleRegion().GetSize()[2], 12u);
  ExpectSameImage(large, chosen, "default series");
  // The series is named by its SeriesInstanceUID.
  const ImageType::Pointer named = itk::SMSMReadImage<ImageType>(folder.Path(), smallUID);
  EXPECT_EQ(named->GetLargestPossibleRegion().GetSize()[2], 6u);
  ExpectSameImage(small, named, "named series");
  const ImageType::Pointer namedLarge = itk::SMSMReadImage<ImageType>(folder.Path(), largeUID);
  EXPECT_EQ(namedLarge->GetLargestPossibleRegion().GetSize()[2], 12u);

  try
  {
    itk::SMSMReadImage<ImageType>(folder.Path(), "1.2.3.4");
    ADD_FAILURE() << "no exception for an unknown series UID";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string what = e.GetDescription();
    std::cout << what << std::endl;
    EXPECT_NE(what.find("1.2.3.4"), std::string::npos);
    EXPECT_NE(what.find(largeUID), std::string::npos);
    EXPECT_NE(what.find(smallUID), std::string::npos);
  }
}

TEST(SMSMDicomSeries, FolderWithoutDicomThrows)
{
  itk::SMSMTest::TemporaryFolder folder;
  {
    std::ofstream text(folder.File("notes.txt"));
    text << "not an image\n";
  }
  try
  {
    itk::SMSMReadImage<ImageType>(folder.Path());
    ADD_FAILURE() << "no exception for a folder without DICOM files";
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cout << e.GetDescription() << std::endl;
    EXPECT_NE(std::string(e.GetDescription()).find("no DICOM series"), std::string::npos);
  }
  EXPECT_THROW(itk::SMSMReadImage<ImageType>(folder.File("missing.nii.gz")), itk::ExceptionObject);
  EXPECT_THROW(itk::SMSMReadImage<ImageType>(folder.File("notes.txt")), itk::ExceptionObject);
}
