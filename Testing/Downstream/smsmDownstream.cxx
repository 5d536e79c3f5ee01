// Downstream use of the installed module: mark the regions of a synthetic cup-shaped segmentation, build a
// small model by hand, write it and read it back.
#include "itkRegionMarkingFilter.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include "itkImageRegionIteratorWithIndex.h"

#include <cstdlib>
#include <iostream>

int
main(int argc, char * argv[])
{
  if (argc != 2)
  {
    std::cerr << "usage: " << argv[0] << " MODEL.vtp" << std::endl;
    return EXIT_FAILURE;
  }
  try
  {
    // An open cup: a spherical shell (radii 8 and 14 voxels) cut at z > 20.
    using MaskType = itk::Image<unsigned char, 3>;
    auto                 mask = MaskType::New();
    MaskType::RegionType region({ { 0, 0, 0 } }, { { 40, 40, 40 } });
    mask->SetRegions(region);
    mask->Allocate();
    itk::ImageRegionIteratorWithIndex<MaskType> it(mask, region);
    for (; !it.IsAtEnd(); ++it)
    {
      const auto   idx = it.GetIndex();
      const double r2 =
        (idx[0] - 20.0) * (idx[0] - 20.0) + (idx[1] - 20.0) * (idx[1] - 20.0) + (idx[2] - 20.0) * (idx[2] - 20.0);
      it.Set(r2 <= 14 * 14 && r2 > 8 * 8 && idx[2] <= 24 ? 1 : 0);
    }
    using FilterType = itk::RegionMarkingFilter<MaskType>;
    auto marking = FilterType::New();
    marking->SetInput(mask);
    marking->SetInnerRegionMethod(itk::RegionMarkingFilterEnums::InnerRegion::Hull);
    marking->Update();
    std::size_t                             inner = 0;
    itk::ImageRegionConstIterator<MaskType> lt(marking->GetOutput(), region);
    for (; !lt.IsAtEnd(); ++lt)
    {
      inner += lt.Get() == FilterType::InnerLabel;
    }
    std::cout << "inner region voxels: " << inner << std::endl;
    if (inner == 0)
    {
      std::cerr << "the cup's cavity was not marked" << std::endl;
      return EXIT_FAILURE;
    }

    auto                                    model = itk::StableMassSpringModel::New();
    itk::StableMassSpringModel::SensorGroup group;
    group.name = "demo";
    model->AddGroup(group);
    itk::StableMassSpringModel::Mass m;
    for (int i = 0; i < 4; ++i)
    {
      m.position[0] = i % 2;
      m.position[1] = i / 2;
      m.position[2] = 0.5 * i;
      model->AddMass(m);
    }
    model->AddSpring(0, 1);
    model->AddSpring(1, 2);
    model->AddSpring(2, 3);
    model->Anchor();
    itk::WriteStableMassSpringModel(model, argv[1]);
    auto read = itk::ReadStableMassSpringModel(argv[1]);
    std::cout << "model: " << read->GetNumberOfMasses() << " masses, " << read->GetNumberOfSprings() << " springs"
              << std::endl;
    return read->GetNumberOfSprings() == 3 ? EXIT_SUCCESS : EXIT_FAILURE;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << e << std::endl;
    return EXIT_FAILURE;
  }
}
