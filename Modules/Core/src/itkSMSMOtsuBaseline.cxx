/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMOtsuBaseline.h"

#include "itkConnectedComponentImageFilter.h"
#include "itkImageRegionConstIterator.h"
#include "itkImageRegionIterator.h"
#include "itkMinimumMaximumImageCalculator.h"
#include "itkOtsuThresholdCalculator.h"
#include "itkRelabelComponentImageFilter.h"
#include "itkScalarImageToHistogramGenerator.h"

#include <cmath>

namespace itk
{

Image<unsigned char, 3>::Pointer
SMSMOtsuLargestComponent(const Image<float, 3> * image, bool brightObject, double * threshold)
{
  using ImageType = Image<float, 3>;
  using MaskType = Image<unsigned char, 3>;
  if (image == nullptr || image->GetLargestPossibleRegion().GetNumberOfPixels() == 0)
  {
    itkGenericExceptionMacro("Otsu baseline: the image is empty.");
  }
  auto range = MinimumMaximumImageCalculator<ImageType>::New();
  range->SetImage(image);
  range->Compute();
  if (!(range->GetMaximum() > range->GetMinimum()) || !std::isfinite(range->GetMaximum()) ||
      !std::isfinite(range->GetMinimum()))
  {
    itkGenericExceptionMacro("Otsu baseline: the image is constant or not finite, so it has no threshold.");
  }
  using HistogramGeneratorType = Statistics::ScalarImageToHistogramGenerator<ImageType>;
  auto histogram = HistogramGeneratorType::New();
  histogram->SetInput(image);
  histogram->SetNumberOfBins(256);
  histogram->SetHistogramMin(range->GetMinimum());
  histogram->SetHistogramMax(range->GetMaximum());
  histogram->Compute();
  using CalculatorType = OtsuThresholdCalculator<HistogramGeneratorType::HistogramType, double>;
  auto calculator = CalculatorType::New();
  calculator->SetInput(histogram->GetOutput());
  calculator->Update();
  const double t = calculator->GetThreshold();
  if (threshold != nullptr)
  {
    *threshold = t;
  }

  auto binary = MaskType::New();
  binary->CopyInformation(image);
  binary->SetRegions(image->GetLargestPossibleRegion());
  binary->Allocate();
  ImageRegionConstIterator<ImageType> in(image, image->GetLargestPossibleRegion());
  ImageRegionIterator<MaskType>       out(binary, binary->GetLargestPossibleRegion());
  for (; !in.IsAtEnd(); ++in, ++out)
  {
    out.Set(((in.Get() > t) == brightObject) ? 1 : 0);
  }
  using LabelImageType = Image<unsigned int, 3>;
  auto components = ConnectedComponentImageFilter<MaskType, LabelImageType>::New();
  components->SetInput(binary);
  components->FullyConnectedOff();
  auto relabel = RelabelComponentImageFilter<LabelImageType, LabelImageType>::New();
  relabel->SetInput(components->GetOutput());
  relabel->Update();
  ImageRegionConstIterator<LabelImageType> lt(relabel->GetOutput(), binary->GetLargestPossibleRegion());
  for (out.GoToBegin(); !lt.IsAtEnd(); ++lt, ++out)
  {
    out.Set(lt.Get() == 1 ? 1 : 0);
  }
  return binary;
}

} // end namespace itk
