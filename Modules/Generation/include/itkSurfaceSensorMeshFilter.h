/*=========================================================================
 *
 *  StableMassSpringModels: automatic generation of Stable Mass-Spring Models
 *  from one sample segmentation, and model-based segmentation with them.
 *
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSurfaceSensorMeshFilter_h
#define itkSurfaceSensorMeshFilter_h

#include "itkImage.h"
#include "itkProcessObject.h"
#include "itkStableMassSpringModel.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace itk
{

/** \class SurfaceSensorMeshFilter
 * \brief Builds the surface submodel of one region: a closed triangle mesh of contour sensors on the region's
 * boundary, with edge springs, outward normals and faces.
 *
 * The input is a region label image (for example the output of RegionMarkingFilter); the voxels whose label
 * equals RegionLabel form the region. The filter
 * -# meshes the region boundary with marching cubes (VTK's discrete flying edges) on a one-voxel padded
 *    mask, so a region touching the image border still gets a closed surface. When the target edge length is
 *    much longer than a voxel (at least 5 voxels), a downsampled mask (integer factor
 *    floor(L / (2.5 spacing)) per axis; a block is foreground when at least half of it is) is meshed instead, provided
 * its digital topology (6-connected components, (6,26) Euler characteristic) equals the full-resolution mask's;
 * otherwise a finer factor is used;
 * -# removes the voxel staircase with windowed-sinc smoothing (SmoothingIterations, 0: off);
 * -# maps the surface to physical space (origin, spacing and direction cosines; the orientation is fixed for
 *    direction matrices with a negative determinant);
 * -# simplifies it to the abstraction level with quadric-error-metric edge collapse (Garland-Heckbert plane
 *    quadrics, SMSMSimplifyQuadric; collapses keep the topology and never flip a face normal): the target is
 *    TargetNumberOfFaces, or, when it is 0, the face count of triangles with edges of TargetEdgeLength mm
 *    (1.15 area / (sqrt(3)/4 L^2), which gives a mean edge length of about 0.9 L);
 * -# splits triangles (conforming longest-edge bisection) until no edge is longer than MaximumEdgeLength
 *    (0: 1.5 times the target edge length; 2 times the effective target edge length for a face-count target, and
 *    then the simplification is tightened once or twice so the final face count stays near the target), so large
 *    flat areas get sensors too;
 * -# checks the result: closed, 2-manifold, consistently oriented with outward normals, no degenerate
 *    triangles, no self-intersections, and the same components and Euler characteristics (genus) as the
 *    dense surface. A simplification that intersects itself (a wall thinner than the edges, a sharp rim) is
 *    repeated with an error bound of a quarter voxel (no collapse moves the surface further than that from the
 *    planes it merges), and where it still intersects itself the dense surface is kept around the crossings
 *    (up to three times). A failing simplification is retried with fewer collapses (up to
 *    none), then without smoothing; if nothing passes, an exception is thrown.
 *
 * The output is a StableMassSpringModel with one sensor group of kind Surface (named GroupName, default
 * "surface-<label>"; sourceLabel = RegionLabel): every mesh vertex is a mass with a contour sensor (Polarity,
 * outward unit area-weighted vertex normal), every mesh edge a spring of the given Stiffness, every triangle a
 * face (counter-clockwise seen from outside). The group's parameters record the settings and the face counts
 * of the dense, simplified and final surfaces. The model is anchored (rest shape = generated shape).
 *
 * Polarity 0 (the default) derives it from the optional sample intensity image: +1 when the mean intensity in a
 * two-voxel band inside the region boundary is at least the mean in a two-voxel shell just outside it, -1 when
 * it is lower; +1 without an intensity image. On regions of more than 63 slices the band and the shell are
 * taken from an even sample of at least 32 slices (their first voxel layers; the second layers grow from them).
 * The intensity image may lie on another grid; it is sampled at the physical positions of the label voxels
 * (nearest voxel).
 *
 * The result is deterministic: the same input and parameters give the same model, whatever the thread count.
 *
 * Honours AbortGenerateData: checked at each progress step, every 10% of the region scan and every 1024 edge
 * collapses of the simplification; the filter then throws itk::ProcessAborted and releases its output.
 *
 * \par References
 * Dornheim J., Seim H., Preim B., Hertel I., Strauss G.: "Automatic Generation of Dynamic 3D Models for
 * Medical Segmentation Tasks", Proc. SPIE Medical Imaging 2006, section 5.3 (surface submodel creation).
 * Garland M., Heckbert P.S.: "Surface Simplification Using Quadric Error Metrics", SIGGRAPH 1997.
 * Lorensen W.E., Cline H.E.: "Marching Cubes", SIGGRAPH 1987. Taubin G., Zhang T., Golub G.: "Optimal Surface
 * Smoothing as Filter Design", ECCV 1996.
 *
 * \ingroup StableMassSpringModels
 */
template <typename TLabelImage, typename TIntensityImage = Image<float, 3>>
class ITK_TEMPLATE_EXPORT SurfaceSensorMeshFilter : public ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(SurfaceSensorMeshFilter);

  using Self = SurfaceSensorMeshFilter;
  using Superclass = ProcessObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(SurfaceSensorMeshFilter, ProcessObject);

  using LabelImageType = TLabelImage;
  using LabelType = typename LabelImageType::PixelType;
  using IntensityImageType = TIntensityImage;
  using ModelType = StableMassSpringModel;
  using ModelPointer = typename ModelType::Pointer;
  using DataObjectPointerArraySizeType = ProcessObject::DataObjectPointerArraySizeType;

  static constexpr unsigned int ImageDimension = LabelImageType::ImageDimension;
  static_assert(ImageDimension == 3, "SurfaceSensorMeshFilter needs a 3D label image.");
  static_assert(IntensityImageType::ImageDimension == 3, "SurfaceSensorMeshFilter needs a 3D intensity image.");

  /** The region label image (primary input). */
  itkSetInputMacro(LabelImage, LabelImageType);
  itkGetInputMacro(LabelImage, LabelImageType);
  /** Alias of SetLabelImage. */
  void
  SetInput(const LabelImageType * image)
  {
    this->SetLabelImage(image);
  }

  /** The optional sample intensity image, used to derive the polarity when Polarity is 0. */
  itkSetInputMacro(IntensityImage, IntensityImageType);
  itkGetInputMacro(IntensityImage, IntensityImageType);

  /** The label of the region whose boundary is meshed (default 1). */
  itkSetMacro(RegionLabel, LabelType);
  itkGetConstMacro(RegionLabel, LabelType);

  /** Target number of faces of the simplified surface; 0 (default) derives it from TargetEdgeLength. */
  itkSetMacro(TargetNumberOfFaces, SizeValueType);
  itkGetConstMacro(TargetNumberOfFaces, SizeValueType);

  /** Target edge length in mm (default 8), used when TargetNumberOfFaces is 0. */
  itkSetMacro(TargetEdgeLength, double);
  itkGetConstMacro(TargetEdgeLength, double);

  /** Triangles are split until no edge is longer than this (mm); 0 (default): 1.5 times the target edge
   * length (the effective one when a face count is the target). */
  itkSetMacro(MaximumEdgeLength, double);
  itkGetConstMacro(MaximumEdgeLength, double);

  /** Windowed-sinc smoothing iterations of the dense surface (default 15; 0: off). */
  itkSetMacro(SmoothingIterations, unsigned int);
  itkGetConstMacro(SmoothingIterations, unsigned int);

  /** Contour sensor polarity: +1 object brighter than outside, -1 darker, 0 (default) derive it from the
   * intensity image (+1 without one). */
  itkSetClampMacro(Polarity, int, -1, 1);
  itkGetConstMacro(Polarity, int);

  /** Stiffness of the edge springs (default 1). */
  itkSetMacro(Stiffness, double);
  itkGetConstMacro(Stiffness, double);

  /** Allow meshing a downsampled mask for coarse targets (default on). */
  itkSetMacro(AllowDownsampling, bool);
  itkGetConstMacro(AllowDownsampling, bool);
  itkBooleanMacro(AllowDownsampling);

  /** Optional: an index region of the label image known to hold every voxel of RegionLabel (for example
   * RegionMarkingFilter::GetLabelledRegion()); the search for the region's bounding box reads only it, and
   * voxels outside count as outside the region. Empty (default): the whole buffered region. */
  itkSetMacro(SearchRegion, typename LabelImageType::RegionType);
  itkGetConstReferenceMacro(SearchRegion, typename LabelImageType::RegionType);

  /** Name of the sensor group; empty (default): "surface-<label>". */
  itkSetStringMacro(GroupName);
  itkGetStringMacro(GroupName);

  /** The polarity used in the last update (after derivation from the image). */
  itkGetConstMacro(ComputedPolarity, int);

  /** Wall-clock seconds of the steps of the last update (label scan and mask, the meshing steps, polarity), as
   * text (kept out of the model so the model stays deterministic). */
  const std::string &
  GetTimings() const
  {
    return m_Timings;
  }

  /** The surface submodel. */
  ModelType *
  GetOutput();
  const ModelType *
  GetOutput() const;

  using Superclass::MakeOutput;
  DataObjectPointer
  MakeOutput(DataObjectPointerArraySizeType idx) override;

protected:
  SurfaceSensorMeshFilter();
  ~SurfaceSensorMeshFilter() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  void
  GenerateInputRequestedRegion() override;

  void
  GenerateData() override;

  /** Mean intensity inside vs. outside the region boundary: +1, -1, or 0 when the image does not tell. `mask`
   * is the 0/1 region on a box of the label image's buffered region (start and size, in voxels from the
   * buffered region's start) that holds the region grown by two voxels (or reaches the border). */
  int
  DerivePolarity(const std::vector<std::uint8_t> &  mask,
                 const std::array<std::size_t, 3> & boxStart,
                 const std::array<std::size_t, 3> & boxSize,
                 std::string &                      source) const;

private:
  LabelType     m_RegionLabel{ 1 };
  SizeValueType m_TargetNumberOfFaces{ 0 };
  double        m_TargetEdgeLength{ 8.0 };
  double        m_MaximumEdgeLength{ 0.0 };
  unsigned int  m_SmoothingIterations{ 15 };
  int           m_Polarity{ 0 };
  double        m_Stiffness{ 1.0 };
  bool          m_AllowDownsampling{ true };
  std::string   m_GroupName;

  typename LabelImageType::RegionType m_SearchRegion;

  int         m_ComputedPolarity{ 1 };
  std::string m_Timings;
};

} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkSurfaceSensorMeshFilter.hxx"
#endif

#endif // itkSurfaceSensorMeshFilter_h
