/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkStableMassSpringModel.h"

#include "itkMacro.h"
#include "detail/itkSMSMTriangleMesh.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace itk
{

std::ostream &
operator<<(std::ostream & out, StableMassSpringModelEnums::SensorKind value)
{
  return out << (value == StableMassSpringModelEnums::SensorKind::Intensity ? "intensity" : "contour");
}

std::ostream &
operator<<(std::ostream & out, StableMassSpringModelEnums::GroupKind value)
{
  return out << (value == StableMassSpringModelEnums::GroupKind::Volumetric ? "volumetric" : "surface");
}

std::ostream &
operator<<(std::ostream & out, StableMassSpringModelEnums::TorsionFrame value)
{
  return out << ToString(value);
}

std::string
ToString(StableMassSpringModelEnums::TorsionFrame frame)
{
  switch (frame)
  {
    case StableMassSpringModelEnums::TorsionFrame::World:
      return "world";
    case StableMassSpringModelEnums::TorsionFrame::Model:
      return "model";
    case StableMassSpringModelEnums::TorsionFrame::Mass:
      return "mass";
  }
  return "unknown";
}

StableMassSpringModelEnums::TorsionFrame
TorsionFrameFromString(const std::string & name)
{
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower == "world")
  {
    return StableMassSpringModelEnums::TorsionFrame::World;
  }
  if (lower == "model")
  {
    return StableMassSpringModelEnums::TorsionFrame::Model;
  }
  if (lower == "mass")
  {
    return StableMassSpringModelEnums::TorsionFrame::Mass;
  }
  itkGenericExceptionMacro("Unknown torsion reference frame '" << name << "': use world, model or mass.");
}

namespace
{
using ModelType = StableMassSpringModel;

bool
IsFinite(const ModelType::PointType & p)
{
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

std::uint64_t
EdgeKey(std::uint32_t a, std::uint32_t b)
{
  if (a > b)
  {
    std::swap(a, b);
  }
  return (static_cast<std::uint64_t>(a) << 32) | b;
}
} // namespace

StableMassSpringModel::GroupIndexType
StableMassSpringModel::AddGroup(const SensorGroup & group)
{
  m_Groups.push_back(group);
  this->Modified();
  return static_cast<GroupIndexType>(m_Groups.size() - 1);
}

const StableMassSpringModel::SensorGroup &
StableMassSpringModel::GetGroup(GroupIndexType index) const
{
  if (index >= m_Groups.size())
  {
    itkExceptionMacro("Sensor group " << index << " does not exist: the model has " << m_Groups.size() << " groups.");
  }
  return m_Groups[index];
}

StableMassSpringModel::SensorGroup &
StableMassSpringModel::GetGroup(GroupIndexType index)
{
  return const_cast<SensorGroup &>(static_cast<const Self *>(this)->GetGroup(index));
}

StableMassSpringModel::GroupIndexType
StableMassSpringModel::FindGroup(const std::string & name) const
{
  for (std::size_t g = 0; g < m_Groups.size(); ++g)
  {
    if (m_Groups[g].name == name)
    {
      return static_cast<GroupIndexType>(g);
    }
  }
  std::ostringstream names;
  for (const auto & group : m_Groups)
  {
    names << " '" << group.name << "'";
  }
  itkExceptionMacro("The model has no sensor group named '" << name << "'; its groups are:" << names.str());
}

StableMassSpringModel::MassIndexType
StableMassSpringModel::AddMass(const Mass & mass)
{
  if (m_Masses.size() >= std::numeric_limits<MassIndexType>::max())
  {
    itkExceptionMacro("Too many masses for one model (limit " << std::numeric_limits<MassIndexType>::max() << ").");
  }
  m_Masses.push_back(mass);
  this->Modified();
  return static_cast<MassIndexType>(m_Masses.size() - 1);
}

const StableMassSpringModel::Mass &
StableMassSpringModel::GetMass(MassIndexType index) const
{
  if (index >= m_Masses.size())
  {
    itkExceptionMacro("Mass " << index << " does not exist: the model has " << m_Masses.size() << " masses.");
  }
  return m_Masses[index];
}

StableMassSpringModel::Mass &
StableMassSpringModel::GetMass(MassIndexType index)
{
  return const_cast<Mass &>(static_cast<const Self *>(this)->GetMass(index));
}

std::vector<StableMassSpringModel::MassIndexType>
StableMassSpringModel::GetGroupMasses(GroupIndexType group) const
{
  std::vector<MassIndexType> result;
  for (std::size_t i = 0; i < m_Masses.size(); ++i)
  {
    if (m_Masses[i].group == group)
    {
      result.push_back(static_cast<MassIndexType>(i));
    }
  }
  return result;
}

std::size_t
StableMassSpringModel::AddSpring(MassIndexType first, MassIndexType second, double stiffness)
{
  Spring spring;
  spring.first = first;
  spring.second = second;
  spring.stiffness = stiffness;
  if (first < m_Masses.size() && second < m_Masses.size())
  {
    const VectorType d = m_Masses[second].position - m_Masses[first].position;
    spring.restLength = d.GetNorm();
    if (spring.restLength > 0.0)
    {
      spring.restDirection = d / spring.restLength;
    }
  }
  return this->AddSpring(spring);
}

std::size_t
StableMassSpringModel::AddSpring(const Spring & spring)
{
  m_Springs.push_back(spring);
  this->Modified();
  return m_Springs.size() - 1;
}

const StableMassSpringModel::Spring &
StableMassSpringModel::GetSpring(std::size_t index) const
{
  if (index >= m_Springs.size())
  {
    itkExceptionMacro("Spring " << index << " does not exist: the model has " << m_Springs.size() << " springs.");
  }
  return m_Springs[index];
}

std::pair<StableMassSpringModel::GroupIndexType, StableMassSpringModel::GroupIndexType>
StableMassSpringModel::GetSpringGroups(std::size_t index) const
{
  const Spring & s = this->GetSpring(index);
  return { this->GetMass(s.first).group, this->GetMass(s.second).group };
}

std::size_t
StableMassSpringModel::AddFace(MassIndexType a, MassIndexType b, MassIndexType c)
{
  m_Faces.push_back(Face{ a, b, c });
  this->Modified();
  return m_Faces.size() - 1;
}

const StableMassSpringModel::Face &
StableMassSpringModel::GetFace(std::size_t index) const
{
  if (index >= m_Faces.size())
  {
    itkExceptionMacro("Face " << index << " does not exist: the model has " << m_Faces.size() << " faces.");
  }
  return m_Faces[index];
}

void
StableMassSpringModel::SetGenerationParameter(const std::string & key, const std::string & value)
{
  m_GenerationParameters[key] = value;
  this->Modified();
}

void
StableMassSpringModel::SetGenerationParameters(const ParameterMap & parameters)
{
  m_GenerationParameters = parameters;
  this->Modified();
}

void
StableMassSpringModel::Anchor()
{
  for (std::size_t s = 0; s < m_Springs.size(); ++s)
  {
    Spring & spring = m_Springs[s];
    if (spring.first >= m_Masses.size() || spring.second >= m_Masses.size())
    {
      itkExceptionMacro("Cannot anchor: spring " << s << " (masses " << spring.first << "-" << spring.second
                                                 << ") references a mass that does not exist (the model has "
                                                 << m_Masses.size() << " masses).");
    }
    const VectorType d = m_Masses[spring.second].position - m_Masses[spring.first].position;
    const double     length = d.GetNorm();
    if (!(length > 0.0) || !std::isfinite(length))
    {
      itkExceptionMacro("Cannot anchor: spring " << s << " (masses " << spring.first << "-" << spring.second
                                                 << ") has length " << length
                                                 << "; its masses coincide. Remove the spring or merge the masses.");
    }
    spring.restLength = length;
    spring.restDirection = d / length;
  }
  this->Modified();
}

StableMassSpringModel::Statistics
StableMassSpringModel::ComputeStatistics() const
{
  Statistics stats;
  stats.sensors = m_Masses.size();
  stats.springs = m_Springs.size();
  stats.faces = m_Faces.size();
  stats.groups = m_Groups.size();
  stats.meanDegree = m_Masses.empty() ? 0.0 : 2.0 * static_cast<double>(m_Springs.size()) / m_Masses.size();
  stats.perGroup.resize(m_Groups.size());
  std::vector<std::size_t> endpoints(m_Groups.size(), 0);
  for (std::size_t g = 0; g < m_Groups.size(); ++g)
  {
    stats.perGroup[g].name = m_Groups[g].name;
    stats.perGroup[g].kind = m_Groups[g].kind;
  }
  auto groupOf = [this](MassIndexType m) -> GroupIndexType {
    return m < m_Masses.size() ? m_Masses[m].group : std::numeric_limits<GroupIndexType>::max();
  };
  for (const Mass & mass : m_Masses)
  {
    if (mass.group < m_Groups.size())
    {
      ++stats.perGroup[mass.group].sensors;
    }
  }
  for (const Spring & spring : m_Springs)
  {
    const GroupIndexType ga = groupOf(spring.first);
    const GroupIndexType gb = groupOf(spring.second);
    if (ga != gb)
    {
      ++stats.interGroupSprings;
    }
    for (GroupIndexType g : { ga, gb })
    {
      if (g < m_Groups.size())
      {
        ++endpoints[g];
      }
    }
    if (ga == gb && ga < m_Groups.size())
    {
      ++stats.perGroup[ga].springs;
    }
    else
    {
      if (ga < m_Groups.size())
      {
        ++stats.perGroup[ga].links;
      }
      if (gb < m_Groups.size())
      {
        ++stats.perGroup[gb].links;
      }
    }
  }
  for (const Face & face : m_Faces)
  {
    const GroupIndexType g = groupOf(face.a);
    if (g < m_Groups.size())
    {
      ++stats.perGroup[g].faces;
    }
  }
  for (std::size_t g = 0; g < m_Groups.size(); ++g)
  {
    const std::size_t n = stats.perGroup[g].sensors;
    stats.perGroup[g].meanDegree = n == 0 ? 0.0 : static_cast<double>(endpoints[g]) / n;
  }
  return stats;
}

StableMassSpringModel::SurfaceCheck
StableMassSpringModel::CheckSurface() const
{
  return this->CheckSurface(std::numeric_limits<GroupIndexType>::max());
}

StableMassSpringModel::SurfaceCheck
StableMassSpringModel::CheckSurface(GroupIndexType group) const
{
  const bool       allGroups = group == std::numeric_limits<GroupIndexType>::max();
  SMSMTriangleMesh mesh;
  for (const Mass & m : m_Masses)
  {
    mesh.points.push_back({ m.position[0], m.position[1], m.position[2] });
  }
  for (const Face & f : m_Faces)
  {
    if (f.a < m_Masses.size() && f.b < m_Masses.size() && f.c < m_Masses.size() &&
        (allGroups || m_Masses[f.a].group == group))
    {
      mesh.triangles.push_back({ f.a, f.b, f.c });
    }
  }
  SurfaceCheck check;
  if (mesh.triangles.empty())
  {
    return check;
  }
  const SMSMTriangleMeshCheck meshCheck = SMSMCheckTriangleMeshTopology(mesh);
  check.closed = meshCheck.closed;
  check.manifold = meshCheck.manifold;
  check.consistentlyOriented = meshCheck.consistentlyOriented;
  check.boundaryEdges = meshCheck.boundaryEdges;
  check.nonManifoldEdges = meshCheck.nonManifoldEdges;
  check.components = meshCheck.components;
  check.eulerCharacteristic =
    std::accumulate(meshCheck.componentEulerCharacteristics.begin(), meshCheck.componentEulerCharacteristics.end(), 0L);
  check.enclosedVolume = meshCheck.volume;
  return check;
}

void
StableMassSpringModel::Validate() const
{
  const std::size_t n = m_Masses.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    const Mass & m = m_Masses[i];
    if (m.group >= m_Groups.size())
    {
      itkExceptionMacro("Invalid model: mass " << i << " belongs to sensor group " << m.group << ", but the model has "
                                               << m_Groups.size() << " groups.");
    }
    if (!IsFinite(m.position))
    {
      itkExceptionMacro("Invalid model: mass " << i << " has a non-finite position " << m.position << ".");
    }
    if (!(m.mass > 0.0) || !std::isfinite(m.mass))
    {
      itkExceptionMacro("Invalid model: mass " << i << " has mass value " << m.mass << "; it must be positive.");
    }
    if (!m.profile.empty())
    {
      const std::size_t expected = std::size_t{ m_ProfileSettings.Width() } * m_ProfileSettings.levels;
      if (!m_ProfileSettings.IsEnabled() || m.profile.size() != expected)
      {
        itkExceptionMacro("Invalid model: the contour profile of mass " << i << " has " << m.profile.size()
                                                                        << " values, but the profile settings ask for "
                                                                        << expected << ".");
      }
      if (!std::all_of(m.profile.begin(), m.profile.end(), [](float v) { return std::isfinite(v); }))
      {
        itkExceptionMacro("Invalid model: the contour profile of mass " << i << " has a non-finite value.");
      }
    }
    if (m.sensorKind == SensorKind::Intensity && !(m.intensityTolerance > 0.0))
    {
      itkExceptionMacro("Invalid model: the intensity sensor of mass " << i << " has tolerance " << m.intensityTolerance
                                                                       << "; it must be positive.");
    }
  }
  const std::size_t structured = static_cast<std::size_t>(
    std::count_if(m_Groups.begin(), m_Groups.end(), [](const SensorGroup & g) { return g.structure != 0; }));
  if (structured != 0 && structured != m_Groups.size())
  {
    itkExceptionMacro("Invalid model: " << structured << " of its " << m_Groups.size()
                                        << " sensor groups belong to a structure; in a model of several structures "
                                           "every group must.");
  }
  for (std::size_t c = 0; c < m_Contacts.size(); ++c)
  {
    const Contact & contact = m_Contacts[c];
    if (contact.first >= n || contact.second >= n)
    {
      itkExceptionMacro("Invalid model: contact " << c << " joins masses " << contact.first << " and " << contact.second
                                                  << ", but the model has " << n << " masses.");
    }
    const SensorGroup & a = m_Groups[m_Masses[contact.first].group];
    const SensorGroup & b = m_Groups[m_Masses[contact.second].group];
    if (a.kind != GroupKind::Surface || b.kind != GroupKind::Surface || a.structure == 0 || a.structure == b.structure)
    {
      itkExceptionMacro("Invalid model: contact " << c << " joins masses " << contact.first << " and " << contact.second
                                                  << ", which are not surface masses of two different structures.");
    }
  }
  if (!m_MassQuality.empty() && m_MassQuality.size() != m_Masses.size())
  {
    itkExceptionMacro("Invalid model: it has " << m_MassQuality.size() << " mass quality values for " << m_Masses.size()
                                               << " masses.");
  }
  try
  {
    ValidatePlacementImage(m_PlacementImage);
    ValidatePlacementImage(m_PlacementContext);
  }
  catch (const ExceptionObject & e)
  {
    itkExceptionMacro("Invalid model: " << e.GetDescription());
  }
  std::unordered_map<std::uint64_t, std::size_t> seen;
  seen.reserve(m_Springs.size());
  for (std::size_t s = 0; s < m_Springs.size(); ++s)
  {
    const Spring & spring = m_Springs[s];
    if (spring.first >= n || spring.second >= n)
    {
      itkExceptionMacro("Invalid model: spring " << s << " (masses " << spring.first << "-" << spring.second
                                                 << ") references a mass that does not exist (the model has " << n
                                                 << " masses).");
    }
    if (spring.first == spring.second)
    {
      itkExceptionMacro("Invalid model: spring " << s << " joins mass " << spring.first << " to itself.");
    }
    const auto inserted = seen.emplace(EdgeKey(spring.first, spring.second), s);
    if (!inserted.second)
    {
      itkExceptionMacro("Invalid model: spring " << s << " (masses " << spring.first << "-" << spring.second
                                                 << ") duplicates spring " << inserted.first->second << ".");
    }
    if (!(spring.restLength > 0.0) || !std::isfinite(spring.restLength))
    {
      itkExceptionMacro("Invalid model: spring " << s << " (masses " << spring.first << "-" << spring.second
                                                 << ") has rest length " << spring.restLength
                                                 << "; zero-length springs are not allowed.");
    }
    const double directionNorm = spring.restDirection.GetNorm();
    if (!std::isfinite(directionNorm) || std::abs(directionNorm - 1.0) > 1e-6)
    {
      itkExceptionMacro("Invalid model: spring " << s << " (masses " << spring.first << "-" << spring.second
                                                 << ") has a rest direction of length " << directionNorm
                                                 << "; call Anchor() to set rest directions.");
    }
    if (!(spring.stiffness >= 0.0) || !std::isfinite(spring.stiffness))
    {
      itkExceptionMacro("Invalid model: spring " << s << " has stiffness " << spring.stiffness
                                                 << "; it must be finite and not negative.");
    }
  }
  for (std::size_t f = 0; f < m_Faces.size(); ++f)
  {
    const Face & face = m_Faces[f];
    if (face.a >= n || face.b >= n || face.c >= n)
    {
      itkExceptionMacro("Invalid model: face " << f << " (masses " << face.a << ", " << face.b << ", " << face.c
                                               << ") references a mass that does not exist (the model has " << n
                                               << " masses).");
    }
    if (face.a == face.b || face.b == face.c || face.a == face.c)
    {
      itkExceptionMacro("Invalid model: face " << f << " (masses " << face.a << ", " << face.b << ", " << face.c
                                               << ") is degenerate: it repeats a mass.");
    }
    const VectorType e1 = m_Masses[face.b].position - m_Masses[face.a].position;
    const VectorType e2 = m_Masses[face.c].position - m_Masses[face.a].position;
    const double     area2 = CrossProduct(e1, e2).GetNorm();
    const double     scale = std::max(e1.GetSquaredNorm(), e2.GetSquaredNorm());
    if (!(area2 > 1e-12 * scale) || !(scale > 0.0))
    {
      itkExceptionMacro("Invalid model: face " << f << " (masses " << face.a << ", " << face.b << ", " << face.c
                                               << ") is degenerate: its area is zero.");
    }
    const GroupIndexType g = m_Masses[face.a].group;
    if (m_Masses[face.b].group != g || m_Masses[face.c].group != g)
    {
      itkExceptionMacro("Invalid model: face " << f << " (masses " << face.a << ", " << face.b << ", " << face.c
                                               << ") spans several sensor groups; a face belongs to one surface "
                                                  "group.");
    }
    if (m_Groups[g].kind != GroupKind::Surface)
    {
      itkExceptionMacro("Invalid model: face " << f << " lies in group '" << m_Groups[g].name
                                               << "', which is not a surface group.");
    }
  }
}

StableMassSpringModel::MassIndexType
StableMassSpringModel::Append(const Self & other)
{
  const auto massOffset = static_cast<MassIndexType>(m_Masses.size());
  const auto groupOffset = static_cast<GroupIndexType>(m_Groups.size());
  if (!m_ProfileSettings.IsEnabled())
  {
    m_ProfileSettings = other.m_ProfileSettings;
  }
  if (m_PlacementImage.IsEmpty())
  {
    m_PlacementImage = other.m_PlacementImage;
    m_PlacementContext = other.m_PlacementContext;
  }
  m_MassQuality.clear();
  m_Groups.insert(m_Groups.end(), other.m_Groups.begin(), other.m_Groups.end());
  m_Masses.reserve(m_Masses.size() + other.m_Masses.size());
  for (Mass m : other.m_Masses)
  {
    m.group += groupOffset;
    m_Masses.push_back(m);
  }
  m_Springs.reserve(m_Springs.size() + other.m_Springs.size());
  for (Spring s : other.m_Springs)
  {
    s.first += massOffset;
    s.second += massOffset;
    m_Springs.push_back(s);
  }
  m_Faces.reserve(m_Faces.size() + other.m_Faces.size());
  for (Face f : other.m_Faces)
  {
    f.a += massOffset;
    f.b += massOffset;
    f.c += massOffset;
    m_Faces.push_back(f);
  }
  for (Contact c : other.m_Contacts)
  {
    c.first += massOffset;
    c.second += massOffset;
    m_Contacts.push_back(c);
  }
  this->Modified();
  return massOffset;
}

void
StableMassSpringModel::DeepCopy(const Self * other)
{
  if (other == nullptr || other == this)
  {
    return;
  }
  m_Groups = other->m_Groups;
  m_Masses = other->m_Masses;
  m_Springs = other->m_Springs;
  m_Faces = other->m_Faces;
  m_TorsionFrame = other->m_TorsionFrame;
  m_GenerationParameters = other->m_GenerationParameters;
  m_ProfileSettings = other->m_ProfileSettings;
  m_PlacementImage = other->m_PlacementImage;
  m_PlacementContext = other->m_PlacementContext;
  m_MassQuality = other->m_MassQuality;
  m_Contacts = other->m_Contacts;
  this->Modified();
}

void
StableMassSpringModel::ValidatePlacementImage(const PlacementImage & image)
{
  if (image.IsEmpty() && image.mask.empty())
  {
    return;
  }
  for (unsigned int d = 0; d < Dimension; ++d)
  {
    if (image.size[d] < 2 || image.size[d] > 1024)
    {
      itkGenericExceptionMacro("the placement image has " << image.size[d] << " voxels along axis " << d
                                                          << " (2 to 1024 are allowed).");
    }
    if (!(image.spacing[d] > 0.0) || !std::isfinite(image.spacing[d]))
    {
      itkGenericExceptionMacro("the placement image has spacing " << image.spacing[d] << " along axis " << d
                                                                  << "; it must be positive and finite.");
    }
    if (!std::isfinite(image.origin[d]))
    {
      itkGenericExceptionMacro("the placement image has a non-finite origin.");
    }
  }
  for (unsigned int r = 0; r < Dimension; ++r)
  {
    for (unsigned int c = 0; c < Dimension; ++c)
    {
      double dot = 0.0;
      for (unsigned int k = 0; k < Dimension; ++k)
      {
        dot += image.direction[k][r] * image.direction[k][c];
      }
      const double expected = r == c ? 1.0 : 0.0;
      if (!std::isfinite(dot) || !(std::abs(dot - expected) <= 1e-4))
      {
        itkGenericExceptionMacro("the placement image's direction cosines are not orthonormal.");
      }
    }
  }
  const std::size_t voxels = image.GetNumberOfVoxels();
  if (image.intensities.size() != voxels || image.mask.size() != voxels)
  {
    itkGenericExceptionMacro("the placement image has " << image.intensities.size() << " intensities and "
                                                        << image.mask.size() << " mask values, but its size asks for "
                                                        << voxels << ".");
  }
  if (!std::all_of(image.intensities.begin(), image.intensities.end(), [](float v) { return std::isfinite(v); }))
  {
    itkGenericExceptionMacro("the placement image has a non-finite intensity.");
  }
  if (!std::all_of(image.mask.begin(), image.mask.end(), [](std::uint8_t v) { return v <= 1; }))
  {
    itkGenericExceptionMacro("the placement image's mask has values other than 0 and 1.");
  }
  if (std::none_of(image.mask.begin(), image.mask.end(), [](std::uint8_t v) { return v == 1; }))
  {
    itkGenericExceptionMacro("the placement image's mask is empty.");
  }
}

std::pair<double, double>
StableMassSpringModel::PlacementImage::GetLevelOffsetAndScale() const
{
  if (intensities.empty())
  {
    return { 0.0, 1.0 };
  }
  const auto   range = std::minmax_element(intensities.begin(), intensities.end());
  const double offset = *range.first;
  return { offset, *range.second > *range.first ? (double{ *range.second } - offset) / 65535.0 : 1.0 };
}

void
StableMassSpringModel::PlacementImage::QuantiseIntensities()
{
  const auto levels = this->GetLevelOffsetAndScale();
  for (float & value : intensities)
  {
    const double level = std::clamp(std::round((value - levels.first) / levels.second), 0.0, 65535.0);
    value = static_cast<float>(levels.first + levels.second * level);
  }
}

void
StableMassSpringModel::SetPlacementImage(const PlacementImage & image)
{
  try
  {
    ValidatePlacementImage(image);
  }
  catch (const ExceptionObject & e)
  {
    itkExceptionMacro("Cannot set the placement image: " << e.GetDescription());
  }
  m_PlacementImage = image.IsEmpty() ? PlacementImage{} : image;
  m_PlacementImage.QuantiseIntensities();
  this->Modified();
}

void
StableMassSpringModel::RemovePlacementImage()
{
  m_PlacementImage = PlacementImage{};
  m_PlacementContext = PlacementImage{};
  this->Modified();
}

void
StableMassSpringModel::SetMassQuality(const std::vector<float> & quality)
{
  if (!quality.empty() && quality.size() != m_Masses.size())
  {
    itkExceptionMacro("The mass quality has " << quality.size() << " values, but the model has " << m_Masses.size()
                                              << " masses.");
  }
  if (!std::all_of(quality.begin(), quality.end(), [](float q) { return q >= 0.0f && q <= 1.0f; }))
  {
    itkExceptionMacro("A mass quality is outside [0, 1].");
  }
  m_MassQuality = quality;
  this->Modified();
}

void
StableMassSpringModel::SetPlacementContext(const PlacementImage & image)
{
  try
  {
    ValidatePlacementImage(image);
  }
  catch (const ExceptionObject & e)
  {
    itkExceptionMacro("Cannot set the placement context: " << e.GetDescription());
  }
  m_PlacementContext = image.IsEmpty() ? PlacementImage{} : image;
  m_PlacementContext.QuantiseIntensities();
  this->Modified();
}

void
StableMassSpringModel::SetProfileSettings(const ProfileSettings & settings)
{
  const bool enabled = settings.step > 0.0 || settings.levels > 0;
  if (enabled &&
      (!(settings.step > 0.0) || !std::isfinite(settings.step) || !(settings.sigma >= 0.0) ||
       !std::isfinite(settings.sigma) || settings.levels == 0 || settings.levels > 4 || settings.halfLength == 0 ||
       settings.halfLength > 32 || !(settings.intensityScale >= 0.0) || !std::isfinite(settings.intensityScale)))
  {
    itkExceptionMacro("Profile settings out of range: step "
                      << settings.step << " mm, sigma " << settings.sigma << " mm, half length " << settings.halfLength
                      << ", " << settings.levels << " levels, intensity scale " << settings.intensityScale
                      << " (step > 0, sigma >= 0, 1-4 levels, half length "
                         "1-32, scale >= 0).");
  }
  m_ProfileSettings = enabled ? settings : ProfileSettings{};
  this->Modified();
}

std::pair<StableMassSpringModel::PointType, StableMassSpringModel::PointType>
StableMassSpringModel::ComputeBoundingBox() const
{
  if (m_Masses.empty())
  {
    itkExceptionMacro("The model has no masses, so it has no bounding box.");
  }
  PointType lo = m_Masses.front().position;
  PointType hi = lo;
  for (const Mass & m : m_Masses)
  {
    for (unsigned int d = 0; d < Dimension; ++d)
    {
      lo[d] = std::min(lo[d], m.position[d]);
      hi[d] = std::max(hi[d], m.position[d]);
    }
  }
  return { lo, hi };
}

std::vector<StableMassSpringModel::VectorType>
StableMassSpringModel::ComputeVertexNormals() const
{
  std::vector<VectorType> normals(m_Masses.size(), VectorType(0.0));
  for (const Face & f : m_Faces)
  {
    if (f.a >= m_Masses.size() || f.b >= m_Masses.size() || f.c >= m_Masses.size())
    {
      continue;
    }
    const VectorType n =
      CrossProduct(m_Masses[f.b].position - m_Masses[f.a].position, m_Masses[f.c].position - m_Masses[f.a].position);
    normals[f.a] += n;
    normals[f.b] += n;
    normals[f.c] += n;
  }
  for (VectorType & n : normals)
  {
    const double norm = n.GetNorm();
    if (norm > 0.0)
    {
      n /= norm;
    }
  }
  return normals;
}

void
StableMassSpringModel::Initialize()
{
  Superclass::Initialize();
  m_Groups.clear();
  m_Masses.clear();
  m_Springs.clear();
  m_Faces.clear();
  m_TorsionFrame = TorsionFrame::Model;
  m_GenerationParameters.clear();
  m_ProfileSettings = ProfileSettings{};
  m_PlacementImage = PlacementImage{};
  m_PlacementContext = PlacementImage{};
  m_MassQuality.clear();
  m_Contacts.clear();
}

std::vector<int>
StableMassSpringModel::GetStructureLabels() const
{
  std::vector<int> labels;
  for (const SensorGroup & g : m_Groups)
  {
    if (g.structure != 0 && std::find(labels.begin(), labels.end(), g.structure) == labels.end())
    {
      labels.push_back(g.structure);
    }
  }
  return labels;
}

void
StableMassSpringModel::SetContacts(const std::vector<Contact> & contacts)
{
  m_Contacts = contacts;
  this->Modified();
}

void
StableMassSpringModel::Graft(const DataObject * data)
{
  Superclass::Graft(data);
  const auto * other = dynamic_cast<const Self *>(data);
  if (data != nullptr && other == nullptr)
  {
    itkExceptionMacro("Cannot graft a " << data->GetNameOfClass() << " onto a StableMassSpringModel.");
  }
  this->DeepCopy(other);
}

void
StableMassSpringModel::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Masses: " << m_Masses.size() << std::endl;
  os << indent << "Springs: " << m_Springs.size() << std::endl;
  os << indent << "Faces: " << m_Faces.size() << std::endl;
  os << indent << "Structures: " << this->GetStructureLabels().size() << ", contacts: " << m_Contacts.size()
     << std::endl;
  os << indent << "TorsionFrame: " << m_TorsionFrame << std::endl;
  os << indent << "Groups: " << m_Groups.size() << std::endl;
  for (const SensorGroup & g : m_Groups)
  {
    os << indent.GetNextIndent() << g.name << " (" << g.kind << ", label " << g.sourceLabel << ")" << std::endl;
  }
  os << indent << "ProfileSettings: step " << m_ProfileSettings.step << " mm, sigma " << m_ProfileSettings.sigma
     << " mm, half length " << m_ProfileSettings.halfLength << ", levels " << m_ProfileSettings.levels
     << ", intensity scale " << m_ProfileSettings.intensityScale << std::endl;
  if (m_PlacementImage.IsEmpty())
  {
    os << indent << "PlacementImage: none" << std::endl;
  }
  else
  {
    os << indent << "PlacementImage: " << m_PlacementImage.size[0] << " x " << m_PlacementImage.size[1] << " x "
       << m_PlacementImage.size[2] << " voxels, spacing " << m_PlacementImage.spacing << " mm, origin "
       << m_PlacementImage.origin << (m_PlacementImage.fromMask ? ", smoothed sample mask" : ", sample image")
       << std::endl;
  }
  if (!m_PlacementContext.IsEmpty())
  {
    os << indent << "PlacementContext: " << m_PlacementContext.size[0] << " x " << m_PlacementContext.size[1] << " x "
       << m_PlacementContext.size[2] << " voxels, spacing " << m_PlacementContext.spacing << " mm" << std::endl;
  }
  os << indent << "GenerationParameters: " << m_GenerationParameters.size() << std::endl;
  for (const auto & entry : m_GenerationParameters)
  {
    os << indent.GetNextIndent() << entry.first << " = " << entry.second << std::endl;
  }
}

} // end namespace itk
