/*=========================================================================
 *
 *  StableMassSpringModels: SIGINT and SIGTERM during the automatic placement of smsm segment
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// A signal during the automatic placement stops the command there (issue 31, item 2): exit 1, "interrupted", no
// output file and no temporary file. The model carries a fine placement image (27 times the generator's voxels),
// so the placement is long; the signal is sent once --verbose says the placement has started.
#include "itkSMSMImageIO.h"
#include "itkSMSMPhantom.h"
#include "itkStableMassSpringModelFileWriter.h"
#include "itkStableMassSpringModelGenerator.h"
#include "itkSMSMTestUtilities.h"

#include "itksys/Directory.hxx"
#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

#include <csignal>
#include <iostream>

namespace
{
using ImageType = itk::SMSMPhantomImageType;
using MaskType = itk::SMSMPhantomLabelImageType;

} // namespace

TEST(SmsmPlacementInterrupt, SignalDuringThePlacementStopsItAndWritesNothing)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-placement-interrupt");
  // A ventricle model whose placement image is fine, and a patient.
  itk::SMSMPhantomParameters p;
  p.kind = itk::SMSMPhantomKind::Ventricle;
  p.size = { { 48, 48, 48 } };
  p.spacing = { { 2.5, 2.5, 2.5 } };
  const auto sample = itk::MakeSMSMPhantom(p);
  auto       generator = itk::StableMassSpringModelGenerator<MaskType, ImageType>::New();
  generator->ApplyPreset("ventricle");
  generator->SetSegmentation(sample.segmentation);
  generator->SetIntensityImage(sample.image);
  generator->Update();
  itk::StableMassSpringModel::Pointer model = generator->GetOutput();
  model->DisconnectPipeline();
  // The generator's placement image, three times finer (each voxel split in 3 x 3 x 3).
  const auto &                               coarse = model->GetPlacementImage();
  itk::StableMassSpringModel::PlacementImage fine = coarse;
  for (unsigned int d = 0; d < 3; ++d)
  {
    fine.size[d] = 3 * coarse.size[d];
    fine.spacing[d] = coarse.spacing[d] / 3.0;
  }
  // The first fine voxel's centre lies one fine voxel before the first coarse one's along every grid axis.
  for (unsigned int d = 0; d < 3; ++d)
  {
    fine.origin[d] = coarse.origin[d];
    for (unsigned int e = 0; e < 3; ++e)
    {
      fine.origin[d] -= coarse.direction[d][e] * fine.spacing[e];
    }
  }
  fine.intensities.assign(fine.GetNumberOfVoxels(), 0.0f);
  fine.mask.assign(fine.GetNumberOfVoxels(), 0);
  for (std::size_t k = 0; k < fine.size[2]; ++k)
  {
    for (std::size_t j = 0; j < fine.size[1]; ++j)
    {
      for (std::size_t i = 0; i < fine.size[0]; ++i)
      {
        const std::size_t from = ((k / 3) * coarse.size[1] + j / 3) * coarse.size[0] + i / 3;
        const std::size_t to = (k * fine.size[1] + j) * fine.size[0] + i;
        fine.intensities[to] = coarse.intensities[from];
        fine.mask[to] = coarse.mask[from];
      }
    }
  }
  model->SetPlacementImage(fine);
  std::cout << "placement image " << fine.size[0] << " x " << fine.size[1] << " x " << fine.size[2] << std::endl;
  const std::string modelFile = folder.File("fine.vtp");
  itk::WriteStableMassSpringModel(model, modelFile);
  p.size = { { 56, 56, 56 } };
  p.seed = 5;
  p.translation = itk::SMSMPhantomVector(8.0, 0.0, -4.0);
  const std::string imageFile = folder.File("patient.nii.gz");
  itk::SMSMWriteImage(itk::MakeSMSMPhantom(p).image.GetPointer(), imageFile);

  const std::string out = folder.File("out");
  itksys::SystemTools::MakeDirectory(out);
  for (const int sig : { SIGINT, SIGTERM })
  {
    SCOPED_TRACE(sig);
    const auto result = itk::SMSMTest::RunCommandAndSignal(
      std::string(SMSM_EXECUTABLE) + " segment '" + modelFile + "' '" + imageFile + "' -o '" + out +
        "/seg.nii.gz' --output-model '" + out + "/seg.vtp' --verbose",
      folder.Path(),
      "automatic placement from the model's placement image",
      sig,
      folder.File("output-" + std::to_string(sig) + ".txt"));
    const std::string & text = result.output;
    std::cout << text;
    ASSERT_TRUE(result.signalled) << "the command ended before the placement started:\n" << text;
    ASSERT_NE(result.exitCode, -1) << "the command did not end after the signal";
    EXPECT_EQ(result.exitCode, 1) << text;
    EXPECT_NE(text.find("interrupted; no output file was written"), std::string::npos) << text;
    // It stopped in the placement: the adaptation never reported an iteration.
    EXPECT_EQ(text.find("iteration "), std::string::npos) << text;
    itksys::Directory directory;
    directory.Load(out);
    EXPECT_EQ(directory.GetNumberOfFiles(), 2u) << "files left in " << out; // . and ..
  }
}
