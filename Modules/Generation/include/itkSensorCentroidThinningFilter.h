/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSensorCentroidThinningFilter_h
#define itkSensorCentroidThinningFilter_h

#include "itkImage.h"
#include "itkProcessObject.h"
#include "detail/itkSMSMSensorThinning.h"
#include "itkStableMassSpringModel.h"

#include <string>
#include <vector>

namespace itk
{

/** \class SensorCentroidThinningFilter
 * \brief Spreads intensity sensors evenly over one region of a label image (the volumetric submodel of
 * section 5.2 of the paper, without springs; see DelaunaySpringFilter for those).
 *
 * The input is a region label image (for example the output of RegionMarkingFilter) and the label of the
 * region to model. The output is a StableMassSpringModel with one sensor group of kind Volumetric whose
 * masses carry intensity sensors, evenly spread over the region, with no springs.
 *
 * The method, in physical space throughout (spacing, origin and direction cosines of the image are
 * honoured; the direction matrix is assumed orthonormal, as ITK assumes for images read from files):
 * -# \b Seeding, linear in the number of voxels: the voxel grid is partitioned into blocks of
 *    max(1, round(SeedSpacing / spacing_d)) voxels along axis d. Every block holding region voxels gets one
 *    seed, at its region voxel nearest to the block centre (so a plate or rod one voxel thick is always
 *    seeded), and every 26-connected component of the region gets at least one seed (at its voxel
 *    nearest to its centroid).
 * -# \b Thinning. The seeds are thinned greedily, in seed order: a seed farther than NeighbourhoodRadius
 *    from every sensor so far becomes a sensor. Then, in iterations, every seed belongs to its nearest
 *    sensor within NeighbourhoodRadius, and every sensor moves to the centroid of its seeds (a centroidal
 *    Voronoi iteration restricted to the fixed-size neighbourhood). A centroid whose nearest voxel is not in
 *    the region (in a thin curved wall) moves to the centre of the nearest region voxel. Seeds left farther
 *    than the radius from every sensor get new sensors (greedily, as above), and sensors closer than
 *    MergeDistance merge (in index order, to their mean). The iterations stop when every seed is covered,
 *    the root mean square of the sensors' moves is at most Tolerance and none merged, or after
 *    MaximumNumberOfIterations. The result: every region point is within about one radius of a sensor, and the sensors
 * are evenly spaced about one radius apart (nearest-neighbour distances within about +-10% of their median), so the
 * density is set by the radius. \note The literal iteration of the paper (every sensor moves to the centroid of the \em
 * sensors within the radius, coincident ones merged) is a blurring mean shift: on a solid region it contracts the whole
 * set from the boundary inwards until a few sensors are left. Averaging over the fixed seeds of each sensor's own
 * neighbourhood instead keeps the region covered.
 * -# \b Sensors: every sensor becomes a mass (intensity sensor, group 0). Its target intensity is either
 *    the given TargetIntensity (UseGivenTargetIntensity on: the paper's "white wall, black interior") or
 *    sampled from the intensity image: the median of the region voxels of the 3x3x3 neighbourhood of the
 *    sensor's voxel (all voxels of the neighbourhood if none of them is in the region). The tolerance is
 *    IntensityTolerance, or when that is 0 a robust spread of the region's intensities in the intensity
 *    image (1.4826 x the median absolute deviation, of every region voxel or, in regions of 2^16 or more
 *    voxels, of every k-th one in memory order, 2^15 to 2^16 of them; the standard deviation if that is 0; at least
 *    1e-3 x max(1, |median|)). Without an intensity image and without a given target, the target is 0 and
 *    the tolerance 1 (or IntensityTolerance when set): such a model needs its targets set later.
 *    The masses are sorted lexicographically by position.
 *
 * The result is the same whatever the number of threads: the centroids are summed in seed order and the
 * merging is sequential. The cell grid of all neighbour searches is SMSMPointLocator.
 *
 * The number of seeds is limited by MaximumNumberOfSeeds (default 4,000,000, about 100 MB of working
 * memory per million seeds at the first iterations): a seed spacing that would make more seeds is refused
 * up front with an exception naming the seed spacing to use, instead of running out of memory.
 *
 * The output group is named GroupName (default "volumetric-<label>"), has kind Volumetric, sourceLabel =
 * RegionLabel, and its parameters map records every parameter used (the automatic values resolved) and
 * the number of seeds and iterations.
 *
 * Exceptions: an empty image, a region label not present in the image (the message lists the labels
 * present), a radius that is not positive and finite, an intensity image on another grid, too many
 * seeds.
 *
 * Honours AbortGenerateData: checked after every 10% of the region scan, at every iteration and around the
 * intensity sampling; the filter then throws itk::ProcessAborted and releases its output.
 *
 * \par References
 * Dornheim J., Seim H., Preim B., Hertel I., Strauss G.: "Automatic Generation of Dynamic 3D Models for
 * Medical Segmentation Tasks", Proc. SPIE Medical Imaging 2006, section 5.2.
 *
 * \sa DelaunaySpringFilter, StableMassSpringModel, SMSMPointLocator
 * \ingroup StableMassSpringModels
 */
template <typename TLabelImage, typename TIntensityImage = Image<float, 3>>
class ITK_TEMPLATE_EXPORT SensorCentroidThinningFilter : public ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(SensorCentroidThinningFilter);

  using Self = SensorCentroidThinningFilter;
  using Superclass = ProcessObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(SensorCentroidThinningFilter, ProcessObject);

  using LabelImageType = TLabelImage;
  using LabelPixelType = typename LabelImageType::PixelType;
  using IntensityImageType = TIntensityImage;
  using IntensityPixelType = typename IntensityImageType::PixelType;
  using ModelType = StableMassSpringModel;
  using PointType = ModelType::PointType;

  static constexpr unsigned int ImageDimension = LabelImageType::ImageDimension;
  static_assert(ImageDimension == 3, "SensorCentroidThinningFilter works on 3D images.");
  static_assert(IntensityImageType::ImageDimension == 3, "The intensity image must be 3D.");

  /** The region label image (primary input, required). */
  itkSetInputMacro(RegionImage, LabelImageType);
  itkGetInputMacro(RegionImage, LabelImageType);
  /** Same as SetRegionImage(). */
  void
  SetInput(const LabelImageType * image)
  {
    this->SetRegionImage(image);
  }

  /** The sample intensity image (optional), on the grid of the region image. */
  itkSetInputMacro(IntensityImage, IntensityImageType);
  itkGetInputMacro(IntensityImage, IntensityImageType);

  /** The label of the region to model (default 1). */
  itkSetMacro(RegionLabel, LabelPixelType);
  itkGetConstMacro(RegionLabel, LabelPixelType);

  /** Radius (mm) of the centroid neighbourhood: the abstraction level; it alone decides the final sensor
   * density (default 8). Must be positive and finite. */
  itkSetMacro(NeighbourhoodRadius, double);
  itkGetConstMacro(NeighbourhoodRadius, double);

  /** Spacing (mm) of the seeds; 0 (default) = automatic: NeighbourhoodRadius / 4, but at least the
   * smallest voxel spacing. */
  itkSetClampMacro(SeedSpacing, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(SeedSpacing, double);

  /** Sensors closer than this (mm) merge; 0 (default) = automatic: NeighbourhoodRadius / 10. */
  itkSetClampMacro(MergeDistance, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(MergeDistance, double);

  /** Convergence: the iterations stop when the root mean square of the sensors' moves in an iteration is at
   * most this (mm); 0 (default) = automatic: NeighbourhoodRadius / 100. */
  itkSetClampMacro(Tolerance, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(Tolerance, double);

  /** Iteration cap (default 100, at least 1). */
  itkSetClampMacro(MaximumNumberOfIterations, unsigned int, 1, NumericTraits<unsigned int>::max());
  itkGetConstMacro(MaximumNumberOfIterations, unsigned int);

  /** Refuse seedings with more seeds than this (default 4,000,000, at least 1). */
  itkSetClampMacro(MaximumNumberOfSeeds, SizeValueType, 1, NumericTraits<SizeValueType>::max());
  itkGetConstMacro(MaximumNumberOfSeeds, SizeValueType);

  /** The target intensity given to every sensor when UseGivenTargetIntensity is on (default 0). */
  itkSetMacro(TargetIntensity, double);
  itkGetConstMacro(TargetIntensity, double);

  /** Use TargetIntensity for every sensor instead of sampling the intensity image (default off). */
  itkSetMacro(UseGivenTargetIntensity, bool);
  itkGetConstMacro(UseGivenTargetIntensity, bool);
  itkBooleanMacro(UseGivenTargetIntensity);

  /** Tolerance of the intensity sensors; 0 (default) = automatic (see the class description). */
  itkSetClampMacro(IntensityTolerance, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(IntensityTolerance, double);

  /** Optional: an index region of the region image known to hold every voxel of RegionLabel (for example
   * RegionMarkingFilter::GetLabelledRegion()); voxels outside it are not read and count as outside the
   * region, so a smaller region than that changes the result. Empty (default): the whole buffered region. */
  itkSetMacro(SearchRegion, typename LabelImageType::RegionType);
  itkGetConstReferenceMacro(SearchRegion, typename LabelImageType::RegionType);

  /** Name of the output group; empty (default) = "volumetric-<label>". */
  itkSetStringMacro(GroupName);
  itkGetStringMacro(GroupName);

  /** The output: the volumetric submodel (masses only). */
  ModelType *
  GetOutput();
  const ModelType *
  GetOutput() const;

  /** \name Results of the last update */
  ///@{
  itkGetConstMacro(NumberOfSeeds, SizeValueType);
  /** Sensors after the first greedy thinning of the seeds. */
  itkGetConstMacro(NumberOfInitialSensors, SizeValueType);
  itkGetConstMacro(NumberOfIterations, unsigned int);
  itkGetConstMacro(Converged, bool);
  /** The seed spacing, merge distance, convergence tolerance and intensity tolerance actually used. */
  itkGetConstMacro(EffectiveSeedSpacing, double);
  itkGetConstMacro(EffectiveMergeDistance, double);
  itkGetConstMacro(EffectiveTolerance, double);
  itkGetConstMacro(EffectiveIntensityTolerance, double);

  ///@}

  using DataObjectPointerArraySizeType = ProcessObject::DataObjectPointerArraySizeType;
  using Superclass::MakeOutput;
  DataObject::Pointer
  MakeOutput(DataObjectPointerArraySizeType idx) override;

protected:
  SensorCentroidThinningFilter();
  ~SensorCentroidThinningFilter() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  void
  GenerateData() override;

private:
  /** Checks the inputs and parameters; throws with a clear message. */
  void
  VerifyInputsAndParameters() const;

  /** The region voxels (of the search region) as runs per row. */
  SMSMSensorThinning::RegionRuns
  ExtractRuns();

  /** Throws for a region label not in the image, listing the labels present. */
  void
  ThrowLabelNotPresent() const;

  /** True when the voxel nearest to p is in the region. */
  bool
  IsInRegion(const PointType & p) const;

  /** The centre of the region voxel nearest to p, searched in growing shells of voxels; returns false when
   * there is no region voxel within maximumDistance (mm). */
  bool
  NearestRegionVoxel(const PointType & p, double maximumDistance, PointType & result) const;

  /** p when in the region, else the nearest region voxel within two radii (see SMSMSensorThinning::ToRegion). */
  bool
  ToRegion(const PointType & p, PointType & result) const;

  /** IntensityTolerance, or the robust spread of a sample of the region's intensities (see the class
   * description). */
  double
  ComputeIntensityTolerance(const SMSMSensorThinning::RegionRuns & runs) const;

  /** The intensity sensors at the positions, with their target intensities and the tolerance. */
  std::vector<ModelType::Mass>
  MakeSensors(const std::vector<PointType> & positions, double tolerance) const;

  /** The output model: one volumetric group recording the parameters used, and the sensors. */
  void
  WriteOutput(const std::vector<ModelType::Mass> & masses);

  LabelPixelType m_RegionLabel{ 1 };
  double         m_NeighbourhoodRadius{ 8.0 };
  double         m_SeedSpacing{ 0.0 };
  double         m_MergeDistance{ 0.0 };
  double         m_Tolerance{ 0.0 };
  unsigned int   m_MaximumNumberOfIterations{ 100 };
  SizeValueType  m_MaximumNumberOfSeeds{ 4000000 };
  double         m_TargetIntensity{ 0.0 };
  bool           m_UseGivenTargetIntensity{ false };
  double         m_IntensityTolerance{ 0.0 };
  std::string    m_GroupName;

  typename LabelImageType::RegionType m_SearchRegion;

  SizeValueType m_NumberOfSeeds{ 0 };
  SizeValueType m_NumberOfInitialSensors{ 0 };
  unsigned int  m_NumberOfIterations{ 0 };
  bool          m_Converged{ false };
  double        m_EffectiveSeedSpacing{ 0.0 };
  double        m_EffectiveMergeDistance{ 0.0 };
  double        m_EffectiveTolerance{ 0.0 };
  double        m_EffectiveIntensityTolerance{ 0.0 };
};

} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkSensorCentroidThinningFilter.hxx"
#endif

#endif
