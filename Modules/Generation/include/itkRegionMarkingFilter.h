/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRegionMarkingFilter_h
#define itkRegionMarkingFilter_h

#include "itkImage.h"
#include "itkImageToImageFilter.h"
#include "itkMacro.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace itk
{

struct SMSMConvexHull3D;

/** \class RegionMarkingFilterEnums
 * \brief Enumerations of RegionMarkingFilter.
 * \ingroup StableMassSpringModels
 */
class RegionMarkingFilterEnums
{
public:
  /** How the inner region (the region the object encloses or half-encloses) is marked. */
  enum class InnerRegion : std::uint8_t
  {
    /** No inner region: the output holds the object only. */
    None = 0,
    /** Background not connected to the image's outside through background (face connectivity; the image
     * border counts as outside). Marks closed cavities; a cup open to the outside has none. */
    Fill = 1,
    /** Voxels whose centre is inside the object's convex hull (physical space), minus the object. Marks the
     * cavity of cups open to the outside, plus small artefacts at non-convex parts (removed by the component
     * filter). */
    Hull = 2
  };
};

/** "none", "fill" or "hull". */
inline std::string
ToString(RegionMarkingFilterEnums::InnerRegion value)
{
  switch (value)
  {
    case RegionMarkingFilterEnums::InnerRegion::None:
      return "none";
    case RegionMarkingFilterEnums::InnerRegion::Fill:
      return "fill";
    case RegionMarkingFilterEnums::InnerRegion::Hull:
      return "hull";
  }
  return "unknown";
}

inline std::ostream &
operator<<(std::ostream & out, RegionMarkingFilterEnums::InnerRegion value)
{
  return out << ToString(value);
}

/** Parses "none", "fill" or "hull" (any case); throws an itk::ExceptionObject for anything else. */
inline RegionMarkingFilterEnums::InnerRegion
InnerRegionFromString(const std::string & name)
{
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower == "none")
  {
    return RegionMarkingFilterEnums::InnerRegion::None;
  }
  if (lower == "fill")
  {
    return RegionMarkingFilterEnums::InnerRegion::Fill;
  }
  if (lower == "hull")
  {
    return RegionMarkingFilterEnums::InnerRegion::Hull;
  }
  itkGenericExceptionMacro("Unknown inner region method '" << name << "': use none, fill or hull.");
}

/** \class RegionMarkingFilter
 * \brief Marks the regions a Stable Mass-Spring Model represents (paper section 5.1): the object, optionally
 * the inner region it encloses, with small artefact components removed.
 *
 * Input: a 3D binary or label image of any pixel type (float images holding 0 and 1 work). The object is
 * the voxels equal to InputObjectLabel; the default 0 means "the input is binary": it must hold exactly one
 * non-zero value. Bad input throws an itk::ExceptionObject that says what is wrong (empty segmentation, label
 * not present, several labels without a chosen one, non-integer or NaN values); see SMSMExtractObjectMask().
 *
 * Output: a label image on the input's grid (same region, spacing, origin, direction) with
 * BackgroundLabel (0), ObjectLabel (1) and InnerLabel (2).
 *
 * Steps; only the first reads the whole image, the others work on the crop: the object's bounding box grown by
 * one voxel (within the image; outside it everything is background connected to the border):
 * -# check the input and find the object's bounding box (SMSMScanSegmentation()); read the object's mask on the
 *    crop;
 * -# remove object components smaller than MinimumComponentVolume (mm^3) (before inner marking, so specks
 *    neither shape the hull nor leave holes in the filled region);
 * -# mark the inner region (InnerRegionMethod): None; Fill (BinaryFillholeImageFilter: background components
 *    that do not reach the image border through face-connected background); or Hull (voxel centres inside the
 *    convex hull of the object's voxel centres in physical space, minus the object: SMSMComputeConvexHull3D() of
 *    the first and last object voxel of each grid line, then each line clipped by the hull's facet half-spaces,
 *    with a tolerance of 1e-6 of the smallest spacing so that centres on a facet are inside);
 * -# remove inner components smaller than MinimumComponentVolume;
 * -# write the labels of the crop into the output (SMSMAllocateZeroed(): the voxels outside the crop are
 *    background without being written).
 *
 * Components are face-connected (6-neighbourhood), or 26-connected with FullyConnected on
 * (ConnectedComponentImageFilter, RelabelComponentImageFilter); their volume is voxels times the voxel volume, so
 * the threshold means the same on any grid. Removed voxels become background. The result does not depend on the
 * number of threads. Statistics of the last update: GetNumberOfObjectVoxels(), GetNumberOfInnerVoxels(),
 * GetNumberOfRemovedObjectComponents(), GetNumberOfRemovedInnerComponents(), ...
 *
 * Throws when the object vanishes because all its components are smaller than MinimumComponentVolume.
 * Honours AbortGenerateData: the filter checks it at every progress step (between the steps, and during the
 * input scan and the hull clip) and throws itk::ProcessAborted, leaving no output.
 *
 * \par References
 * Dornheim J., Seim H., Preim B., Hertel I., Strauss G.: "Automatic Generation of Dynamic 3D Models for
 * Medical Segmentation Tasks", Proc. SPIE Medical Imaging 2006, section 5.1 (region marking).
 *
 * \ingroup StableMassSpringModels
 */
template <typename TInputImage, typename TOutputImage = Image<unsigned char, 3>>
class ITK_TEMPLATE_EXPORT RegionMarkingFilter : public ImageToImageFilter<TInputImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RegionMarkingFilter);

  using Self = RegionMarkingFilter;
  using Superclass = ImageToImageFilter<TInputImage, TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(RegionMarkingFilter, ImageToImageFilter);

  static constexpr unsigned int ImageDimension = TInputImage::ImageDimension;
  static_assert(TInputImage::ImageDimension == 3, "RegionMarkingFilter works on 3D images");
  static_assert(TOutputImage::ImageDimension == 3, "RegionMarkingFilter writes 3D images");

  using InputImageType = TInputImage;
  using OutputImageType = TOutputImage;
  using OutputPixelType = typename TOutputImage::PixelType;
  using InnerRegionEnum = RegionMarkingFilterEnums::InnerRegion;
  using MaskImageType = Image<std::uint8_t, 3>;

  /** Label values of the output. */
  static constexpr OutputPixelType BackgroundLabel = 0;
  static constexpr OutputPixelType ObjectLabel = 1;
  static constexpr OutputPixelType InnerLabel = 2;

  /** Input value of the object; 0 (default): the input must be binary (one non-zero value, the object). */
  itkSetMacro(InputObjectLabel, double);
  itkGetConstMacro(InputObjectLabel, double);

  /** How the inner region is marked (default None). */
  itkSetEnumMacro(InnerRegionMethod, InnerRegionEnum);
  itkGetEnumMacro(InnerRegionMethod, InnerRegionEnum);

  /** Connected components (of the object and of the inner region) smaller than this volume in mm^3 are
   * removed (set to background). Default 10 mm^3; 0 keeps everything. */
  itkSetClampMacro(MinimumComponentVolume, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(MinimumComponentVolume, double);

  /** Components use 26-connectivity when on, face (6-) connectivity when off (default). The background of
   * the Fill method is always face-connected. */
  itkSetMacro(FullyConnected, bool);
  itkGetConstMacro(FullyConnected, bool);
  itkBooleanMacro(FullyConnected);

  /** Statistics of the last update. */
  itkGetConstMacro(NumberOfObjectVoxels, SizeValueType);
  itkGetConstMacro(NumberOfInnerVoxels, SizeValueType);
  itkGetConstMacro(NumberOfObjectComponents, SizeValueType);
  itkGetConstMacro(NumberOfInnerComponents, SizeValueType);
  itkGetConstMacro(NumberOfRemovedObjectComponents, SizeValueType);
  itkGetConstMacro(NumberOfRemovedInnerComponents, SizeValueType);
  itkGetConstMacro(NumberOfRemovedObjectVoxels, SizeValueType);
  itkGetConstMacro(NumberOfRemovedInnerVoxels, SizeValueType);
  /** Distinct facet planes of the convex hull (Hull method), 0 otherwise. */
  itkGetConstMacro(NumberOfHullPlanes, SizeValueType);

  /** A box of the output (index region) that holds every voxel not labelled background: the object's bounding
   * box grown by one voxel within the image (available after Update()). Later steps can restrict their scans
   * to it, e.g. SensorCentroidThinningFilter::SetSearchRegion(). */
  itkGetConstReferenceMacro(LabelledRegion, typename TOutputImage::RegionType);
  /** Volume of one voxel (mm^3) of the last input. */
  itkGetConstMacro(VoxelVolume, double);

  /** Removed components of both regions. */
  SizeValueType
  GetNumberOfRemovedComponents() const
  {
    return m_NumberOfRemovedObjectComponents + m_NumberOfRemovedInnerComponents;
  }
  /** Object and inner volume (mm^3) of the output. */
  double
  GetObjectVolume() const
  {
    return static_cast<double>(m_NumberOfObjectVoxels) * m_VoxelVolume;
  }
  double
  GetInnerVolume() const
  {
    return static_cast<double>(m_NumberOfInnerVoxels) * m_VoxelVolume;
  }

protected:
  RegionMarkingFilter();
  ~RegionMarkingFilter() override = default;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  /** The whole input is needed, and the whole output is produced. */
  void
  GenerateInputRequestedRegion() override;
  void
  EnlargeOutputRequestedRegion(DataObject * output) override;

  void
  GenerateData() override;

private:
  /** Counts of RemoveSmallComponents(). */
  struct ComponentCount
  {
    SizeValueType kept{ 0 };
    SizeValueType keptVoxels{ 0 };
    SizeValueType removed{ 0 };
    SizeValueType removedVoxels{ 0 };
    SizeValueType largestVoxels{ 0 };
  };

  /** A zero mask on the crop (m_LabelledRegion) with the input's geometry. */
  typename MaskImageType::Pointer
  NewMask() const;

  /** Sets the components of `mask` smaller than the minimum volume to 0. */
  ComponentCount
  RemoveSmallComponents(MaskImageType * mask);

  /** Fill: the background not connected to the image border. */
  typename MaskImageType::Pointer
  MarkFilledRegion(const MaskImageType * object);

  /** Hull: background voxels whose centre lies inside the object's convex hull. */
  typename MaskImageType::Pointer
  MarkHullRegion(const MaskImageType * object);

  /** The steps of MarkHullRegion: the line ends that shape the object's hull, the facet planes that can bound each
   * slice of the crop (a fixed third index), and the hull's background voxels on one slice. */
  std::vector<std::array<double, 3>>
  HullPoints(const MaskImageType * object) const;
  std::vector<std::vector<std::array<double, 4>>>
  HullPlanesBySlice(const MaskImageType * object, const SMSMConvexHull3D & hull) const;
  void
  MarkHullSlice(const MaskImageType *                      object,
                const std::vector<std::array<double, 4>> & planes,
                SizeValueType                              k,
                MaskImageType *                            inner) const;

  /** The index of the crop's voxel (i, j, k). */
  typename MaskImageType::IndexType
  CropIndex(SizeValueType i, SizeValueType j, SizeValueType k) const;

  /** UpdateProgress, then throws ProcessAborted when AbortGenerateData is on. */
  void
  ProgressOrAbort(double progress);

  double          m_InputObjectLabel{ 0.0 };
  InnerRegionEnum m_InnerRegionMethod{ InnerRegionEnum::None };
  double          m_MinimumComponentVolume{ 10.0 };
  bool            m_FullyConnected{ false };

  SizeValueType m_NumberOfObjectVoxels{ 0 };
  SizeValueType m_NumberOfInnerVoxels{ 0 };
  SizeValueType m_NumberOfObjectComponents{ 0 };
  SizeValueType m_NumberOfInnerComponents{ 0 };
  SizeValueType m_NumberOfRemovedObjectComponents{ 0 };
  SizeValueType m_NumberOfRemovedInnerComponents{ 0 };
  SizeValueType m_NumberOfRemovedObjectVoxels{ 0 };
  SizeValueType m_NumberOfRemovedInnerVoxels{ 0 };
  SizeValueType m_NumberOfHullPlanes{ 0 };
  double        m_VoxelVolume{ 0.0 };

  typename TOutputImage::RegionType m_LabelledRegion;
};

} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkRegionMarkingFilter.hxx"
#endif

#endif
