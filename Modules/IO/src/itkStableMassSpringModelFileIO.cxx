/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Model files: VTK XML PolyData. See Documentation/ModelFileFormat.md for every array.
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include "itkSMSMFileWrite.h"
#include "itkSMSMSurfaceFile.h"

#include "itksys/SystemTools.hxx"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkLogger.h>
#include <vtkNew.h>
#include <vtkOBJWriter.h>
#include <vtkPLYWriter.h>
#include <vtkSTLWriter.h>
#include <vtkOutputWindow.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnsignedShortArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <set>
#include <random>
#include <sstream>
#include <vector>
#include <zlib.h>

namespace itk
{
namespace
{
using ModelType = StableMassSpringModel;

/** Creates a new folder of its own in the system's temporary folder, readable by this user only, and returns its
 * path: create_directory refuses a name that exists, so two writers never share one. */
std::string
PrivateTemporaryFolder(const std::string & fileName)
{
  std::error_code             error;
  const std::filesystem::path base = std::filesystem::temp_directory_path(error);
  std::random_device          random;
  for (int attempt = 0; !error && attempt < 100; ++attempt)
  {
    const std::filesystem::path folder = base / ("smsm-surface-" + std::to_string(random()));
    if (std::filesystem::create_directory(folder, error))
    {
      std::filesystem::permissions(folder, std::filesystem::perms::owner_all, error);
      if (!error)
      {
        return folder.string();
      }
      std::error_code ignored;
      std::filesystem::remove(folder, ignored);
    }
  }
  itkGenericExceptionMacro("Cannot write surface '" << fileName << "': no temporary folder: "
                                                    << (error ? error.message() : "every name tried exists"));
}

constexpr const char *  VersionArray = "SMSMFormatVersion";
constexpr unsigned char RoleMass = 0;
constexpr unsigned char RoleSpring = 1;
constexpr unsigned char RoleFace = 2;

std::string
EncodeParameters(const ModelType::ParameterMap & parameters)
{
  std::ostringstream out;
  for (const auto & entry : parameters)
  {
    out << entry.first << '=' << entry.second << '\n';
  }
  return out.str();
}

ModelType::ParameterMap
DecodeParameters(const std::string & text)
{
  ModelType::ParameterMap result;
  std::istringstream      in(text);
  std::string             line;
  while (std::getline(in, line))
  {
    const auto eq = line.find('=');
    if (eq != std::string::npos)
    {
      result[line.substr(0, eq)] = line.substr(eq + 1);
    }
  }
  return result;
}

template <typename TArray>
vtkSmartPointer<TArray>
MakeArray(const char * name, int components, vtkIdType tuples)
{
  auto array = vtkSmartPointer<TArray>::New();
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(tuples);
  return array;
}

/** Collects VTK's error and warning text while a file is read, instead of printing it. */
class CapturingOutputWindow : public vtkOutputWindow
{
public:
  static CapturingOutputWindow *
  New();
  vtkTypeMacro(CapturingOutputWindow, vtkOutputWindow);
  void
  DisplayText(const char * text) override
  {
    if (text != nullptr)
    {
      m_Text += text;
    }
  }
  std::string m_Text;
};
vtkStandardNewMacro(CapturingOutputWindow);

std::mutex g_OutputWindowMutex;

/** Swaps VTK's global output window for a capturing one during a read. */
class ScopedOutputCapture
{
public:
  ScopedOutputCapture()
      : m_Lock(g_OutputWindowMutex)
  {
    m_Previous = vtkOutputWindow::GetInstance();
    m_Capture = vtkSmartPointer<CapturingOutputWindow>::New();
    vtkOutputWindow::SetInstance(m_Capture);
    // VTK 9 also logs errors to stderr through vtkLogger; the message we throw says it all, in one line.
    m_PreviousVerbosity = vtkLogger::GetCurrentVerbosityCutoff();
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  }
  ~ScopedOutputCapture()
  {
    vtkLogger::SetStderrVerbosity(m_PreviousVerbosity);
    vtkOutputWindow::SetInstance(m_Previous);
  }
  ScopedOutputCapture(const ScopedOutputCapture &) = delete;
  ScopedOutputCapture &
  operator=(const ScopedOutputCapture &) = delete;
  std::string
  Text() const
  {
    return m_Capture->m_Text;
  }

private:
  std::lock_guard<std::mutex>            m_Lock;
  vtkSmartPointer<vtkOutputWindow>       m_Previous;
  vtkSmartPointer<CapturingOutputWindow> m_Capture;
  vtkLogger::Verbosity                   m_PreviousVerbosity{ vtkLogger::VERBOSITY_INFO };
};

std::string
FirstLine(const std::string & text)
{
  std::string line = text.substr(0, text.find('\n'));
  // VTK prefixes messages with "ERROR: In <file>, line N\n<class> (<address>): <message>"; keep the message.
  const auto pos = text.find("): ");
  if (pos != std::string::npos)
  {
    const std::string rest = text.substr(pos + 3);
    line = rest.substr(0, rest.find('\n'));
  }
  return line;
}

/** Adds a placement image's geometry, quantised intensities and mask to the field data, as arrays named
 * prefix + Geometry, Image and Mask; nothing for an empty one. */
void
AddPlacementArrays(vtkFieldData &                                fieldData,
                   const StableMassSpringModel::PlacementImage & placement,
                   const std::string &                           prefix)
{
  if (placement.IsEmpty())
  {
    return;
  }
  const auto   voxels = static_cast<vtkIdType>(placement.GetNumberOfVoxels());
  const auto   levels = placement.GetLevelOffsetAndScale();
  const double offset = levels.first;
  const double scale = levels.second;
  auto         geometry = MakeArray<vtkDoubleArray>((prefix + "Geometry").c_str(), 1, 21);
  for (unsigned int d = 0; d < 3; ++d)
  {
    geometry->SetValue(d, placement.size[d]);
    geometry->SetValue(3 + d, placement.origin[d]);
    geometry->SetValue(6 + d, placement.spacing[d]);
    for (unsigned int e = 0; e < 3; ++e)
    {
      geometry->SetValue(9 + 3 * d + e, placement.direction[d][e]);
    }
  }
  geometry->SetValue(18, offset);
  geometry->SetValue(19, scale);
  geometry->SetValue(20, placement.fromMask ? 1.0 : 0.0);
  auto intensities = MakeArray<vtkUnsignedShortArray>((prefix + "Image").c_str(), 1, voxels);
  auto mask = MakeArray<vtkUnsignedCharArray>((prefix + "Mask").c_str(), 1, voxels);
  for (vtkIdType i = 0; i < voxels; ++i)
  {
    const double level = std::round((placement.intensities[i] - offset) / scale);
    intensities->SetValue(i, static_cast<unsigned short>(std::clamp(level, 0.0, 65535.0)));
    mask->SetValue(i, placement.mask[i]);
  }
  fieldData.AddArray(geometry);
  fieldData.AddArray(intensities);
  fieldData.AddArray(mask);
}

/** The model as PolyData: masses as points (with vertex cells), springs as lines, faces as triangles. */
vtkSmartPointer<vtkPolyData>
SMSMModelToPolyData(const StableMassSpringModel & model)
{
  const auto nm = static_cast<vtkIdType>(model.GetNumberOfMasses());
  const auto ns = static_cast<vtkIdType>(model.GetNumberOfSprings());
  const auto nf = static_cast<vtkIdType>(model.GetNumberOfFaces());

  auto              polyData = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(nm);

  auto                 massValue = MakeArray<vtkDoubleArray>("Mass", 1, nm);
  auto                 fixed = MakeArray<vtkUnsignedCharArray>("Fixed", 1, nm);
  auto                 group = MakeArray<vtkIntArray>("SensorGroup", 1, nm);
  auto                 kind = MakeArray<vtkUnsignedCharArray>("SensorKind", 1, nm);
  auto                 target = MakeArray<vtkDoubleArray>("TargetIntensity", 1, nm);
  auto                 tolerance = MakeArray<vtkDoubleArray>("IntensityTolerance", 1, nm);
  auto                 polarity = MakeArray<vtkIntArray>("Polarity", 1, nm);
  auto                 normals = MakeArray<vtkDoubleArray>("Normals", 3, nm);
  vtkNew<vtkCellArray> verts;
  for (vtkIdType i = 0; i < nm; ++i)
  {
    const ModelType::Mass & m = model.GetMasses()[i];
    points->SetPoint(i, m.position[0], m.position[1], m.position[2]);
    massValue->SetValue(i, m.mass);
    fixed->SetValue(i, m.fixed ? 1 : 0);
    group->SetValue(i, static_cast<int>(m.group));
    kind->SetValue(i, static_cast<unsigned char>(m.sensorKind));
    target->SetValue(i, m.targetIntensity);
    tolerance->SetValue(i, m.intensityTolerance);
    polarity->SetValue(i, m.polarity);
    normals->SetTuple3(i, m.normal[0], m.normal[1], m.normal[2]);
    verts->InsertNextCell(1, &i);
  }
  polyData->SetPoints(points);
  polyData->SetVerts(verts);
  for (vtkAbstractArray * a :
       std::initializer_list<vtkAbstractArray *>{ massValue, fixed, group, kind, target, tolerance, polarity })
  {
    polyData->GetPointData()->AddArray(a);
  }
  polyData->GetPointData()->SetNormals(normals);
  polyData->GetPointData()->SetActiveScalars("SensorGroup");
  // Format version 2: the contour sensors' learned boundary profiles, when the model has them.
  const ModelType::ProfileSettings & profileSettings = model.GetProfileSettings();
  if (profileSettings.IsEnabled())
  {
    const int components = static_cast<int>(profileSettings.Width() * profileSettings.levels);
    auto      profile = MakeArray<vtkDoubleArray>("ContourProfile", components, nm);
    auto      hasProfile = MakeArray<vtkUnsignedCharArray>("HasContourProfile", 1, nm);
    for (vtkIdType i = 0; i < nm; ++i)
    {
      const std::vector<float> & values = model.GetMasses()[i].profile;
      const bool                 present = values.size() == static_cast<std::size_t>(components);
      hasProfile->SetValue(i, present ? 1 : 0);
      for (int c = 0; c < components; ++c)
      {
        profile->SetComponent(i, c, present ? values[c] : 0.0f);
      }
    }
    polyData->GetPointData()->AddArray(profile);
    polyData->GetPointData()->AddArray(hasProfile);
  }

  // Cell data covers verts, then lines, then polys.
  const vtkIdType nc = nm + ns + nf;
  auto            role = MakeArray<vtkUnsignedCharArray>("CellRole", 1, nc);
  auto            cellGroup = MakeArray<vtkIntArray>("Group", 1, nc);
  auto            restLength = MakeArray<vtkDoubleArray>("RestLength", 1, nc);
  auto            restDirection = MakeArray<vtkDoubleArray>("RestDirection", 3, nc);
  auto            stiffness = MakeArray<vtkDoubleArray>("Stiffness", 1, nc);
  auto            springGroups = MakeArray<vtkIntArray>("SpringGroups", 2, nc);
  for (vtkIdType i = 0; i < nm; ++i)
  {
    role->SetValue(i, RoleMass);
    cellGroup->SetValue(i, static_cast<int>(model.GetMasses()[i].group));
    restLength->SetValue(i, 0.0);
    restDirection->SetTuple3(i, 0.0, 0.0, 0.0);
    stiffness->SetValue(i, 0.0);
    springGroups->SetTuple2(i, -1, -1);
  }
  vtkNew<vtkCellArray> lines;
  for (vtkIdType s = 0; s < ns; ++s)
  {
    const ModelType::Spring & spring = model.GetSprings()[s];
    const vtkIdType           ids[2] = { spring.first, spring.second };
    lines->InsertNextCell(2, ids);
    const vtkIdType c = nm + s;
    const int       ga = spring.first < nm ? static_cast<int>(model.GetMasses()[spring.first].group) : -1;
    const int       gb = spring.second < nm ? static_cast<int>(model.GetMasses()[spring.second].group) : -1;
    role->SetValue(c, RoleSpring);
    cellGroup->SetValue(c, ga == gb ? ga : -1);
    restLength->SetValue(c, spring.restLength);
    restDirection->SetTuple3(c, spring.restDirection[0], spring.restDirection[1], spring.restDirection[2]);
    stiffness->SetValue(c, spring.stiffness);
    springGroups->SetTuple2(c, ga, gb);
  }
  vtkNew<vtkCellArray> polys;
  for (vtkIdType f = 0; f < nf; ++f)
  {
    const ModelType::Face & face = model.GetFaces()[f];
    const vtkIdType         ids[3] = { face.a, face.b, face.c };
    polys->InsertNextCell(3, ids);
    const vtkIdType c = nm + ns + f;
    role->SetValue(c, RoleFace);
    cellGroup->SetValue(c, face.a < nm ? static_cast<int>(model.GetMasses()[face.a].group) : -1);
    restLength->SetValue(c, 0.0);
    restDirection->SetTuple3(c, 0.0, 0.0, 0.0);
    stiffness->SetValue(c, 0.0);
    springGroups->SetTuple2(c, -1, -1);
  }
  polyData->SetLines(lines);
  polyData->SetPolys(polys);
  for (vtkAbstractArray * a :
       std::initializer_list<vtkAbstractArray *>{ role, cellGroup, restLength, restDirection, stiffness, springGroups })
  {
    polyData->GetCellData()->AddArray(a);
  }

  // Field data: format version, groups, torsion frame, generation parameters.
  const auto ng = static_cast<vtkIdType>(model.GetNumberOfGroups());
  auto       version = MakeArray<vtkIntArray>(VersionArray, 1, 1);
  // Format version 5 only for a model of several structures, so that readers of version 4 keep reading the files
  // of one structure.
  const bool structures = model.HasStructures();
  version->SetValue(0, structures ? 5 : 4);
  auto groupNames = MakeArray<vtkStringArray>("SMSMGroupNames", 1, ng);
  auto groupKinds = MakeArray<vtkIntArray>("SMSMGroupKinds", 1, ng);
  auto groupLabels = MakeArray<vtkIntArray>("SMSMGroupLabels", 1, ng);
  auto groupParameters = MakeArray<vtkStringArray>("SMSMGroupParameters", 1, ng);
  for (vtkIdType g = 0; g < ng; ++g)
  {
    const ModelType::SensorGroup & sg = model.GetGroups()[g];
    groupNames->SetValue(g, sg.name);
    groupKinds->SetValue(g, static_cast<int>(sg.kind));
    groupLabels->SetValue(g, sg.sourceLabel);
    groupParameters->SetValue(g, EncodeParameters(sg.parameters));
  }
  auto frame = MakeArray<vtkStringArray>("SMSMTorsionFrame", 1, 1);
  frame->SetValue(0, ToString(model.GetTorsionFrame()));
  auto generation = MakeArray<vtkStringArray>("SMSMGenerationParameters", 1, 1);
  generation->SetValue(0, EncodeParameters(model.GetGenerationParameters()));
  for (vtkAbstractArray * a : std::initializer_list<vtkAbstractArray *>{
         version, groupNames, groupKinds, groupLabels, groupParameters, frame, generation })
  {
    polyData->GetFieldData()->AddArray(a);
  }
  if (structures)
  {
    auto groupStructures = MakeArray<vtkIntArray>("SMSMGroupStructures", 1, ng);
    for (vtkIdType g = 0; g < ng; ++g)
    {
      groupStructures->SetValue(g, model.GetGroups()[g].structure);
    }
    const auto nk = static_cast<vtkIdType>(model.GetContacts().size());
    auto       contacts = MakeArray<vtkIntArray>("SMSMContacts", 2, nk);
    for (vtkIdType c = 0; c < nk; ++c)
    {
      const ModelType::Contact & contact = model.GetContacts()[static_cast<std::size_t>(c)];
      contacts->SetTuple2(c, contact.first, contact.second);
    }
    polyData->GetFieldData()->AddArray(groupStructures);
    polyData->GetFieldData()->AddArray(contacts);
  }
  if (profileSettings.IsEnabled())
  {
    auto settings = MakeArray<vtkDoubleArray>("SMSMProfileSettings", 1, 5);
    settings->SetValue(0, profileSettings.step);
    settings->SetValue(1, profileSettings.sigma);
    settings->SetValue(2, profileSettings.halfLength);
    settings->SetValue(3, profileSettings.levels);
    settings->SetValue(4, profileSettings.intensityScale);
    polyData->GetFieldData()->AddArray(settings);
  }
  // Format version 3: the compact sample copy for automatic placement, when the model has one; version 4: its
  // wide copy for the global search, and the per-mass quality of a segmented model.
  AddPlacementArrays(*polyData->GetFieldData(), model.GetPlacementImage(), "SMSMPlacement");
  AddPlacementArrays(*polyData->GetFieldData(), model.GetPlacementContext(), "SMSMPlacementContext");
  if (!model.GetMassQuality().empty())
  {
    auto quality = MakeArray<vtkDoubleArray>("Quality", 1, nm);
    for (vtkIdType i = 0; i < nm; ++i)
    {
      quality->SetValue(i, model.GetMassQuality()[static_cast<std::size_t>(i)]);
    }
    polyData->GetPointData()->AddArray(quality);
  }
  return polyData;
}

// ---------------------------------------------------------------------------------------------------
// Reading. The reader parses the subset of VTK XML PolyData that the writer above writes (see
// Documentation/ModelFileFormat.md) by itself, without VTK's XML parser: every size it allocates is checked
// against the file's own length first, and a file outside the subset is refused with a message.
/** An element of the file: its name, attributes, the text directly inside it and its child elements. */
struct XMLElement
{
  std::string                        name;
  std::map<std::string, std::string> attributes;
  std::string                        text;
  std::vector<XMLElement>            children;

  const std::string *
  Attribute(const char * key) const
  {
    const auto it = attributes.find(key);
    return it == attributes.end() ? nullptr : &it->second;
  }
};

/** The elements a model file has, and the elements each may hold. */
const std::map<std::string, std::vector<std::string>> &
AllowedChildren()
{
  static const std::vector<std::string>                        arrays = { "DataArray", "Array" };
  static const std::map<std::string, std::vector<std::string>> allowed = {
    { "VTKFile", { "PolyData" } },
    { "PolyData", { "FieldData", "Piece" } },
    { "Piece", { "PointData", "CellData", "Points", "Verts", "Lines", "Strips", "Polys" } },
    { "FieldData", arrays },
    { "PointData", arrays },
    { "CellData", arrays },
    { "Points", arrays },
    { "Verts", arrays },
    { "Lines", arrays },
    { "Strips", arrays },
    { "Polys", arrays },
    { "DataArray", { "InformationKey" } }, // VTK's writer adds the L2 norm range of vectors; not read
    { "Array", {} },
    { "InformationKey", { "Value" } },
    { "Value", {} },
  };
  return allowed;
}

bool
IsXMLSpace(char c)
{
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

bool
IsNameCharacter(char c)
{
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
}

/** The value of a base64 digit, or -1 for any other character. */
int
Base64Digit(char c)
{
  static const char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const char *      found = c != '\0' ? std::strchr(alphabet, c) : nullptr;
  return found != nullptr ? static_cast<int>(found - alphabet) : -1;
}

/** Decodes `size` characters of base64: whole groups of four, '=' padding only in the last group, no blanks.
 * False for anything else. */
bool
DecodeBase64(const char * text, std::size_t size, std::vector<unsigned char> & out)
{
  out.clear();
  if (size % 4 != 0)
  {
    return false;
  }
  out.reserve(size / 4 * 3);
  for (std::size_t i = 0; i < size; i += 4)
  {
    unsigned int group = 0;
    int          padding = 0;
    for (std::size_t k = 0; k < 4; ++k)
    {
      int d = Base64Digit(text[i + k]);
      if (d < 0)
      {
        if (text[i + k] != '=' || i + 4 != size || k < 2)
        {
          return false;
        }
        ++padding;
        d = 0;
      }
      else if (padding > 0)
      {
        return false;
      }
      group = (group << 6) | static_cast<unsigned int>(d);
    }
    out.push_back(static_cast<unsigned char>(group >> 16));
    if (padding < 2)
    {
      out.push_back(static_cast<unsigned char>(group >> 8));
    }
    if (padding < 1)
    {
      out.push_back(static_cast<unsigned char>(group));
    }
  }
  return true;
}

/** One array type of the subset: its name and size in bytes, and how a value converts to double. */
struct ArrayType
{
  const char * name;
  std::size_t  bytes;
  bool         isSigned;
  bool         isFloat;
};
constexpr ArrayType Float64{ "Float64", 8, true, true };
constexpr ArrayType Int64{ "Int64", 8, true, false };
constexpr ArrayType Int32{ "Int32", 4, true, false };
constexpr ArrayType UInt16{ "UInt16", 2, false, false };
constexpr ArrayType UInt8{ "UInt8", 1, false, false };

/** The longest string a model file may hold (StableMassSpringModelFileReader documents it). */
constexpr std::uint64_t MaximumStringBytes = 65536;
/** The most voxels a placement image read from a file may have (StableMassSpringModelFileReader documents it). */
constexpr std::uint64_t MaximumPlacementVoxels = std::uint64_t{ 1 } << 21;

/** Reads one model file. Every check that fails throws an itk::ExceptionObject naming the file. */
class ModelFileParser
{
public:
  ModelFileParser(const std::string & text, const std::string & source)
      : m_Text(text)
      , m_Source(source)
      , m_Limit(1100 * static_cast<std::uint64_t>(text.size()) + 65536) // zlib expands at most about 1032 times
  {}

  ModelType::Pointer
  Read();

private:
  // The steps of Read(), in order.
  const XMLElement &
  CheckHeader(const XMLElement & root, const XMLElement & polyData);
  bool
  ReadGroups(ModelType & model, const XMLElement & fieldData, const XMLElement & piece, int fileVersion);
  void
  ReadMasses(ModelType & model, const XMLElement & piece);
  void
  ReadProfiles(ModelType & model, const XMLElement & fieldData, const XMLElement & pointData, int fileVersion);
  void
  ReadPlacementAndQuality(ModelType &        model,
                          const XMLElement & fieldData,
                          const XMLElement & pointData,
                          int                fileVersion);
  void
  ReadSpringsAndFaces(ModelType & model, const XMLElement & piece, std::uint64_t springs, std::uint64_t faces);
  void
  ReadContacts(ModelType & model, const XMLElement & fieldData);

  /** A file that smsm did not write in this form. */
  [[noreturn]] void
  Refuse(const std::string & what) const
  {
    itkGenericExceptionMacro("Cannot read model file '"
                             << m_Source << "': " << what
                             << "; model files are read only as smsm writes them (Documentation/ModelFileFormat.md): "
                                "write it with 'smsm generate' or itk::StableMassSpringModelFileWriter.");
  }
  /** A file in the form smsm writes whose content is damaged. */
  [[noreturn]] void
  Corrupt(const std::string & what) const
  {
    itkGenericExceptionMacro("Cannot read model file '" << m_Source << "': " << what
                                                        << "; the file is corrupt: write it again with smsm.");
  }

  // XML syntax: elements with double-quoted attributes and text; no comments, declarations or entities.
  XMLElement
  ParseDocument();
  void
  ParseElement(XMLElement & element, const std::string & parent);
  std::string
  ParseName();
  void
  SkipSpace()
  {
    while (m_Position < m_Text.size() && IsXMLSpace(m_Text[m_Position]))
    {
      ++m_Position;
    }
  }
  [[noreturn]] void
  Malformed(const std::string & what) const
  {
    itkGenericExceptionMacro("Cannot read model file '" << m_Source << "': its XML is not as smsm writes it at byte "
                                                        << m_Position << " (" << what
                                                        << "); the file is corrupt, or was edited or written by "
                                                           "another program: write it again with smsm.");
  }

  // Arrays.
  std::uint64_t
  Count(const XMLElement & element, const char * attribute) const;
  const XMLElement &
  Required(const XMLElement & parent, const char * name) const;
  const XMLElement *
  FindArray(const XMLElement & container, const std::string & name) const;
  std::vector<unsigned char>
  Decode(const XMLElement & array, std::uint64_t expectedBytes, std::uint64_t maximumBytes = 0) const;
  std::vector<double>
  Numbers(const XMLElement & container,
          const char *       name,
          const ArrayType &  type,
          std::uint64_t      tuples,
          unsigned int       components = 1) const;
  std::vector<std::string>
  Strings(const XMLElement & container, const char * name, std::uint64_t tuples) const;
  std::vector<double>
  Cells(const XMLElement & piece, const char * block, std::uint64_t cells, std::uint64_t size) const;
  /** The placement image stored under prefix (Geometry, Image, Mask), empty when the file has none. */
  ModelType::PlacementImage
  ReadPlacement(const XMLElement & fieldData, const std::string & prefix, int fileVersion, int firstVersion) const;

  const std::string & m_Text;
  const std::string & m_Source;
  const std::uint64_t m_Limit;
  std::size_t         m_Position{ 0 };
  std::size_t         m_HeaderBytes{ 4 };
  bool                m_BigEndian{ false };
};

XMLElement
ModelFileParser::ParseDocument()
{
  if (m_Text.compare(0, 5, "<?xml") == 0)
  {
    const auto end = m_Text.find("?>");
    if (end == std::string::npos)
    {
      Malformed("the XML declaration does not end");
    }
    m_Position = end + 2;
  }
  SkipSpace();
  if (m_Text.compare(m_Position, 2, "<!") == 0)
  {
    Malformed("a comment or document type declaration");
  }
  XMLElement root;
  ParseElement(root, "");
  SkipSpace();
  if (m_Position != m_Text.size())
  {
    Malformed("text after the end of <" + root.name + ">");
  }
  return root;
}

std::string
ModelFileParser::ParseName()
{
  const std::size_t start = m_Position;
  while (m_Position < m_Text.size() && m_Position - start < 64 && IsNameCharacter(m_Text[m_Position]))
  {
    ++m_Position;
  }
  if (m_Position == start)
  {
    Malformed("a name was expected");
  }
  return m_Text.substr(start, m_Position - start);
}

void
ModelFileParser::ParseElement(XMLElement & element, const std::string & parent)
{
  if (m_Position >= m_Text.size() || m_Text[m_Position] != '<')
  {
    Malformed("an element was expected");
  }
  ++m_Position;
  element.name = ParseName();
  // Only the elements a model file has, so the nesting is bounded too.
  const auto & allowed = AllowedChildren().at(parent.empty() ? std::string("VTKFile") : parent);
  if (parent.empty() ? element.name != "VTKFile"
                     : std::find(allowed.begin(), allowed.end(), element.name) == allowed.end())
  {
    Refuse(parent.empty() ? "its top element is <" + element.name + ">, not <VTKFile>"
                          : "the element <" + element.name + "> in <" + parent + "> is not part of a model file");
  }
  for (;;)
  {
    const std::size_t before = m_Position;
    SkipSpace();
    if (m_Text.compare(m_Position, 2, "/>") == 0)
    {
      m_Position += 2;
      return;
    }
    if (m_Position < m_Text.size() && m_Text[m_Position] == '>')
    {
      ++m_Position;
      break;
    }
    if (m_Position == before)
    {
      Malformed("a blank, '>' or '/>' was expected in <" + element.name + ">");
    }
    const std::string key = ParseName();
    if (m_Text.compare(m_Position, 2, "=\"") != 0)
    {
      Malformed("the attribute " + key + " has no =\"value\"");
    }
    m_Position += 2;
    const auto end = m_Text.find_first_of("\"<&", m_Position);
    if (end == std::string::npos || m_Text[end] != '"')
    {
      Malformed("the value of the attribute " + key + " does not end in '\"' before any '<' or '&'");
    }
    if (!element.attributes.emplace(key, m_Text.substr(m_Position, end - m_Position)).second)
    {
      Malformed("the attribute " + key + " is given twice");
    }
    m_Position = end + 1;
  }
  std::set<std::string> seen;
  for (;;)
  {
    const auto next = m_Text.find_first_of("<&", m_Position);
    if (next == std::string::npos || m_Text[next] == '&')
    {
      m_Position = next == std::string::npos ? m_Text.size() : next;
      Malformed(next == std::string::npos ? "the file ends inside <" + element.name + ">"
                                          : std::string("an entity reference"));
    }
    element.text.append(m_Text, m_Position, next - m_Position);
    m_Position = next;
    if (m_Text.compare(m_Position, 2, "</") == 0)
    {
      m_Position += 2;
      if (ParseName() != element.name)
      {
        Malformed("the end tag does not match <" + element.name + ">");
      }
      SkipSpace();
      if (m_Position >= m_Text.size() || m_Text[m_Position] != '>')
      {
        Malformed("the end tag of <" + element.name + "> does not end in '>'");
      }
      ++m_Position;
      return;
    }
    if (m_Text.compare(m_Position, 2, "<!") == 0 || m_Text.compare(m_Position, 2, "<?") == 0)
    {
      Malformed("a comment, declaration or processing instruction inside <" + element.name + ">");
    }
    element.children.emplace_back();
    XMLElement & child = element.children.back();
    ParseElement(child, element.name);
    // One of each element, and arrays with names unique in their container.
    const bool          array = child.name == "DataArray" || child.name == "Array";
    const std::string * arrayName = child.Attribute("Name");
    if (array && arrayName == nullptr)
    {
      Refuse("an array in <" + element.name + "> has no Name");
    }
    if (child.name != "InformationKey" && child.name != "Value" && !seen.insert(array ? *arrayName : child.name).second)
    {
      Refuse(array ? "two arrays in <" + element.name + "> are named '" + *arrayName + "'"
                   : "it has more than one <" + child.name + "> in <" + element.name + ">");
    }
  }
}

std::uint64_t
ModelFileParser::Count(const XMLElement & element, const char * attribute) const
{
  const std::string * text = element.Attribute(attribute);
  if (text == nullptr)
  {
    Refuse("<" + element.name + "> has no " + attribute);
  }
  std::uint64_t value = 0;
  bool          whole = !text->empty();
  for (const char c : *text)
  {
    whole = whole && c >= '0' && c <= '9' && value <= m_Limit;
    value = whole ? 10 * value + static_cast<std::uint64_t>(c - '0') : 0;
  }
  if (!whole || value > m_Limit)
  {
    Corrupt("<" + element.name + "> declares " + attribute + "=\"" + text->substr(0, 30) +
            "\", not a whole number that a file of this size can hold");
  }
  return value;
}

const XMLElement &
ModelFileParser::Required(const XMLElement & parent, const char * name) const
{
  for (const XMLElement & child : parent.children)
  {
    if (child.name == name)
    {
      return child;
    }
  }
  Refuse("<" + parent.name + "> has no <" + name + ">");
}

const XMLElement *
ModelFileParser::FindArray(const XMLElement & container, const std::string & name) const
{
  for (const XMLElement & child : container.children)
  {
    const std::string * childName = child.Attribute("Name");
    if (childName != nullptr && *childName == name)
    {
      return &child;
    }
  }
  return nullptr;
}

/** The bytes of an inline binary array: base64 of a header of header_type words (block count, block size, last
 * block's size, each block's compressed size), then base64 of the zlib blocks. `expectedBytes` is the size the
 * array must have, or 0 to take what the header declares, up to `maximumBytes` (string arrays).
 *
 * Memory follows the data, not the header: a block may not declare more bytes than zlib can inflate from its
 * compressed size (about 1032 times), and the output grows only as zlib produces it, so a header that declares
 * far more than its blocks hold fails before it costs memory. */
std::vector<unsigned char>
ModelFileParser::Decode(const XMLElement & array, std::uint64_t expectedBytes, std::uint64_t maximumBytes) const
{
  const std::string   name = *array.Attribute("Name");
  const std::string * format = array.Attribute("format");
  if (format == nullptr || *format != "binary")
  {
    Refuse("the array '" + name + "' is stored as format=\"" + (format ? *format : std::string()) +
           "\", not as format=\"binary\"");
  }
  const std::size_t first = array.text.find_first_not_of(" \t\r\n");
  const std::size_t last = array.text.find_last_not_of(" \t\r\n");
  const char *      text = first == std::string::npos ? "" : array.text.data() + first;
  const std::size_t size = first == std::string::npos ? 0 : last + 1 - first;
  const std::size_t hb = m_HeaderBytes;
  auto              word = [this, hb](const unsigned char * p) {
    std::uint64_t v = 0;
    for (std::size_t b = 0; b < hb; ++b)
    {
      v = (v << 8) | p[m_BigEndian ? b : hb - 1 - b];
    }
    return v;
  };
  std::vector<unsigned char> header;
  if (size < 4 * hb || !DecodeBase64(text, 4 * hb, header))
  {
    Corrupt("the data of the array '" + name + "' does not start with a base64 compression header");
  }
  const std::uint64_t blocks = word(header.data());
  const std::uint64_t blockSize = word(header.data() + hb);
  const std::uint64_t lastSize = word(header.data() + 2 * hb);
  if (blocks > size / hb || (blocks > 0 && (blockSize == 0 || blockSize > m_Limit || lastSize > blockSize ||
                                            blocks - 1 > (m_Limit - blockSize) / blockSize)))
  {
    Corrupt("the compression header of the array '" + name + "' declares more data than a file of this size holds");
  }
  const std::uint64_t total = blocks == 0 ? 0 : (blocks - 1) * blockSize + (lastSize != 0 ? lastSize : blockSize);
  if (expectedBytes != 0 && total != expectedBytes)
  {
    Corrupt("the array '" + name + "' holds " + std::to_string(total) + " bytes, not the " +
            std::to_string(expectedBytes) + " its size needs");
  }
  if (expectedBytes == 0 && maximumBytes != 0 && total > maximumBytes)
  {
    Corrupt("the array '" + name + "' declares " + std::to_string(total) + " bytes, more than the " +
            std::to_string(maximumBytes) + " its values can need");
  }
  const std::size_t          headerCharacters = 4 * (((3 + blocks) * hb + 2) / 3);
  std::vector<unsigned char> packed;
  if (headerCharacters > size || !DecodeBase64(text, headerCharacters, header) ||
      !DecodeBase64(text + headerCharacters, size - headerCharacters, packed))
  {
    Corrupt("the data of the array '" + name + "' is not base64 as smsm writes it");
  }
  std::uint64_t packedTotal = 0;
  for (std::uint64_t b = 0; b < blocks; ++b)
  {
    packedTotal += word(header.data() + (3 + b) * hb);
  }
  if (packedTotal != packed.size())
  {
    Corrupt("the compressed blocks of the array '" + name + "' do not fill its data");
  }
  // zlib's deflate expands at most 1032 times (a run of zeros); its stream adds a few bytes.
  for (std::uint64_t b = 0; b < blocks; ++b)
  {
    const std::uint64_t packedSize = word(header.data() + (3 + b) * hb);
    const std::uint64_t blockBytes = b + 1 == blocks && lastSize != 0 ? lastSize : blockSize;
    if (blockBytes > 1032 * packedSize + 64)
    {
      Corrupt("block " + std::to_string(b) + " of the array '" + name + "' declares " + std::to_string(blockBytes) +
              " bytes, more than its " + std::to_string(packedSize) + " compressed bytes can hold");
    }
  }
  std::vector<unsigned char> data;
  std::size_t                in = 0;
  for (std::uint64_t b = 0; b < blocks; ++b)
  {
    const std::uint64_t packedSize = word(header.data() + (3 + b) * hb);
    const std::uint64_t blockBytes = b + 1 == blocks && lastSize != 0 ? lastSize : blockSize;
    const std::size_t   start = data.size();
    z_stream            stream{};
    bool                ok = ::inflateInit(&stream) == Z_OK;
    stream.next_in = const_cast<Bytef *>(packed.data() + in);
    stream.avail_in = static_cast<uInt>(packedSize);
    int status = Z_OK;
    while (ok && status == Z_OK)
    {
      // Grow by at most 1 MiB at a time, never past the block's declared size.
      const std::size_t produced = data.size() - start;
      const std::size_t chunk = static_cast<std::size_t>(std::min<std::uint64_t>(blockBytes - produced, 1u << 20));
      if (chunk == 0)
      {
        unsigned char probe = 0;
        stream.next_out = &probe;
        stream.avail_out = 1;
        status = ::inflate(&stream, Z_FINISH);
        ok = status == Z_STREAM_END && stream.avail_out == 1;
        break;
      }
      data.resize(start + produced + chunk);
      stream.next_out = data.data() + start + produced;
      stream.avail_out = static_cast<uInt>(chunk);
      status = ::inflate(&stream, Z_NO_FLUSH);
      data.resize(start + produced + (chunk - stream.avail_out));
      ok = status == Z_OK || status == Z_STREAM_END;
    }
    ::inflateEnd(&stream);
    if (!ok || data.size() - start != blockBytes)
    {
      Corrupt("block " + std::to_string(b) + " of the array '" + name + "' does not decompress");
    }
    in += static_cast<std::size_t>(packedSize);
  }
  return data;
}

std::vector<double>
ModelFileParser::Numbers(const XMLElement & container,
                         const char *       name,
                         const ArrayType &  type,
                         std::uint64_t      tuples,
                         unsigned int       components) const
{
  const XMLElement * array = FindArray(container, name);
  if (array == nullptr)
  {
    Corrupt("<" + container.name + "> has no array '" + name + "'");
  }
  const std::string * arrayType = array->Attribute("type");
  const std::string * arrayComponents = array->Attribute("NumberOfComponents");
  if (array->name != "DataArray" || arrayType == nullptr || *arrayType != type.name ||
      (arrayComponents != nullptr ? *arrayComponents != std::to_string(components) : components != 1))
  {
    Refuse("the array '" + std::string(name) + "' is not a <DataArray> of type " + type.name + " with " +
           std::to_string(components) + " components");
  }
  const std::uint64_t values = tuples * components;
  if (values > m_Limit)
  {
    Corrupt("the array '" + std::string(name) + "' is declared larger than a file of this size can hold");
  }
  if (container.name == "FieldData" && Count(*array, "NumberOfTuples") != tuples)
  {
    Corrupt("the array '" + std::string(name) + "' has " + *array->Attribute("NumberOfTuples") + " values, not " +
            std::to_string(tuples));
  }
  const std::vector<unsigned char> bytes = Decode(*array, values * type.bytes);
  std::vector<double>              result(static_cast<std::size_t>(values));
  for (std::size_t i = 0; i < result.size(); ++i)
  {
    std::uint64_t raw = 0;
    for (std::size_t b = 0; b < type.bytes; ++b)
    {
      raw = (raw << 8) | bytes[i * type.bytes + (m_BigEndian ? b : type.bytes - 1 - b)];
    }
    if (type.isFloat)
    {
      double value = 0.0;
      std::memcpy(&value, &raw, sizeof(value));
      result[i] = value;
    }
    else if (type.isSigned && type.bytes == 8)
    {
      result[i] = static_cast<double>(static_cast<std::int64_t>(raw));
    }
    else if (type.isSigned)
    {
      result[i] = static_cast<double>(static_cast<std::int32_t>(static_cast<std::uint32_t>(raw)));
    }
    else
    {
      result[i] = static_cast<double>(raw);
    }
  }
  return result;
}

std::vector<std::string>
ModelFileParser::Strings(const XMLElement & container, const char * name, std::uint64_t tuples) const
{
  const XMLElement * array = FindArray(container, name);
  if (array == nullptr)
  {
    Corrupt("<" + container.name + "> has no array '" + name + "'");
  }
  const std::string * arrayType = array->Attribute("type");
  if (array->name != "Array" || arrayType == nullptr || *arrayType != "String")
  {
    Refuse("the array '" + std::string(name) + "' is not an <Array> of type String");
  }
  if (Count(*array, "NumberOfTuples") != tuples)
  {
    Corrupt("the array '" + std::string(name) + "' has " + *array->Attribute("NumberOfTuples") + " values, not " +
            std::to_string(tuples));
  }
  // A string of the model (a group name, an encoded parameter map, a torsion frame) is at most 64 KiB.
  const std::vector<unsigned char> bytes = Decode(*array, 0, (tuples + 1) * MaximumStringBytes);
  std::vector<std::string>         strings;
  std::string                      current;
  for (const unsigned char c : bytes)
  {
    if (c == 0)
    {
      strings.push_back(current);
      current.clear();
    }
    else
    {
      current += static_cast<char>(c);
    }
  }
  if (!current.empty() || strings.size() != tuples)
  {
    Corrupt("the string array '" + std::string(name) + "' does not hold " + std::to_string(tuples) +
            " NUL-terminated strings");
  }
  return strings;
}

/** The connectivity of a cell block whose cells all have `size` points (offsets size, 2 size, ...). */
std::vector<double>
ModelFileParser::Cells(const XMLElement & piece, const char * block, std::uint64_t cells, std::uint64_t size) const
{
  const XMLElement &        element = Required(piece, block);
  const std::vector<double> offsets = Numbers(element, "offsets", Int64, cells);
  for (std::size_t c = 0; c < offsets.size(); ++c)
  {
    if (offsets[c] != static_cast<double>((c + 1) * size))
    {
      Corrupt(std::string("a cell of <") + block + "> does not have " + std::to_string(size) + " points");
    }
  }
  return Numbers(element, "connectivity", Int64, cells * size);
}

/** A whole field data value (a format version, a group kind or label). */
int
ToInt(double value)
{
  return value >= -2147483648.0 && value <= 2147483647.0 ? static_cast<int>(value) : 0;
}

ModelType::PlacementImage
ModelFileParser::ReadPlacement(const XMLElement &  fieldData,
                               const std::string & prefix,
                               int                 fileVersion,
                               int                 firstVersion) const
{
  ModelType::PlacementImage placement;
  const std::string         geometryName = prefix + "Geometry";
  const std::string         imageName = prefix + "Image";
  const std::string         maskName = prefix + "Mask";
  if (FindArray(fieldData, geometryName) == nullptr)
  {
    if (FindArray(fieldData, imageName) != nullptr || FindArray(fieldData, maskName) != nullptr)
    {
      Corrupt("it has " + imageName + " or " + maskName + " but no " + geometryName);
    }
    return placement;
  }
  if (fileVersion < firstVersion)
  {
    Corrupt("it has " + geometryName + ", which a version-" + std::to_string(fileVersion) + " file never has");
  }
  const auto g = Numbers(fieldData, geometryName.c_str(), Float64, 21);
  for (unsigned int d = 0; d < 3; ++d)
  {
    if (!(g[d] >= 2.0 && g[d] <= 1024.0 && g[d] == std::floor(g[d])))
    {
      Corrupt("its " + geometryName + " has a size of " + std::to_string(g[d]) + " voxels along axis " +
              std::to_string(d) + " (a whole number 2-1024)");
    }
    placement.size[d] = static_cast<std::uint32_t>(g[d]);
    placement.origin[d] = g[3 + d];
    placement.spacing[d] = g[6 + d];
    for (unsigned int e = 0; e < 3; ++e)
    {
      placement.direction[d][e] = g[9 + 3 * d + e];
    }
  }
  const double offset = g[18];
  const double scale = g[19];
  if (!std::isfinite(offset) || !(scale > 0.0) || !std::isfinite(scale) || (g[20] != 0.0 && g[20] != 1.0))
  {
    Corrupt("its " + geometryName + " has an intensity offset " + std::to_string(offset) + ", scale " +
            std::to_string(scale) + " and source flag " + std::to_string(g[20]) + " (finite, positive, 0 or 1)");
  }
  placement.fromMask = g[20] == 1.0;
  const std::uint64_t voxels = placement.GetNumberOfVoxels();
  if (voxels > MaximumPlacementVoxels)
  {
    Corrupt("its " + geometryName + " gives " + std::to_string(placement.size[0]) + " x " +
            std::to_string(placement.size[1]) + " x " + std::to_string(placement.size[2]) + " voxels, more than the " +
            std::to_string(MaximumPlacementVoxels) + " a model's placement image can need");
  }
  const auto intensities = Numbers(fieldData, imageName.c_str(), UInt16, voxels);
  const auto mask = Numbers(fieldData, maskName.c_str(), UInt8, voxels);
  placement.intensities.resize(static_cast<std::size_t>(voxels));
  placement.mask.resize(static_cast<std::size_t>(voxels));
  for (std::size_t i = 0; i < placement.intensities.size(); ++i)
  {
    placement.intensities[i] = static_cast<float>(offset + scale * intensities[i]);
    placement.mask[i] = static_cast<std::uint8_t>(mask[i]);
  }
  return placement;
}

/** The <VTKFile> element's declarations checked; the FieldData that holds the model's arrays. */
const XMLElement &
ModelFileParser::CheckHeader(const XMLElement & root, const XMLElement & polyData)
{
  const XMLElement * fieldData = nullptr;
  for (const XMLElement & child : polyData.children)
  {
    fieldData = child.name == "FieldData" ? &child : fieldData;
  }
  if (fieldData == nullptr || FindArray(*fieldData, VersionArray) == nullptr)
  {
    itkGenericExceptionMacro("Cannot read model file '"
                             << m_Source
                             << "': it is a VTK PolyData file, but not a Stable Mass-Spring Model (it has no "
                                "SMSMFormatVersion field); make models with 'smsm generate'.");
  }
  const std::string * type = root.Attribute("type");
  const std::string * order = root.Attribute("byte_order");
  const std::string * header = root.Attribute("header_type");
  const std::string * compressor = root.Attribute("compressor");
  if (type == nullptr || *type != "PolyData")
  {
    Refuse("it is a VTK XML file, but not PolyData (.vtp)");
  }
  if (order == nullptr || (*order != "LittleEndian" && *order != "BigEndian") || header == nullptr ||
      (*header != "UInt32" && *header != "UInt64") || compressor == nullptr || *compressor != "vtkZLibDataCompressor")
  {
    Refuse("its <VTKFile> does not declare byte_order (LittleEndian or BigEndian), header_type (UInt32 or UInt64) "
           "and compressor=\"vtkZLibDataCompressor\"");
  }
  m_BigEndian = *order == "BigEndian";
  m_HeaderBytes = *header == "UInt64" ? 8 : 4;
  return *fieldData;
}

/** Sensor groups, torsion frame and generation parameters; true for a model of several structures. Every group has
 * masses, so there are no more groups than masses. */
bool
ModelFileParser::ReadGroups(ModelType & model, const XMLElement & fieldData, const XMLElement & piece, int fileVersion)
{
  const std::uint64_t nm = Count(piece, "NumberOfPoints");
  const XMLElement *  names = FindArray(fieldData, "SMSMGroupNames");
  const std::uint64_t ng = names ? Count(*names, "NumberOfTuples") : 0;
  if (ng > std::max<std::uint64_t>(nm, 1))
  {
    Corrupt("it declares " + std::to_string(ng) + " sensor groups for " + std::to_string(nm) + " masses");
  }
  const auto groupNames = Strings(fieldData, "SMSMGroupNames", ng);
  const auto groupKinds = Numbers(fieldData, "SMSMGroupKinds", Int32, ng);
  const auto groupLabels = Numbers(fieldData, "SMSMGroupLabels", Int32, ng);
  const auto groupParameters = Strings(fieldData, "SMSMGroupParameters", ng);
  // Format version 5: the structure of each group and the contacts, in a model of several structures.
  const bool structures = FindArray(fieldData, "SMSMGroupStructures") != nullptr;
  if (structures != (FindArray(fieldData, "SMSMContacts") != nullptr))
  {
    Corrupt("it has one of SMSMGroupStructures and SMSMContacts without the other");
  }
  if (structures && fileVersion < 5)
  {
    Corrupt("it has several structures (SMSMGroupStructures), which a version-" + std::to_string(fileVersion) +
            " file never has");
  }
  const auto groupStructures = structures ? Numbers(fieldData, "SMSMGroupStructures", Int32, ng)
                                          : std::vector<double>(static_cast<std::size_t>(ng), 0.0);
  for (std::size_t g = 0; g < ng; ++g)
  {
    ModelType::SensorGroup sg;
    sg.name = groupNames[g];
    if (groupKinds[g] != 0.0 && groupKinds[g] != 1.0)
    {
      Corrupt("sensor group " + std::to_string(g) + " has an unknown kind " + std::to_string(groupKinds[g]));
    }
    sg.kind = static_cast<ModelType::GroupKind>(ToInt(groupKinds[g]));
    sg.sourceLabel = ToInt(groupLabels[g]);
    sg.parameters = DecodeParameters(groupParameters[g]);
    sg.structure = ToInt(groupStructures[g]);
    if (structures && sg.structure == 0)
    {
      Corrupt("sensor group " + std::to_string(g) + " belongs to structure 0 in a model of several structures");
    }
    model.AddGroup(sg);
  }
  if (FindArray(fieldData, "SMSMTorsionFrame") != nullptr)
  {
    try
    {
      model.SetTorsionFrame(TorsionFrameFromString(Strings(fieldData, "SMSMTorsionFrame", 1)[0]));
    }
    catch (const ExceptionObject & e)
    {
      Corrupt(e.GetDescription());
    }
  }
  if (FindArray(fieldData, "SMSMGenerationParameters") != nullptr)
  {
    model.SetGenerationParameters(DecodeParameters(Strings(fieldData, "SMSMGenerationParameters", 1)[0]));
  }
  return structures;
}

/** Masses: the points and their arrays. */
void
ModelFileParser::ReadMasses(ModelType & model, const XMLElement & piece)
{
  const std::uint64_t nm = Count(piece, "NumberOfPoints");
  const std::uint64_t ng = model.GetNumberOfGroups();
  if (Count(piece, "NumberOfVerts") != nm || Count(piece, "NumberOfStrips") != 0)
  {
    Refuse("its <Piece> does not have one vertex per point and no strips");
  }
  const XMLElement & pd = Required(piece, "PointData");
  const auto         points = Numbers(Required(piece, "Points"), "Points", Float64, nm, 3);
  const auto         massValue = Numbers(pd, "Mass", Float64, nm);
  const auto         fixed = Numbers(pd, "Fixed", UInt8, nm);
  const auto         group = Numbers(pd, "SensorGroup", Int32, nm);
  const auto         kind = Numbers(pd, "SensorKind", UInt8, nm);
  const auto         target = Numbers(pd, "TargetIntensity", Float64, nm);
  const auto         tolerance = Numbers(pd, "IntensityTolerance", Float64, nm);
  const auto         polarity = Numbers(pd, "Polarity", Int32, nm);
  const auto         normals = Numbers(pd, "Normals", Float64, nm, 3);
  const auto         verts = Cells(piece, "Verts", nm, 1);
  auto &             masses = model.GetMasses();
  masses.resize(static_cast<std::size_t>(nm));
  for (std::size_t i = 0; i < masses.size(); ++i)
  {
    ModelType::Mass & m = masses[i];
    if (verts[i] != static_cast<double>(i))
    {
      Corrupt("vertex " + std::to_string(i) + " is not mass " + std::to_string(i));
    }
    if (!(group[i] >= 0.0) || group[i] >= static_cast<double>(ng))
    {
      Corrupt("mass " + std::to_string(i) + " belongs to sensor group " + std::to_string(ToInt(group[i])) +
              ", which does not exist (the file has " + std::to_string(ng) + " groups)");
    }
    if (kind[i] > 1.0)
    {
      Corrupt("mass " + std::to_string(i) + " has an unknown sensor kind " + std::to_string(ToInt(kind[i])));
    }
    if (polarity[i] != 1.0 && polarity[i] != -1.0 && polarity[i] != 0.0)
    {
      Corrupt("mass " + std::to_string(i) + " has the polarity " + std::to_string(ToInt(polarity[i])) +
              "; a contour polarity is +1 (object brighter than its outside) or -1 (darker)");
    }
    for (unsigned int d = 0; d < 3; ++d)
    {
      m.position[d] = points[3 * i + d];
      m.normal[d] = normals[3 * i + d];
    }
    m.mass = massValue[i];
    m.fixed = fixed[i] != 0.0;
    m.group = static_cast<ModelType::GroupIndexType>(group[i]);
    m.sensorKind = static_cast<ModelType::SensorKind>(static_cast<int>(kind[i]));
    m.targetIntensity = target[i];
    m.intensityTolerance = tolerance[i];
    m.polarity = static_cast<int>(polarity[i]);
  }
}

/** Format version 2: the contour sensors' learned profiles (optional). */
void
ModelFileParser::ReadProfiles(ModelType & model, const XMLElement & fieldData, const XMLElement & pd, int fileVersion)
{
  const std::uint64_t nm = model.GetNumberOfMasses();
  if (FindArray(fieldData, "SMSMProfileSettings") == nullptr)
  {
    return;
  }
  if (fileVersion < 2)
  {
    Corrupt("it has profile settings (SMSMProfileSettings), which a version-" + std::to_string(fileVersion) +
            " file never has");
  }
  const auto                 values = Numbers(fieldData, "SMSMProfileSettings", Float64, 5);
  ModelType::ProfileSettings settings;
  settings.step = values[0];
  settings.sigma = values[1];
  settings.intensityScale = values[4];
  if (!(values[2] >= 1.0 && values[2] <= 32.0 && values[2] == std::floor(values[2])) ||
      !(values[3] >= 1.0 && values[3] <= 4.0 && values[3] == std::floor(values[3])))
  {
    Corrupt("its profile settings give a half length of " + std::to_string(values[2]) + " and " +
            std::to_string(values[3]) + " levels (whole numbers 1-32 and 1-4)");
  }
  settings.halfLength = static_cast<unsigned int>(values[2]);
  settings.levels = static_cast<unsigned int>(values[3]);
  try
  {
    model.SetProfileSettings(settings);
  }
  catch (const ExceptionObject & e)
  {
    Corrupt(e.GetDescription());
  }
  const unsigned int components = settings.Width() * settings.levels;
  const auto         profile = Numbers(pd, "ContourProfile", Float64, nm, components);
  const auto         hasProfile = Numbers(pd, "HasContourProfile", UInt8, nm);
  for (std::size_t i = 0; i < nm; ++i)
  {
    if (hasProfile[i] == 0.0)
    {
      continue;
    }
    std::vector<float> & profileValues = model.GetMasses()[i].profile;
    profileValues.resize(components);
    for (unsigned int c = 0; c < components; ++c)
    {
      const double v = profile[i * components + c];
      if (!std::isfinite(v))
      {
        Corrupt("the contour profile of mass " + std::to_string(i) + " has a non-finite value");
      }
      profileValues[c] = static_cast<float>(v);
    }
  }
}

/** Format version 3: the compact sample copy for automatic placement (optional); version 4: its wide copy and the
 * per-mass quality. */
void
ModelFileParser::ReadPlacementAndQuality(ModelType &        model,
                                         const XMLElement & fieldData,
                                         const XMLElement & pd,
                                         int                fileVersion)
{
  const std::uint64_t       nm = model.GetNumberOfMasses();
  ModelType::PlacementImage placement = ReadPlacement(fieldData, "SMSMPlacement", fileVersion, 3);
  ModelType::PlacementImage context = ReadPlacement(fieldData, "SMSMPlacementContext", fileVersion, 4);
  if (placement.IsEmpty() && !context.IsEmpty())
  {
    Corrupt("it has a placement context (SMSMPlacementContextGeometry) but no placement image");
  }
  try
  {
    model.SetPlacementImage(placement);
    model.SetPlacementContext(context);
  }
  catch (const ExceptionObject & e)
  {
    Corrupt(e.GetDescription());
  }
  if (FindArray(pd, "Quality") != nullptr)
  {
    if (fileVersion < 4)
    {
      Corrupt("it has a per-mass quality (Quality), which a version-" + std::to_string(fileVersion) +
              " file never has");
    }
    const auto         values = Numbers(pd, "Quality", Float64, nm);
    std::vector<float> quality(values.size());
    for (std::size_t i = 0; i < values.size(); ++i)
    {
      if (!(values[i] >= 0.0 && values[i] <= 1.0))
      {
        Corrupt("mass " + std::to_string(i) + " has the quality " + std::to_string(values[i]) + " (0 to 1)");
      }
      quality[i] = static_cast<float>(values[i]);
    }
    model.SetMassQuality(quality);
  }
}

/** Springs (lines) and faces (triangles); cell data covers the vertices, then the lines, then the triangles. */
void
ModelFileParser::ReadSpringsAndFaces(ModelType & model, const XMLElement & piece, std::uint64_t ns, std::uint64_t nf)
{
  const std::uint64_t nm = Count(piece, "NumberOfPoints");
  const XMLElement &  cd = Required(piece, "CellData");
  const std::uint64_t nc = nm + ns + nf;
  const auto          restLength = Numbers(cd, "RestLength", Float64, nc);
  const auto          restDirection = Numbers(cd, "RestDirection", Float64, nc, 3);
  const auto          stiffness = Numbers(cd, "Stiffness", Float64, nc);
  const auto          lines = Cells(piece, "Lines", ns, 2);
  const auto          polys = Cells(piece, "Polys", nf, 3);
  auto massIndex = [&](const std::vector<double> & ids, std::size_t k, const char * what, std::size_t index) {
    if (!(ids[k] >= 0.0) || ids[k] >= static_cast<double>(nm))
    {
      Corrupt(std::string(what) + " " + std::to_string(index) + " references mass " +
              std::to_string(static_cast<long long>(std::max(-1.0, std::min(ids[k], 1e18)))) +
              ", which does not exist (the file has " + std::to_string(nm) + " masses)");
    }
    return static_cast<ModelType::MassIndexType>(ids[k]);
  };
  auto & springs = model.GetSprings();
  springs.resize(static_cast<std::size_t>(ns));
  for (std::size_t s = 0; s < springs.size(); ++s)
  {
    ModelType::Spring & spring = springs[s];
    spring.first = massIndex(lines, 2 * s, "spring", s);
    spring.second = massIndex(lines, 2 * s + 1, "spring", s);
    const std::size_t c = static_cast<std::size_t>(nm) + s;
    spring.restLength = restLength[c];
    for (unsigned int d = 0; d < 3; ++d)
    {
      spring.restDirection[d] = restDirection[3 * c + d];
    }
    spring.stiffness = stiffness[c];
  }
  auto & faces = model.GetFaces();
  faces.resize(static_cast<std::size_t>(nf));
  for (std::size_t f = 0; f < faces.size(); ++f)
  {
    faces[f] = ModelType::Face{ massIndex(polys, 3 * f, "face", f),
                                massIndex(polys, 3 * f + 1, "face", f),
                                massIndex(polys, 3 * f + 2, "face", f) };
  }
}

/** Format version 5: the contacts of a model of several structures. One contact per surface mass and neighbouring
 * structure: at most 26 (the voxel's neighbours) per mass. */
void
ModelFileParser::ReadContacts(ModelType & model, const XMLElement & fieldData)
{
  const std::uint64_t nm = model.GetNumberOfMasses();
  const XMLElement *  contactArray = FindArray(fieldData, "SMSMContacts");
  const std::uint64_t nk = Count(*contactArray, "NumberOfTuples");
  if (nk > 26 * nm)
  {
    Corrupt("it declares " + std::to_string(nk) + " contacts for " + std::to_string(nm) + " masses");
  }
  const auto                      values = Numbers(fieldData, "SMSMContacts", Int32, nk, 2);
  std::vector<ModelType::Contact> contacts(static_cast<std::size_t>(nk));
  for (std::size_t c = 0; c < contacts.size(); ++c)
  {
    if (values[2 * c] < 0.0 || values[2 * c + 1] < 0.0)
    {
      Corrupt("contact " + std::to_string(c) + " has a negative mass index");
    }
    contacts[c] = { static_cast<ModelType::MassIndexType>(values[2 * c]),
                    static_cast<ModelType::MassIndexType>(values[2 * c + 1]) };
  }
  model.SetContacts(contacts);
}

ModelType::Pointer
ModelFileParser::Read()
{
  const XMLElement          root = ParseDocument();
  const XMLElement &        polyData = Required(root, "PolyData");
  const XMLElement &        fieldData = this->CheckHeader(root, polyData);
  const std::vector<double> version = Numbers(fieldData, VersionArray, Int32, 1);
  const int                 fileVersion = ToInt(version[0]);
  if (fileVersion > StableMassSpringModelFileReader::FormatVersion || fileVersion < 1)
  {
    itkGenericExceptionMacro("Cannot read model file '" << m_Source << "': its format version is " << version[0]
                                                        << ", but this program reads versions 1 to "
                                                        << StableMassSpringModelFileReader::FormatVersion
                                                        << "; update the StableMassSpringModels module.");
  }
  auto                model = ModelType::New();
  const XMLElement &  piece = Required(polyData, "Piece");
  const bool          structures = this->ReadGroups(*model, fieldData, piece, fileVersion);
  const std::uint64_t springs = Count(piece, "NumberOfLines");
  const std::uint64_t faces = Count(piece, "NumberOfPolys");
  this->ReadMasses(*model, piece);
  const XMLElement & pointData = Required(piece, "PointData");
  this->ReadProfiles(*model, fieldData, pointData, fileVersion);
  this->ReadPlacementAndQuality(*model, fieldData, pointData, fileVersion);
  this->ReadSpringsAndFaces(*model, piece, springs, faces);
  if (structures)
  {
    this->ReadContacts(*model, fieldData);
  }
  model->Modified();
  try
  {
    model->Validate();
  }
  catch (const ExceptionObject & e)
  {
    Corrupt(std::string("the model it holds is invalid: ") + e.GetDescription());
  }
  return model;
}
} // namespace

StableMassSpringModel::Pointer
ReadStableMassSpringModel(const std::string & fileName)
{
  if (fileName.empty())
  {
    itkGenericExceptionMacro("No model file name given.");
  }
  std::error_code ec;
  const auto      status = std::filesystem::status(fileName, ec);
  if (ec || !std::filesystem::exists(status))
  {
    itkGenericExceptionMacro("Cannot read model file '" << fileName << "': " << SMSMUnreadableFileReason(fileName)
                                                        << ".");
  }
  // A FIFO blocks and a device (/dev/zero) never ends: only a regular file is read, and no more of it than the
  // largest model the format's limits allow.
  if (!std::filesystem::is_regular_file(status))
  {
    itkGenericExceptionMacro("Cannot read model file '"
                             << fileName
                             << "': it is not a regular file (a folder, FIFO or device); give a .vtp model file.");
  }
  const std::uintmax_t size = std::filesystem::file_size(fileName, ec);
  if (!ec && size > SMSMMaximumModelFileBytes)
  {
    itkGenericExceptionMacro("Cannot read model file '" << fileName << "': it holds " << size
                                                        << " bytes, more than the " << SMSMMaximumModelFileBytes
                                                        << " of the largest model file; it is not a model file.");
  }
  std::ifstream in(fileName, std::ios::binary);
  if (!in)
  {
    itkGenericExceptionMacro("Cannot read model file '" << fileName << "': " << SMSMUnreadableFileReason(fileName)
                                                        << ".");
  }
  // Read at most one byte past the limit, so that a file that grows while it is read is bounded too.
  std::string contents(static_cast<std::size_t>(std::min<std::uintmax_t>(ec ? 0 : size, SMSMMaximumModelFileBytes)),
                       '\0');
  in.read(&contents[0], static_cast<std::streamsize>(contents.size()));
  contents.resize(static_cast<std::size_t>(in.gcount()));
  char more = 0;
  if (in && in.read(&more, 1) && in.gcount() == 1)
  {
    itkGenericExceptionMacro("Cannot read model file '" << fileName << "': it grew while it was read; read it "
                                                        << "again when it is complete.");
  }
  return ParseStableMassSpringModel(contents, fileName);
}

StableMassSpringModel::Pointer
ParseStableMassSpringModel(const std::string & fileContents, const std::string & sourceName)
{
  if (fileContents.empty())
  {
    itkGenericExceptionMacro("Cannot read model file '" << sourceName << "': it is empty.");
  }
  if (fileContents.find("<VTKFile") == std::string::npos)
  {
    itkGenericExceptionMacro("Cannot read model file '" << sourceName
                                                        << "': it is not a VTK XML file (no <VTKFile> element); "
                                                           "model files are .vtp files written by smsm.");
  }
  if (fileContents.find("type=\"PolyData\"") == std::string::npos)
  {
    itkGenericExceptionMacro("Cannot read model file '" << sourceName
                                                        << "': it is a VTK XML file, but not PolyData (.vtp).");
  }
  if (fileContents.find("</VTKFile>") == std::string::npos)
  {
    itkGenericExceptionMacro("Cannot read model file '" << sourceName
                                                        << "': it ends before </VTKFile>; the file is truncated.");
  }
  return ModelFileParser(fileContents, sourceName).Read();
}

// ---------------------------------------------------------------------------------------------------
StableMassSpringModelFileReader::StableMassSpringModelFileReader()
{
  this->SetNumberOfRequiredOutputs(1);
  this->SetNthOutput(0, this->MakeOutput(0));
}

ProcessObject::DataObjectPointer
StableMassSpringModelFileReader::MakeOutput(DataObjectPointerArraySizeType)
{
  return ModelType::New().GetPointer();
}

StableMassSpringModel *
StableMassSpringModelFileReader::GetOutput()
{
  return static_cast<ModelType *>(this->ProcessObject::GetOutput(0));
}

void
StableMassSpringModelFileReader::GenerateData()
{
  ModelType::Pointer model = ReadStableMassSpringModel(m_FileName);
  this->GetOutput()->DeepCopy(model);
}

void
StableMassSpringModelFileReader::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << m_FileName << std::endl;
}

// ---------------------------------------------------------------------------------------------------
StableMassSpringModelFileWriter::StableMassSpringModelFileWriter()
{
  this->SetNumberOfRequiredInputs(1);
  this->SetNumberOfRequiredOutputs(0);
}

void
StableMassSpringModelFileWriter::SetInput(const ModelType * model)
{
  this->ProcessObject::SetNthInput(0, const_cast<ModelType *>(model));
}

const StableMassSpringModel *
StableMassSpringModelFileWriter::GetInput() const
{
  return static_cast<const ModelType *>(this->ProcessObject::GetInput(0));
}

void
StableMassSpringModelFileWriter::Write()
{
  const ModelType * input = this->GetInput();
  if (input == nullptr)
  {
    itkExceptionMacro("No model to write: call SetInput() first.");
  }
  // A writer has no outputs, so the pipeline never calls GenerateData(); update the input and write.
  const_cast<ModelType *>(input)->Update();
  this->InvokeEvent(StartEvent());
  this->GenerateData();
  this->InvokeEvent(EndEvent());
}

void
StableMassSpringModelFileWriter::GenerateData()
{
  const ModelType * model = this->GetInput();
  if (m_FileName.empty())
  {
    itkExceptionMacro("No file name to write the model to: call SetFileName().");
  }
  const std::string extension =
    itksys::SystemTools::LowerCase(itksys::SystemTools::GetFilenameLastExtension(m_FileName));
  if (extension != ".vtp")
  {
    itkExceptionMacro("Model files are VTK XML PolyData files and must end in .vtp, not '" << m_FileName << "'.");
  }
  if (m_ValidateModel)
  {
    model->Validate();
  }
  vtkSmartPointer<vtkPolyData> polyData = SMSMModelToPolyData(*model);

  // VTK's writer does not check its writes (on a full disk it crashed): it writes into memory, and the file is
  // written and checked by SMSMWriteFileContents (complete or not at all).
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->WriteToOutputStringOn();
  writer->SetInputData(polyData);
  writer->SetDataModeToBinary();
  writer->SetCompressorTypeToZLib();
  std::string messages;
  int         ok = 0;
  {
    ScopedOutputCapture capture;
    ok = writer->Write();
    messages = capture.Text();
  }
  if (ok != 1 || writer->GetErrorCode() != 0)
  {
    itkExceptionMacro("Cannot write model file '"
                      << m_FileName
                      << "': " << (messages.empty() ? std::string("VTK's writer failed") : FirstLine(messages)));
  }
  SMSMWriteFileContents(m_FileName, writer->GetOutputString(), "model file");
}

void
StableMassSpringModelFileWriter::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << m_FileName << std::endl;
  os << indent << "ValidateModel: " << m_ValidateModel << std::endl;
}

void
WriteStableMassSpringModel(const StableMassSpringModel * model, const std::string & fileName)
{
  auto writer = StableMassSpringModelFileWriter::New();
  writer->SetInput(model);
  writer->SetFileName(fileName);
  writer->Write();
}

SMSMCoordinates
SMSMCoordinatesFromString(const std::string & text)
{
  const std::string lower = itksys::SystemTools::LowerCase(text);
  if (lower == "lps")
  {
    return SMSMCoordinates::LPS;
  }
  if (lower == "ras")
  {
    return SMSMCoordinates::RAS;
  }
  itkGenericExceptionMacro("Unknown coordinates '" << text << "'; give lps (ITK's, the default) or ras.");
}

SMSMSurfaceMesh
SMSMExtractSurface(const StableMassSpringModel & model, SMSMCoordinates coordinates)
{
  const auto & faces = model.GetFaces();
  const auto & masses = model.GetMasses();
  if (faces.empty())
  {
    itkGenericExceptionMacro("The model has no surface (no faces; it was generated without one): nothing to "
                             "export. Generate it again with a surface.");
  }
  constexpr std::size_t    unused = static_cast<std::size_t>(-1);
  std::vector<std::size_t> renumbered(masses.size(), unused);
  for (const auto & face : faces)
  {
    for (const auto m : { face.a, face.b, face.c })
    {
      if (static_cast<std::size_t>(m) >= masses.size())
      {
        itkGenericExceptionMacro("The model's face over mass " << m << " refers to a mass that does not exist (it has "
                                                               << masses.size() << ")");
      }
      renumbered[m] = 0;
    }
  }
  const double    sign = coordinates == SMSMCoordinates::RAS ? -1.0 : 1.0;
  SMSMSurfaceMesh mesh;
  for (std::size_t m = 0; m < masses.size(); ++m)
  {
    if (renumbered[m] != unused)
    {
      renumbered[m] = mesh.points.size();
      const auto & p = masses[m].position;
      mesh.points.push_back({ { sign * p[0], sign * p[1], p[2] } });
    }
  }
  mesh.triangles.reserve(faces.size());
  for (const auto & face : faces)
  {
    mesh.triangles.push_back({ { renumbered[face.a], renumbered[face.b], renumbered[face.c] } });
  }
  return mesh;
}

void
SMSMWriteSurface(const StableMassSpringModel & model, const std::string & fileName, SMSMCoordinates coordinates)
{
  const std::string extension = itksys::SystemTools::LowerCase(itksys::SystemTools::GetFilenameLastExtension(fileName));
  if (extension != ".stl" && extension != ".obj" && extension != ".ply" && extension != ".vtp")
  {
    itkGenericExceptionMacro("Cannot write surface '" << fileName
                                                      << "': give a name ending in .stl, .obj, .ply or .vtp.");
  }
  const SMSMSurfaceMesh mesh = SMSMExtractSurface(model, coordinates);
  const std::string     space = coordinates == SMSMCoordinates::RAS ? "SPACE=RAS" : "SPACE=LPS";
  vtkNew<vtkPoints>     points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.points.size()));
  for (std::size_t i = 0; i < mesh.points.size(); ++i)
  {
    points->SetPoint(static_cast<vtkIdType>(i), mesh.points[i].data());
  }
  vtkNew<vtkCellArray> triangles;
  for (const auto & t : mesh.triangles)
  {
    const vtkIdType ids[3] = { static_cast<vtkIdType>(t[0]),
                               static_cast<vtkIdType>(t[1]),
                               static_cast<vtkIdType>(t[2]) };
    triangles->InsertNextCell(3, ids);
  }
  vtkNew<vtkPolyData> polyData;
  polyData->SetPoints(points);
  polyData->SetPolys(triangles);

  // The VTP writer writes into memory; the STL, OBJ and PLY writers write a file, into a private temporary folder
  // that is read back. Either way the user's file is written by SMSMWriteFileContents.
  std::string contents;
  std::string messages;
  bool        ok = false;
  const auto  writeThroughTemporary = [&](auto & writer) {
    const std::string folder = PrivateTemporaryFolder(fileName);
    const std::string temporary = folder + "/surface" + extension;
    writer->SetFileName(temporary.c_str());
    {
      ScopedOutputCapture capture;
      ok = writer->Write() == 1 && writer->GetErrorCode() == 0;
      messages = capture.Text();
    }
    std::ifstream in(temporary, std::ios::binary);
    contents.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    ok = ok && !in.bad();
    std::error_code ignored;
    std::filesystem::remove_all(folder, ignored);
  };
  if (extension == ".stl")
  {
    vtkNew<vtkSTLWriter> writer;
    writer->SetInputData(polyData);
    writer->SetFileTypeToBinary();
    writer->SetHeader(space.c_str());
    writeThroughTemporary(writer);
  }
  else if (extension == ".obj")
  {
    vtkNew<vtkOBJWriter> writer;
    writer->SetInputData(polyData);
    writeThroughTemporary(writer);
  }
  else if (extension == ".ply")
  {
    vtkNew<vtkPLYWriter> writer;
    writer->SetInputData(polyData);
    writer->SetFileTypeToBinary();
    writer->AddComment(space);
    writeThroughTemporary(writer);
  }
  else
  {
    vtkNew<vtkStringArray> spaceArray;
    spaceArray->SetName("SPACE");
    spaceArray->InsertNextValue(space.substr(6));
    polyData->GetFieldData()->AddArray(spaceArray);
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(polyData);
    writer->SetDataModeToBinary();
    writer->SetCompressorTypeToZLib();
    writer->WriteToOutputStringOn();
    {
      ScopedOutputCapture capture;
      ok = writer->Write() == 1 && writer->GetErrorCode() == 0;
      messages = capture.Text();
    }
    contents = writer->GetOutputString();
  }
  if (!ok || contents.empty())
  {
    itkGenericExceptionMacro("Cannot write surface '"
                             << fileName
                             << "': " << (messages.empty() ? std::string("VTK's writer failed") : FirstLine(messages)));
  }
  SMSMWriteFileContents(fileName, contents, "surface");
}

} // end namespace itk
