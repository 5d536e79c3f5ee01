/*=========================================================================
 *
 *  StableMassSpringModels example: read a model and an image, let the model adapt, write the segmentation.
 *
 *  Usage: SegmentImage MODEL.vtp IMAGE SEGMENTATION [DEFORMED_MODEL.vtp]
 *
 *=========================================================================*/
#include "itkCommand.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkSMSMRegistrationFilter.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include <cstdlib>
#include <iostream>

int
main(int argc, char * argv[])
{
  if (argc < 4)
  {
    std::cerr << "Usage: " << argv[0] << " MODEL.vtp IMAGE SEGMENTATION [DEFORMED_MODEL.vtp]" << std::endl;
    return EXIT_FAILURE;
  }
  using ImageType = itk::Image<float, 3>;
  using SegmentationType = itk::Image<unsigned char, 3>;
  try
  {
    auto model = itk::StableMassSpringModelFileReader::New();
    model->SetFileName(argv[1]);
    auto image = itk::ImageFileReader<ImageType>::New();
    image->SetFileName(argv[2]);

    using RegistrationType = itk::SMSMRegistrationFilter<ImageType, SegmentationType>;
    auto registration = RegistrationType::New();
    registration->SetModel(model->GetOutput());
    registration->SetImage(image->GetOutput());

    // Observe the adaptation: one IterationEvent per step.
    auto observer = itk::CStyleCommand::New();
    observer->SetClientData(registration.GetPointer());
    observer->SetConstCallback([](const itk::Object * caller, const itk::EventObject &, void *) {
      const auto * filter = static_cast<const RegistrationType *>(caller);
      if (filter->GetCurrentIteration() % 100 == 0)
      {
        std::cout << "  iteration " << filter->GetCurrentIteration() << ": largest displacement "
                  << filter->GetLastMaximumDisplacement() << " mm" << std::endl;
      }
    });
    registration->AddObserver(itk::IterationEvent(), observer);

    auto writer = itk::ImageFileWriter<SegmentationType>::New();
    writer->SetInput(registration->GetSegmentation());
    writer->SetFileName(argv[3]);
    writer->Update();
    if (argc > 4)
    {
      itk::WriteStableMassSpringModel(registration->GetOutputModel(), argv[4]);
    }
    std::cout << argv[3] << ": " << registration->GetNumberOfIterationsRun() << " iterations, "
              << (registration->GetConverged() ? "converged" : "not converged") << ", "
              << registration->GetElapsedSeconds() << " s" << std::endl;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << e.GetDescription() << std::endl;
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
