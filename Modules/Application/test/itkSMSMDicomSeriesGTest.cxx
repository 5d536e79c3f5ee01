/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMImageIO.h"
#include "itkSMSMTestUtilities.h"

#include "itkSMSMDicomTestSeries.h"

#include "itkEuler3DTransform.h"

#include "gtest/gtest.h"

#include <functional>
#include <iostream>
#include <unistd.h>

using namespace smsmdicomtest;

namespace
{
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

std::string
ExpectRefused(const std::string & folder, const std::string & file, const std::string & phrase, const std::string & uid)
{
  try
  {
    itk::SMSMReadImage<ImageType>(folder, uid);
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string what = e.GetDescription();
    EXPECT_NE(what.find(folder), std::string::npos) << what;
    if (!file.empty())
    {
      EXPECT_NE(what.find(file), std::string::npos) << what;
    }
    EXPECT_NE(what.find(phrase), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what;
  }
  ADD_FAILURE() << folder << " was read without an error";
  return {};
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

TEST(SMSMDicomSeries, ReadsOnlyTheNamedSeriesOfSeveral)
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
  // Without a series named, none is chosen for the user: the message lists both UIDs in full.
  const std::string several = ExpectRefused(folder.Path(), "", "holds 2 DICOM series", "");
  EXPECT_NE(several.find(largeUID + " (12 slices)"), std::string::npos) << several;
  EXPECT_NE(several.find(smallUID + " (6 slices)"), std::string::npos) << several;
  const ImageType::Pointer chosen = itk::SMSMReadImage<ImageType>(folder.Path(), largeUID);
  EXPECT_EQ(chosen->GetLargestPossibleRegion().GetSize()[2], 12u);
  ExpectSameImage(large, chosen, "named large series");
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

TEST(SMSMDicomSeries, RefusesEachDefectOfASeries)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-dicom-defects");
  ImageType::DirectionType       identity;
  identity.SetIdentity();
  const unsigned int              nx = 24, ny = 20, nz = 10;
  const ImageType::Pointer        volume = MakeVolume(nx, ny, nz, identity);
  const std::string               uid = "1.2.826.0.1.3680043.2.1125.7003.1";
  const std::string               middle = "slice005.dcm";
  const std::vector<SeriesDefect> defects = {
    { "cut-short",
      [&](const std::string & f) {
        const std::string           file = SliceFile(f, 5);
        itksys::SystemTools::Stat_t st;
        itksys::SystemTools::Stat(file, &st);
        EXPECT_EQ(::truncate(file.c_str(), st.st_size - 101), 0);
        return file;
      },
      "cut short" },
    { "cut-to-header",
      [&](const std::string & f) {
        const std::string           file = SliceFile(f, 5);
        itksys::SystemTools::Stat_t st;
        itksys::SystemTools::Stat(file, &st);
        EXPECT_EQ(::truncate(file.c_str(), st.st_size - nx * ny * 2 + 10), 0);
        return file;
      },
      "cut short" },
    { "rows-too-many",
      [&](const std::string & f) {
        PatchRowsColumns(SliceFile(f, 5), ny + 1, nx);
        return SliceFile(f, 5);
      },
      "Rows or Columns are wrong" },
    { "columns-too-few",
      [&](const std::string & f) {
        PatchRowsColumns(SliceFile(f, 5), ny, nx - 2);
        return SliceFile(f, 5);
      },
      "Rows or Columns are wrong" },
    { "rows-and-columns-swapped-on-every-slice",
      [&](const std::string & f) {
        for (unsigned int k = 1; k <= nz; ++k)
        {
          PatchRowsColumns(SliceFile(f, k), ny / 2, nx * 2 + 2);
        }
        return SliceFile(f, 1);
      },
      "Rows or Columns are wrong" },
    { "missing-middle-slice",
      [&](const std::string & f) {
        std::remove(SliceFile(f, 5).c_str());
        return SliceFile(f, 6);
      },
      "a slice is missing" },
    { "irregular-spacing",
      [&](const std::string & f) {
        PatchText(SliceFile(f, 3), 0x0020, 0x0032, gdcm::VR::DS, "-12.5\\30.25\\110.1");
        return SliceFile(f, 3);
      },
      "a slice is missing" },
    { "duplicate-position",
      [&](const std::string & f) {
        PatchText(SliceFile(f, 4), 0x0020, 0x0032, gdcm::VR::DS, "-12.5\\30.25\\109");
        return "";
      },
      "duplicate" },
    { "in-plane-shift",
      [&](const std::string & f) {
        PatchText(SliceFile(f, 7), 0x0020, 0x0032, gdcm::VR::DS, "-11.5\\30.25\\119");
        return SliceFile(f, 7);
      },
      "within the slice plane" },
    { "orientation-nan",
      [&](const std::string & f) {
        PatchText(SliceFile(f, 5), 0x0020, 0x0037, gdcm::VR::DS, "nan\\0\\0\\0\\1\\0");
        return SliceFile(f, 5);
      },
      "ImageOrientationPatient" },
    { "orientation-zero",
      [&](const std::string & f) {
        for (unsigned int k = 1; k <= nz; ++k)
        {
          PatchText(SliceFile(f, k), 0x0020, 0x0037, gdcm::VR::DS, "0\\0\\0\\0\\0\\0");
        }
        return SliceFile(f, 1);
      },
      "ImageOrientationPatient" },
    { "orientation-other",
      [&](const std::string & f) {
        PatchText(SliceFile(f, 5), 0x0020, 0x0037, gdcm::VR::DS, "1\\0\\0\\0\\0.8\\0.6");
        return SliceFile(f, 5);
      },
      "another orientation" },
    { "pixel-spacing-zero",
      [&](const std::string & f) {
        for (unsigned int k = 1; k <= nz; ++k)
        {
          PatchText(SliceFile(f, k), 0x0028, 0x0030, gdcm::VR::DS, "0\\0");
        }
        return SliceFile(f, 1);
      },
      "PixelSpacing" },
    { "pixel-spacing-nan",
      [&](const std::string & f) {
        PatchText(SliceFile(f, 5), 0x0028, 0x0030, gdcm::VR::DS, "nan\\0.75");
        return SliceFile(f, 5);
      },
      "PixelSpacing" },
    { "pixel-spacing-other",
      [&](const std::string & f) {
        PatchText(SliceFile(f, 5), 0x0028, 0x0030, gdcm::VR::DS, "0.8\\0.75");
        return SliceFile(f, 5);
      },
      "another PixelSpacing" },
    { "slice-of-other-size",
      [&](const std::string & f) {
        // A slice of another size in the same series (its pixel data matches its own Rows and Columns).
        const ImageType::Pointer other = MakeVolume(nx - 4, ny, nz, identity);
        const std::string        sub = f + "-other";
        itksys::SystemTools::MakeDirectory(sub);
        WriteDicomSeries(other, sub, "slice", uid, 1);
        itksys::SystemTools::CopyFileAlways(SliceFile(sub, 5), SliceFile(f, 5));
        itksys::SystemTools::RemoveADirectory(sub);
        return SliceFile(f, 5);
      },
      "is a slice of 20 x 20 pixels" },
    { "jpeg-declared-raw-data",
      [&](const std::string & f) {
        PatchElement(SliceFile(f, 5), TextElement(0x0002, 0x0010, gdcm::VR::UI, "1.2.840.10008.1.2.4.50"), true);
        return SliceFile(f, 5);
      },
      "holds uncompressed pixel data" },
    { "jpeg2000-declared-raw-data",
      [&](const std::string & f) {
        for (unsigned int k = 1; k <= nz; ++k)
        {
          PatchElement(SliceFile(f, k), TextElement(0x0002, 0x0010, gdcm::VR::UI, "1.2.840.10008.1.2.4.90"), true);
        }
        return SliceFile(f, 1);
      },
      "holds uncompressed pixel data" },
  };
  for (const SeriesDefect & defect : defects)
  {
    SCOPED_TRACE(defect.name);
    const std::string sub = folder.File(defect.name);
    itksys::SystemTools::MakeDirectory(sub);
    WriteDicomSeries(volume, sub, "slice", uid, 1);
    const std::string file = defect.apply(sub);
    const std::string what = ExpectRefused(sub, file, defect.phrase, "");
    std::cout << defect.name << ": " << what << std::endl;
  }
  // The good series reads as written; so does one with a missing slice when irregular spacing is allowed, at the
  // mean spacing of its slices.
  const std::string good = folder.File("good");
  itksys::SystemTools::MakeDirectory(good);
  WriteDicomSeries(volume, good, "slice", uid, 1);
  ExpectSameImage(volume, itk::SMSMReadImage<ImageType>(good), "good series");
  std::remove(SliceFile(good, 5).c_str());
  const ImageType::Pointer gap = itk::SMSMReadImage<ImageType>(good, "", true);
  EXPECT_EQ(gap->GetLargestPossibleRegion().GetSize()[2], nz - 1);
  EXPECT_NEAR(gap->GetSpacing()[2], 2.5 * (nz - 1) / (nz - 2), 1e-4);
}
