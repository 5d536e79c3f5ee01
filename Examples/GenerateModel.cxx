/*=========================================================================
 *
 *  StableMassSpringModels example: read a sample segmentation (and its image), generate a model, write it.
 *
 *  Usage: GenerateModel SEGMENTATION IMAGE MODEL.vtp [ventricle|cartilage]
 *
 *=========================================================================*/
#include "itkImageFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"
#include "itkStableMassSpringModelGenerator.h"

#include <cstdlib>
#include <iostream>

int
main(int argc, char * argv[])
{
  if (argc < 4)
  {
    std::cerr << "Usage: " << argv[0] << " SEGMENTATION IMAGE MODEL.vtp [ventricle|cartilage]" << std::endl;
    return EXIT_FAILURE;
  }
  using SegmentationType = itk::Image<unsigned char, 3>;
  using ImageType = itk::Image<float, 3>;
  try
  {
    // The generator is an ordinary pipeline filter: readers in, a model out.
    auto segmentation = itk::ImageFileReader<SegmentationType>::New();
    segmentation->SetFileName(argv[1]);
    auto image = itk::ImageFileReader<ImageType>::New();
    image->SetFileName(argv[2]);

    using GeneratorType = itk::StableMassSpringModelGenerator<SegmentationType, ImageType>;
    auto generator = GeneratorType::New();
    generator->ApplyPreset(argc > 4 ? argv[4] : "ventricle");
    generator->SetSegmentation(segmentation->GetOutput());
    generator->SetIntensityImage(image->GetOutput());

    auto writer = itk::StableMassSpringModelFileWriter::New();
    writer->SetInput(generator->GetOutput());
    writer->SetFileName(argv[3]);
    writer->Update();

    const auto stats = generator->GetOutput()->ComputeStatistics();
    std::cout << argv[3] << ": " << stats.sensors << " sensors, " << stats.springs << " springs, " << stats.faces
              << " faces, mean degree " << stats.meanDegree << std::endl;
    for (const auto & step : generator->GetStepTimes())
    {
      std::cout << "  " << step.first << ": " << step.second << " s" << std::endl;
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << e.GetDescription() << std::endl;
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
