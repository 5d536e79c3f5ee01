/*=========================================================================
 *
 *  StableMassSpringModels: automatic generation of Stable Mass-Spring Models
 *  from one sample segmentation, and model-based segmentation with them.
 *
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkStableMassSpringModel_h
#define itkStableMassSpringModel_h

#include "itkDataObject.h"
#include "itkMatrix.h"
#include "itkObjectFactory.h"
#include "itkPoint.h"
#include "itkVector.h"

#include <array>
#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace itk
{

/** \class StableMassSpringModelEnums
 * \brief Enumerations of the Stable Mass-Spring Model: sensor kinds, group kinds, torsion frames.
 * \ingroup StableMassSpringModels
 */
class StableMassSpringModelEnums
{
public:
  /** What a mass's sensor reacts to. */
  enum class SensorKind : std::uint8_t
  {
    /** Attracted by voxels whose intensity is near a target value. */
    Intensity = 0,
    /** Attracted by edges whose gradient agrees with the local surface normal (active contour sensor). */
    Contour = 1
  };

  /** How the masses of a sensor group are arranged. */
  enum class GroupKind : std::uint8_t
  {
    /** Masses fill a region (intensity sensors). */
    Volumetric = 0,
    /** Masses form a closed surface with faces (contour sensors). */
    Surface = 1
  };

  /** Reference system in which the rest directions of the springs are kept (torsion forces). */
  enum class TorsionFrame : std::uint8_t
  {
    /** Rest directions are fixed in the world: the model resists being rotated. */
    World = 0,
    /** Rest directions follow the best rotation of the whole model (rotation invariant). */
    Model = 1,
    /** Rest directions follow the best rotation of each mass's neighbourhood (locally rotation invariant). */
    Mass = 2
  };
};

extern std::ostream &
operator<<(std::ostream & out, StableMassSpringModelEnums::SensorKind value);
extern std::ostream &
operator<<(std::ostream & out, StableMassSpringModelEnums::GroupKind value);
extern std::ostream &
operator<<(std::ostream & out, StableMassSpringModelEnums::TorsionFrame value);

/** Parses "world", "model" or "mass" (any case); throws an itk::ExceptionObject for anything else. */
StableMassSpringModelEnums::TorsionFrame
TorsionFrameFromString(const std::string & name);
/** "world", "model" or "mass". */
std::string
ToString(StableMassSpringModelEnums::TorsionFrame frame);

/** \class StableMassSpringModel
 * \brief A Stable Mass-Spring Model (SMSM): masses carrying sensors, springs with rest lengths and rest
 * directions, and faces that outline the modelled structure.
 *
 * Everything is in physical coordinates (millimetres, world space), so a model built on one image grid
 * can segment an image on another grid.
 *
 * - A \em mass has a position, a mass value, a fixed flag, and a sensor. The sensor belongs to a sensor
 *   group and is either an intensity sensor (target intensity and tolerance) or a contour sensor
 *   (polarity and surface normal).
 * - A \em spring joins two masses; it has a rest length, a rest direction (unit vector from the first to
 *   the second mass in the rest shape, used by the torsion forces) and a stiffness. The groups it joins
 *   are those of its two masses (GetSpringGroups()).
 * - A \em face is a triangle over three masses of one surface group; the faces of a surface group form a
 *   closed surface whose voxelisation is the segmentation.
 * - A \em sensor group (also called submodel) has a name, a kind (volumetric or surface), the label of
 *   the region it was generated from, and the parameters used to generate it.
 *
 * A submodel is a model with one sensor group, so the generation filters all exchange this one type.
 *
 * \par References
 * Dornheim J., Seim H., Preim B., Hertel I., Strauss G.: "Automatic Generation of Dynamic 3D Models for
 * Medical Segmentation Tasks", Proc. SPIE Medical Imaging 2006. Dornheim L., Toennies K.D., Dornheim J.:
 * "Stable Dynamic 3D Shape Models", ICIP 2005.
 *
 * \ingroup StableMassSpringModels
 */
class StableMassSpringModel : public DataObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(StableMassSpringModel);

  using Self = StableMassSpringModel;
  using Superclass = DataObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(StableMassSpringModel, DataObject);

  static constexpr unsigned int Dimension = 3;

  using PointType = Point<double, Dimension>;
  using VectorType = Vector<double, Dimension>;
  using MassIndexType = std::uint32_t;
  using GroupIndexType = std::uint32_t;
  using SensorKind = StableMassSpringModelEnums::SensorKind;
  using GroupKind = StableMassSpringModelEnums::GroupKind;
  using TorsionFrame = StableMassSpringModelEnums::TorsionFrame;
  using ParameterMap = std::map<std::string, std::string>;

  /** A mass and its sensor. */
  struct Mass
  {
    /** Position in physical coordinates (mm). */
    PointType position{ 0.0 };
    /** Mass value (unit masses by default). */
    double mass{ 1.0 };
    /** A fixed mass never moves during adaptation. */
    bool fixed{ false };
    /** Index of the sensor group the mass (and its sensor) belongs to. */
    GroupIndexType group{ 0 };
    /** Sensor kind: intensity (volumetric groups) or contour (surface groups). */
    SensorKind sensorKind{ SensorKind::Intensity };
    /** Intensity sensor: the intensity the sensor is attracted to. */
    double targetIntensity{ 0.0 };
    /** Intensity sensor: the tolerance (standard deviation) of the attraction, > 0. */
    double intensityTolerance{ 1.0 };
    /** Contour sensor: +1 if the object is brighter than its outside, -1 if darker. */
    int polarity{ 1 };
    /** Contour sensor: the outward surface normal at the mass (unit length; zero for intensity sensors). */
    VectorType normal{ 0.0 };
    /** Contour sensor: its boundary profile, learned from the sample image (see ProfileSettings); empty when the
     * sensor has none (it then looks for edges of its polarity). Per level, ProfileSettings::Width() values: the
     * intensity derivative along the rest normal, normalised to a sum of absolute values of 1, then the edge
     * strength (that sum, intensity units). */
    std::vector<float> profile;
  };
  /** How the contour sensors' boundary profiles were sampled (the same for every sensor of the model).
   * Level l samples the sample image smoothed with a Gaussian of sigma 2^l sigma (mm), at steps of 2^l step (mm)
   * along the rest normal: the intensity derivative at offsets k 2^l step, k = -halfLength..halfLength. */
  struct ProfileSettings
  {
    /** Sample step of level 0 (mm); 0: the model has no profiles. */
    double step{ 0.0 };
    /** Gaussian sigma of level 0 (mm). */
    double       sigma{ 0.0 };
    unsigned int halfLength{ 0 };
    unsigned int levels{ 0 };
    /** A robust scale of the sample image's intensities near the object (its interquartile range), so that edge
     * strengths compare across images of another gain. */
    double intensityScale{ 0.0 };
    /** Values per level: 2 halfLength + 1 derivatives and the edge strength. */
    unsigned int
    Width() const
    {
      return 2 * halfLength + 2;
    }
    bool
    IsEnabled() const
    {
      return step > 0.0 && levels > 0;
    }
  };

  /** A compact copy of the sample image around the object, for automatic placement in a new image
   * (SMSMAutomaticPlacement): a box around the object with a margin, on a coarse isotropic grid, with its
   * geometry in the model's frame (the sample's world coordinates), and the sample's object mask (object and
   * inner region) on the same grid. Empty when the model has none. */
  struct PlacementImage
  {
    /** Voxels along each index axis. */
    std::array<std::uint32_t, 3> size{ { 0, 0, 0 } };
    /** World position of voxel (0, 0, 0) (mm). */
    PointType origin{ 0.0 };
    /** Voxel spacing (mm, > 0). */
    VectorType spacing{ 1.0 };
    /** Direction cosines (columns are the index axes in world coordinates; orthonormal). */
    Matrix<double, 3, 3> direction{ Matrix<double, 3, 3>::GetIdentity() };
    /** Intensities, x fastest (size[0] size[1] size[2] values). */
    std::vector<float> intensities;
    /** 1 inside the sample's object (object and inner region), 0 outside; same layout. */
    std::vector<std::uint8_t> mask;
    /** True when no sample image was given: the intensities are then the sample mask, smoothed. */
    bool fromMask{ false };

    bool
    IsEmpty() const
    {
      return intensities.empty();
    }
    std::size_t
    GetNumberOfVoxels() const
    {
      return std::size_t{ size[0] } * size[1] * size[2];
    }
    /** The model file's 16-bit intensity levels: value = offset + scale x level, level 0 the smallest intensity
     * and 65535 the largest. */
    std::pair<double, double>
    GetLevelOffsetAndScale() const;
    /** Rounds the intensities to those levels, as the model file stores them, so that a model in memory places
     * itself as the same model read from its file does. */
    void
    QuantiseIntensities();
  };

  /** A spring between two masses. */
  struct Spring
  {
    MassIndexType first{ 0 };
    MassIndexType second{ 0 };
    /** Rest length (mm). */
    double restLength{ 0.0 };
    /** Unit direction from the first to the second mass in the rest shape. */
    VectorType restDirection{ 0.0 };
    /** Stiffness (relative; multiplied by the spring weight of the registration). */
    double stiffness{ 1.0 };
  };

  /** A triangle of a surface group, counter-clockwise seen from outside (normal points outward). */
  struct Face
  {
    MassIndexType a{ 0 };
    MassIndexType b{ 0 };
    MassIndexType c{ 0 };
  };

  /** A sensor group (submodel). */
  struct SensorGroup
  {
    std::string name;
    GroupKind   kind{ GroupKind::Volumetric };
    /** Label of the region (see RegionMarkingFilter) the group was generated from; 0 if none. */
    int sourceLabel{ 0 };
    /** The parameters used to generate the group, as key/value text. */
    ParameterMap parameters;
    /** In a model of several structures: the sample's label value of the structure the group belongs to; 0 in a
     * model of one structure. */
    int structure{ 0 };
  };

  /** In a model of several structures: two surface masses of different structures whose surfaces met in the
   * sample (the first lies within one voxel of the second's structure; the second is the first's nearest surface
   * mass of that structure). */
  struct Contact
  {
    MassIndexType first{ 0 };
    MassIndexType second{ 0 };
  };

  /** Counts of one group. */
  struct GroupStatistics
  {
    std::string name;
    GroupKind   kind{ GroupKind::Volumetric };
    std::size_t sensors{ 0 };
    /** Springs with both masses in this group. */
    std::size_t springs{ 0 };
    /** Springs joining this group to another group. */
    std::size_t links{ 0 };
    std::size_t faces{ 0 };
    /** Mean number of springs (internal and links) per mass of the group. */
    double meanDegree{ 0.0 };
  };

  /** Counts of the whole model. */
  struct Statistics
  {
    std::size_t sensors{ 0 };
    std::size_t springs{ 0 };
    std::size_t faces{ 0 };
    std::size_t groups{ 0 };
    /** Mean degree: springs per mass, counting each spring at both ends (2 springs / masses). */
    double meanDegree{ 0.0 };
    /** Springs joining two different groups. */
    std::size_t                  interGroupSprings{ 0 };
    std::vector<GroupStatistics> perGroup;
  };

  /** Surface checks of the faces: closed (every edge in exactly two faces), manifold and consistently
   * oriented (every edge used once in each direction), and the Euler characteristic. */
  struct SurfaceCheck
  {
    bool        closed{ false };
    bool        manifold{ false };
    bool        consistentlyOriented{ false };
    std::size_t boundaryEdges{ 0 };
    std::size_t nonManifoldEdges{ 0 };
    std::size_t components{ 0 };
    long        eulerCharacteristic{ 0 };
    /** Signed volume enclosed by the faces (mm^3), positive when the normals point outward. */
    double enclosedVolume{ 0.0 };
  };

  /** \name Groups */
  ///@{
  GroupIndexType
  AddGroup(const SensorGroup & group);
  std::size_t
  GetNumberOfGroups() const
  {
    return m_Groups.size();
  }
  const SensorGroup &
  GetGroup(GroupIndexType index) const;
  SensorGroup &
  GetGroup(GroupIndexType index);
  const std::vector<SensorGroup> &
  GetGroups() const
  {
    return m_Groups;
  }
  /** Index of the first group with this name; throws when there is none. */
  GroupIndexType
  FindGroup(const std::string & name) const;
  ///@}

  /** \name Masses */
  ///@{
  MassIndexType
  AddMass(const Mass & mass);
  std::size_t
  GetNumberOfMasses() const
  {
    return m_Masses.size();
  }
  const Mass &
  GetMass(MassIndexType index) const;
  Mass &
  GetMass(MassIndexType index);
  const std::vector<Mass> &
  GetMasses() const
  {
    return m_Masses;
  }
  /** Direct access, for filters that update every mass; call Modified() afterwards. */
  std::vector<Mass> &
  GetMasses()
  {
    return m_Masses;
  }
  /** Indices of the masses of one group, ascending. */
  std::vector<MassIndexType>
  GetGroupMasses(GroupIndexType group) const;
  ///@}

  /** \name Springs */
  ///@{
  /** Adds a spring whose rest length and direction are taken from the current positions. */
  std::size_t
  AddSpring(MassIndexType first, MassIndexType second, double stiffness = 1.0);
  /** Adds a spring as given (rest length and direction untouched). */
  std::size_t
  AddSpring(const Spring & spring);
  std::size_t
  GetNumberOfSprings() const
  {
    return m_Springs.size();
  }
  const Spring &
  GetSpring(std::size_t index) const;
  const std::vector<Spring> &
  GetSprings() const
  {
    return m_Springs;
  }
  std::vector<Spring> &
  GetSprings()
  {
    return m_Springs;
  }
  /** The groups of the spring's two masses. */
  std::pair<GroupIndexType, GroupIndexType>
  GetSpringGroups(std::size_t index) const;
  ///@}

  /** \name Faces */
  ///@{
  std::size_t
  AddFace(MassIndexType a, MassIndexType b, MassIndexType c);
  std::size_t
  GetNumberOfFaces() const
  {
    return m_Faces.size();
  }
  const Face &
  GetFace(std::size_t index) const;
  const std::vector<Face> &
  GetFaces() const
  {
    return m_Faces;
  }
  std::vector<Face> &
  GetFaces()
  {
    return m_Faces;
  }
  ///@}

  /** Reference frame of the torsion forces (default: model). */
  itkSetEnumMacro(TorsionFrame, TorsionFrame);
  itkGetEnumMacro(TorsionFrame, TorsionFrame);

  /** How the contour sensors' profiles were sampled; disabled (the default) when the model has none. */
  void
  SetProfileSettings(const ProfileSettings & settings);
  const ProfileSettings &
  GetProfileSettings() const
  {
    return m_ProfileSettings;
  }
  /** The compact sample copy for automatic placement (see PlacementImage), its intensities rounded to the levels of
   * the model file (PlacementImage::QuantiseIntensities()). SetPlacementImage() throws an
   * itk::ExceptionObject naming the problem for an inconsistent one (sizes 2-1024 whose product matches the
   * buffers, positive finite spacing, finite origin, orthonormal direction, finite intensities, a mask of 0/1
   * with at least one voxel set); an empty one removes it. */
  void
  SetPlacementImage(const PlacementImage & image);
  const PlacementImage &
  GetPlacementImage() const
  {
    return m_PlacementImage;
  }
  bool
  HasPlacementImage() const
  {
    return !m_PlacementImage.IsEmpty();
  }
  void
  RemovePlacementImage();
  /** The wide sample copy for the global stage of automatic placement: the object with a margin of its own size
   * (at least 20 mm) on a coarser grid, so that a small structure is found by the anatomy around it. Validated and
   * quantised as by SetPlacementImage(); optional (models of format version 3 have none, and placement then searches
   * the tight copy). An empty one removes it. */
  void
  SetPlacementContext(const PlacementImage & image);
  const PlacementImage &
  GetPlacementContext() const
  {
    return m_PlacementContext;
  }
  bool
  HasPlacementContext() const
  {
    return !m_PlacementContext.IsEmpty();
  }
  /** A per-mass quality in [0, 1] of a segmented model (SMSMRegistrationFilter's output: how well each mass's
   * neighbourhood is supported by the image, see SMSMRegistrationFilter::GetQuality()); empty for a generated
   * model. Stored in the model file as the point array "Quality", so viewers can colour by it. Throws an
   * itk::ExceptionObject when the size differs from the number of masses or a value is outside [0, 1]. */
  void
  SetMassQuality(const std::vector<float> & quality);
  const std::vector<float> &
  GetMassQuality() const
  {
    return m_MassQuality;
  }
  /** Throws an itk::ExceptionObject naming the problem when the placement image is inconsistent (see
   * SetPlacementImage()); an empty one is fine. */
  static void
  ValidatePlacementImage(const PlacementImage & image);

  /** Parameters the model was generated with (stored in the model file). */
  void
  SetGenerationParameter(const std::string & key, const std::string & value);
  const ParameterMap &
  GetGenerationParameters() const
  {
    return m_GenerationParameters;
  }
  void
  SetGenerationParameters(const ParameterMap & parameters);

  /** The current shape becomes the rest shape: every spring's rest length and rest direction are set from
   * the current positions. Throws for a spring whose masses coincide. */
  void
  Anchor();

  /** Sensors, springs and faces per group and in total, and the mean degree. */
  Statistics
  ComputeStatistics() const;

  /** Topology checks of the faces (of all groups, or of one group). */
  SurfaceCheck
  CheckSurface() const;
  SurfaceCheck
  CheckSurface(GroupIndexType group) const;

  /** \name Structures (a model of several structures, see SensorGroup::structure) */
  ///@{
  /** The distinct structure labels of the groups, in the order of their first group; empty for a model of one
   * structure (every group's structure 0). */
  std::vector<int>
  GetStructureLabels() const;
  bool
  HasStructures() const
  {
    return !this->GetStructureLabels().empty();
  }
  void
  SetContacts(const std::vector<Contact> & contacts);
  const std::vector<Contact> &
  GetContacts() const
  {
    return m_Contacts;
  }
  ///@}

  /** Throws an itk::ExceptionObject naming the first defect found: a mass, spring or face index out of
   * range, a mass in a group that does not exist, a non-finite position, a non-positive mass value, a
   * self-spring, a duplicate spring, a zero-length spring, a non-finite or non-unit rest direction, a
   * degenerate face (repeated mass or zero area), a face over masses that are not in one surface group, an
   * inconsistent placement image, a structure label on some groups but not all, or a contact that is not between
   * surface masses of two different structures. */
  void
  Validate() const;

  /** Appends all groups, masses, springs and faces of another model; group and mass indices of the
   * other model are shifted. The other model's placement image (and profile settings) are taken when this model
   * has none; its contacts are appended with shifted indices. Returns the index of the other model's first mass in
   * this model. */
  MassIndexType
  Append(const Self & other);

  /** Deep copy of everything from another model. */
  void
  DeepCopy(const Self * other);

  /** Axis-aligned bounding box of the mass positions: (minimum, maximum). Throws for an empty model. */
  std::pair<PointType, PointType>
  ComputeBoundingBox() const;

  /** Area-weighted vertex normals from the faces (unit length, zero for masses in no face). */
  std::vector<VectorType>
  ComputeVertexNormals() const;

  /** Clears the model. */
  void
  Initialize() override;

  /** Makes this model share nothing but copy the data of another (models are small). */
  void
  Graft(const DataObject * data) override;

protected:
  StableMassSpringModel() = default;
  ~StableMassSpringModel() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  std::vector<SensorGroup> m_Groups;
  std::vector<Mass>        m_Masses;
  std::vector<Spring>      m_Springs;
  std::vector<Face>        m_Faces;
  TorsionFrame             m_TorsionFrame{ TorsionFrame::Model };
  ParameterMap             m_GenerationParameters;
  ProfileSettings          m_ProfileSettings;
  PlacementImage           m_PlacementImage;
  PlacementImage           m_PlacementContext;
  std::vector<float>       m_MassQuality;
  std::vector<Contact>     m_Contacts;
};

} // end namespace itk

#endif // itkStableMassSpringModel_h
