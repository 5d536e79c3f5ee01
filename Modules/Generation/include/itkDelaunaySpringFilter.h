/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkDelaunaySpringFilter_h
#define itkDelaunaySpringFilter_h

#include "itkImage.h"
#include "itkProcessObject.h"
#include "itkStableMassSpringModel.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace itk
{

/** \class DelaunaySpringFilter
 * \brief Links the sensors of a volumetric submodel with springs: the edges of their 3D Delaunay
 * triangulation, pruned to local connections (section 5.2 of the paper).
 *
 * The input is a submodel with one volumetric sensor group and masses only (the output of
 * SensorCentroidThinningFilter). The output is the same model with springs, its rest shape anchored
 * (StableMassSpringModel::Anchor()) and valid (StableMassSpringModel::Validate()).
 *
 * -# The candidate springs are the finite edges of the Delaunay triangulation of the mass positions
 *    (SMSMDelaunayEdges(), CGAL inside the library). The triangulation handles every dimension: one mass
 *    gives no spring, two masses one, collinear masses (a rod) a chain, coplanar masses (a plate) a 2D
 *    triangulation.
 * -# \b Pruning. An edge is pruned when it is longer than PruneFactor x the mean of the local spacings of
 *    its two masses (the local spacing of a mass is the distance to its nearest neighbour, which is always
 *    a Delaunay neighbour), or longer than MaximumSpringLength (when positive). With a region image, an
 *    edge is also pruned when its segment leaves the region: it is sampled every half of the smallest
 *    voxel spacing and every sample's nearest voxel must carry the region label (samples outside the image
 *    count as outside). So the two arms of a horseshoe, or the two plates of a shield, are not joined.
 * -# \b Connectivity. If pruning split the group, the shortest pruned edges that reconnect it are
 *    restored (Kruskal): first the edges that stay inside the region, then any, so separate blobs still
 *    end up joined into one model.
 * -# \b Minimum degree. A mass with fewer than MinimumDegree springs gets its shortest remaining
 *    Delaunay edges that stay inside the region and are not longer than MaximumSpringLength (when
 *    positive), until it has MinimumDegree springs or no such edge is left. Edges leaving the region are
 *    never added for the degree: a mass at the tip of a thin rod keeps a low degree rather than a spring
 *    across the background.
 *
 * The region label is RegionLabel when set, otherwise the sourceLabel of the input group. Every spring
 * gets the stiffness Stiffness. The parameters used and the counts of each step are recorded in the
 * group's parameters map (keys PruneFactor, MaximumSpringLength, MinimumDegree, Stiffness,
 * SpringRegionLabel, DelaunayEdges, PrunedLong, PrunedOutside, RestoredForConnectivity, AddedForDegree,
 * Springs). The result depends only on the input, never on the number of threads.
 *
 * Exceptions: no input, an input with more than one group, with springs or faces, with no masses, two
 * masses at the same position (merge them first), a region image in which no mass lies in the region.
 *
 * Honours AbortGenerateData: checked at each progress step and inside the threaded in-region test of the
 * edges; the filter then throws itk::ProcessAborted and releases its output.
 *
 * \par References
 * Dornheim J., Seim H., Preim B., Hertel I., Strauss G.: "Automatic Generation of Dynamic 3D Models for
 * Medical Segmentation Tasks", Proc. SPIE Medical Imaging 2006, section 5.2.
 *
 * \sa SensorCentroidThinningFilter, SMSMDelaunayEdges, StableMassSpringModel
 * \ingroup StableMassSpringModels
 */
template <typename TLabelImage = Image<unsigned char, 3>>
class ITK_TEMPLATE_EXPORT DelaunaySpringFilter : public ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(DelaunaySpringFilter);

  using Self = DelaunaySpringFilter;
  using Superclass = ProcessObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(DelaunaySpringFilter, ProcessObject);

  using LabelImageType = TLabelImage;
  using LabelPixelType = typename LabelImageType::PixelType;
  using ModelType = StableMassSpringModel;
  using PointType = ModelType::PointType;
  using EdgeType = std::pair<std::uint32_t, std::uint32_t>;

  static_assert(LabelImageType::ImageDimension == 3, "DelaunaySpringFilter works with 3D region images.");

  /** The submodel to link (primary input, required): one volumetric group, masses only. */
  itkSetInputMacro(Model, ModelType);
  itkGetInputMacro(Model, ModelType);
  /** Same as SetModel(). */
  void
  SetInput(const ModelType * model)
  {
    this->SetModel(model);
  }
  const ModelType *
  GetInput() const
  {
    return this->GetModel();
  }

  /** Optional region image: edges whose segment leaves the region are pruned. */
  itkSetInputMacro(RegionImage, LabelImageType);
  itkGetInputMacro(RegionImage, LabelImageType);

  /** The region's label in the region image; when never set, the sourceLabel of the input group. */
  void
  SetRegionLabel(LabelPixelType label)
  {
    if (!m_RegionLabelSet || label != m_RegionLabel)
    {
      m_RegionLabel = label;
      m_RegionLabelSet = true;
      this->Modified();
    }
  }
  itkGetConstMacro(RegionLabel, LabelPixelType);
  itkGetConstMacro(RegionLabelSet, bool);

  /** Relative pruning: an edge longer than PruneFactor x the mean local spacing of its masses is pruned
   * (default 1.8, at least 1). */
  itkSetClampMacro(PruneFactor, double, 1.0, NumericTraits<double>::max());
  itkGetConstMacro(PruneFactor, double);

  /** Absolute pruning (mm); 0 (default) = none. */
  itkSetClampMacro(MaximumSpringLength, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(MaximumSpringLength, double);

  /** Masses with fewer springs get their shortest remaining in-region Delaunay edges (default 3). */
  itkSetClampMacro(MinimumDegree, unsigned int, 0, 64);
  itkGetConstMacro(MinimumDegree, unsigned int);

  /** Stiffness of every spring (default 1, not negative). */
  itkSetClampMacro(Stiffness, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(Stiffness, double);

  /** The output: the input model with springs, anchored. */
  ModelType *
  GetOutput();
  const ModelType *
  GetOutput() const;

  /** \name Counts of the last update */
  ///@{
  itkGetConstMacro(NumberOfDelaunayEdges, SizeValueType);
  itkGetConstMacro(NumberOfLongEdgesPruned, SizeValueType);
  itkGetConstMacro(NumberOfOutsideEdgesPruned, SizeValueType);
  itkGetConstMacro(NumberOfEdgesRestored, SizeValueType);
  itkGetConstMacro(NumberOfEdgesAddedForDegree, SizeValueType);
  ///@}

  using DataObjectPointerArraySizeType = ProcessObject::DataObjectPointerArraySizeType;
  using Superclass::MakeOutput;
  DataObject::Pointer
  MakeOutput(DataObjectPointerArraySizeType idx) override;

protected:
  DelaunaySpringFilter();
  ~DelaunaySpringFilter() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  void
  GenerateData() override;

private:
  /** The Delaunay edges and what the steps learn of them: length, leaving the region, kept as a spring. */
  struct Edges
  {
    std::vector<EdgeType> edges;
    std::vector<double>   length;
    std::vector<char>     outside;
    std::vector<char>     kept;
  };

  /** The steps of GenerateData, in order. */
  std::vector<PointType>
  CheckedPositions(const ModelType * input) const;
  double
  RegionStep(const LabelImageType * regionImage, LabelPixelType label, const std::vector<PointType> & points) const;
  void
  MarkOutsideEdges(const LabelImageType *         regionImage,
                   LabelPixelType                 label,
                   double                         step,
                   const std::vector<PointType> & points,
                   Edges &                        edges);
  void
  PruneEdges(const std::vector<PointType> & points, Edges & edges);
  void
  RestoreConnectivity(std::size_t numberOfMasses, Edges & edges);
  void
  AddEdgesForDegree(std::size_t numberOfMasses, Edges & edges);
  void
  FillOutput(const ModelType * input, const Edges & edges, const LabelImageType * regionImage, LabelPixelType label);

  /** True when the segment a-b stays in the region (see the class description). */
  bool
  SegmentInRegion(const LabelImageType * image,
                  LabelPixelType         label,
                  double                 step,
                  const PointType &      a,
                  const PointType &      b) const;

  LabelPixelType m_RegionLabel{ 1 };
  bool           m_RegionLabelSet{ false };
  double         m_PruneFactor{ 1.8 };
  double         m_MaximumSpringLength{ 0.0 };
  unsigned int   m_MinimumDegree{ 3 };
  double         m_Stiffness{ 1.0 };

  SizeValueType m_NumberOfDelaunayEdges{ 0 };
  SizeValueType m_NumberOfLongEdgesPruned{ 0 };
  SizeValueType m_NumberOfOutsideEdgesPruned{ 0 };
  SizeValueType m_NumberOfEdgesRestored{ 0 };
  SizeValueType m_NumberOfEdgesAddedForDegree{ 0 };
};

} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkDelaunaySpringFilter.hxx"
#endif

#endif
