/*=========================================================================
 *
 *  StableMassSpringModels example: the generation steps one by one for one region: mark the regions, spread
 *  sensors over the object by centroid thinning, link them by a pruned Delaunay triangulation, write the
 *  volumetric submodel and the region label image.
 *
 *  Usage: VolumetricSubmodel SEGMENTATION SUBMODEL.vtp REGIONS [SENSOR_SPACING_MM]
 *
 *=========================================================================*/
#include "itkDelaunaySpringFilter.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkRegionMarkingFilter.h"
#include "itkSensorCentroidThinningFilter.h"
#include "itkStableMassSpringModelFileWriter.h"

#include <cstdlib>
#include <iostream>

int
main(int argc, char * argv[])
{
  if (argc < 4)
  {
    std::cerr << "Usage: " << argv[0] << " SEGMENTATION SUBMODEL.vtp REGIONS [SENSOR_SPACING_MM]" << std::endl;
    return EXIT_FAILURE;
  }
  using SegmentationType = itk::Image<unsigned char, 3>;
  using LabelImageType = itk::Image<unsigned char, 3>;
  try
  {
    auto reader = itk::ImageFileReader<SegmentationType>::New();
    reader->SetFileName(argv[1]);

    using MarkingType = itk::RegionMarkingFilter<SegmentationType, LabelImageType>;
    auto marking = MarkingType::New();
    marking->SetInput(reader->GetOutput());
    marking->SetInnerRegionMethod(itk::RegionMarkingFilterEnums::InnerRegion::Hull);

    using ThinningType = itk::SensorCentroidThinningFilter<LabelImageType>;
    auto thinning = ThinningType::New();
    thinning->SetRegionImage(marking->GetOutput());
    thinning->SetRegionLabel(MarkingType::ObjectLabel);
    thinning->SetNeighbourhoodRadius(argc > 4 ? std::atof(argv[4]) : 8.0);
    thinning->SetTargetIntensity(1.0);
    thinning->UseGivenTargetIntensityOn();

    using DelaunayType = itk::DelaunaySpringFilter<LabelImageType>;
    auto delaunay = DelaunayType::New();
    delaunay->SetInput(thinning->GetOutput());
    delaunay->SetRegionImage(marking->GetOutput());
    delaunay->SetRegionLabel(MarkingType::ObjectLabel);

    auto writer = itk::StableMassSpringModelFileWriter::New();
    writer->SetInput(delaunay->GetOutput());
    writer->SetFileName(argv[2]);
    writer->Update();

    auto labels = itk::ImageFileWriter<LabelImageType>::New();
    labels->SetInput(marking->GetOutput());
    labels->SetFileName(argv[3]);
    labels->Update();

    const auto stats = delaunay->GetOutput()->ComputeStatistics();
    std::cout << argv[2] << ": " << stats.sensors << " sensors, " << stats.springs << " springs, mean degree "
              << stats.meanDegree << " (" << thinning->GetNumberOfSeeds() << " seeds, "
              << thinning->GetNumberOfIterations() << " thinning iterations)" << std::endl;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << e.GetDescription() << std::endl;
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
