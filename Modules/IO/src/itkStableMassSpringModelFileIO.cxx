/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Model files: VTK XML PolyData. See Documentation/ModelFileFormat.md for every array.
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"
#include "itkSMSMPolyDataConversion.h"

#include "itksys/SystemTools.hxx"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkLogger.h>
#include <vtkNew.h>
#include <vtkOutputWindow.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <locale>
#include <map>
#include <mutex>
#include <sstream>
#include <unistd.h>
#include <vector>
#include <zlib.h>

namespace itk
{
namespace
{
using ModelType = StableMassSpringModel;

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

} // namespace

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
  version->SetValue(0, StableMassSpringModelFileReader::FormatVersion);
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
  return polyData;
}

StableMassSpringModel::Pointer
SMSMPolyDataToModel(vtkPolyData * polyData, const std::string & source)
{
  auto fail = [&source](const std::string & what) {
    itkGenericExceptionMacro("Cannot read model file '" << source << "': " << what);
  };
  if (polyData == nullptr)
  {
    fail("no data");
  }
  vtkFieldData * fd = polyData->GetFieldData();
  auto *         version = vtkIntArray::SafeDownCast(fd ? fd->GetAbstractArray(VersionArray) : nullptr);
  if (version == nullptr || version->GetNumberOfTuples() != 1)
  {
    fail("it is a VTK PolyData file, but not a Stable Mass-Spring Model (it has no SMSMFormatVersion field); "
         "make models with 'smsm generate'.");
  }
  const int fileVersion = version->GetValue(0);
  if (fileVersion > StableMassSpringModelFileReader::FormatVersion || fileVersion < 1)
  {
    std::ostringstream msg;
    msg << "its format version is " << fileVersion << ", but this program reads versions 1 to "
        << StableMassSpringModelFileReader::FormatVersion << "; update the StableMassSpringModels module.";
    fail(msg.str());
  }

  const vtkIdType nm = polyData->GetNumberOfPoints();
  vtkPointData *  pd = polyData->GetPointData();
  auto            pointArray = [&](const char * name, int components) -> vtkDataArray * {
    vtkDataArray * a = pd->GetArray(name);
    if (a == nullptr || a->GetNumberOfTuples() != nm || a->GetNumberOfComponents() != components)
    {
      std::ostringstream msg;
      msg << "the point array '" << name << "' is missing or has the wrong size (expected " << nm << " tuples of "
          << components << " components); the file is corrupt.";
      fail(msg.str());
    }
    return a;
  };
  vtkDataArray * massValue = pointArray("Mass", 1);
  vtkDataArray * fixed = pointArray("Fixed", 1);
  vtkDataArray * group = pointArray("SensorGroup", 1);
  vtkDataArray * kind = pointArray("SensorKind", 1);
  vtkDataArray * target = pointArray("TargetIntensity", 1);
  vtkDataArray * tolerance = pointArray("IntensityTolerance", 1);
  vtkDataArray * polarity = pointArray("Polarity", 1);
  vtkDataArray * normals = pointArray("Normals", 3);

  auto * groupNames = vtkStringArray::SafeDownCast(fd->GetAbstractArray("SMSMGroupNames"));
  auto * groupKinds = vtkIntArray::SafeDownCast(fd->GetAbstractArray("SMSMGroupKinds"));
  auto * groupLabels = vtkIntArray::SafeDownCast(fd->GetAbstractArray("SMSMGroupLabels"));
  auto * groupParameters = vtkStringArray::SafeDownCast(fd->GetAbstractArray("SMSMGroupParameters"));
  if (!groupNames || !groupKinds || !groupLabels || !groupParameters ||
      groupKinds->GetNumberOfTuples() != groupNames->GetNumberOfTuples() ||
      groupLabels->GetNumberOfTuples() != groupNames->GetNumberOfTuples() ||
      groupParameters->GetNumberOfTuples() != groupNames->GetNumberOfTuples())
  {
    fail("the sensor group arrays (SMSMGroupNames, SMSMGroupKinds, SMSMGroupLabels, SMSMGroupParameters) are "
         "missing or of different sizes; the file is corrupt.");
  }

  auto model = ModelType::New();
  for (vtkIdType g = 0; g < groupNames->GetNumberOfTuples(); ++g)
  {
    ModelType::SensorGroup sg;
    sg.name = groupNames->GetValue(g);
    const int k = groupKinds->GetValue(g);
    if (k != 0 && k != 1)
    {
      fail("sensor group " + std::to_string(g) + " has an unknown kind " + std::to_string(k) + ".");
    }
    sg.kind = static_cast<ModelType::GroupKind>(k);
    sg.sourceLabel = groupLabels->GetValue(g);
    sg.parameters = DecodeParameters(groupParameters->GetValue(g));
    model->AddGroup(sg);
  }
  if (auto * frame = vtkStringArray::SafeDownCast(fd->GetAbstractArray("SMSMTorsionFrame")))
  {
    if (frame->GetNumberOfTuples() == 1)
    {
      model->SetTorsionFrame(TorsionFrameFromString(frame->GetValue(0)));
    }
  }
  if (auto * generation = vtkStringArray::SafeDownCast(fd->GetAbstractArray("SMSMGenerationParameters")))
  {
    if (generation->GetNumberOfTuples() == 1)
    {
      model->SetGenerationParameters(DecodeParameters(generation->GetValue(0)));
    }
  }

  vtkPoints * points = polyData->GetPoints();
  if (nm > 0 && points == nullptr)
  {
    fail("it has no points.");
  }
  auto & masses = model->GetMasses();
  masses.resize(static_cast<std::size_t>(nm));
  for (vtkIdType i = 0; i < nm; ++i)
  {
    ModelType::Mass & m = masses[i];
    double            p[3];
    points->GetPoint(i, p);
    m.position = ModelType::PointType(p);
    m.mass = massValue->GetComponent(i, 0);
    m.fixed = fixed->GetComponent(i, 0) != 0.0;
    const double g = group->GetComponent(i, 0);
    if (!(g >= 0.0) || g >= static_cast<double>(model->GetNumberOfGroups()))
    {
      fail("mass " + std::to_string(i) + " belongs to sensor group " + std::to_string(g) +
           ", which does not exist (the file has " + std::to_string(model->GetNumberOfGroups()) + " groups).");
    }
    m.group = static_cast<ModelType::GroupIndexType>(g);
    const double k = kind->GetComponent(i, 0);
    if (k != 0.0 && k != 1.0)
    {
      fail("mass " + std::to_string(i) + " has an unknown sensor kind " + std::to_string(k) + ".");
    }
    m.sensorKind = static_cast<ModelType::SensorKind>(static_cast<int>(k));
    m.targetIntensity = target->GetComponent(i, 0);
    m.intensityTolerance = tolerance->GetComponent(i, 0);
    const double polaritySign = polarity->GetComponent(i, 0);
    if (polaritySign != 1.0 && polaritySign != -1.0 && polaritySign != 0.0)
    {
      std::ostringstream msg;
      msg << "mass " << i << " has the polarity " << std::setprecision(15) << polaritySign
          << "; a contour polarity is +1 (object brighter than its outside) or -1 (darker); the file is corrupt.";
      fail(msg.str());
    }
    m.polarity = static_cast<int>(polaritySign);
    for (unsigned int d = 0; d < 3; ++d)
    {
      m.normal[d] = normals->GetComponent(i, d);
    }
  }

  // Cells: verts (one per mass), lines (springs), polys (faces); cell data in that order.
  const vtkIdType nv = polyData->GetNumberOfVerts();
  const vtkIdType ns = polyData->GetNumberOfLines();
  const vtkIdType nf = polyData->GetNumberOfPolys();
  if (polyData->GetNumberOfStrips() != 0)
  {
    fail("it contains triangle strips, which a model file never has.");
  }
  vtkCellData * cd = polyData->GetCellData();
  auto          cellArray = [&](const char * name, int components) -> vtkDataArray * {
    vtkDataArray * a = cd->GetArray(name);
    if (a == nullptr || a->GetNumberOfTuples() != nv + ns + nf || a->GetNumberOfComponents() != components)
    {
      std::ostringstream msg;
      msg << "the cell array '" << name << "' is missing or has the wrong size; the file is corrupt.";
      fail(msg.str());
    }
    return a;
  };
  vtkDataArray * restLength = cellArray("RestLength", 1);
  vtkDataArray * restDirection = cellArray("RestDirection", 3);
  vtkDataArray * stiffness = cellArray("Stiffness", 1);

  vtkNew<vtkIdList> ids;
  auto &            springs = model->GetSprings();
  springs.resize(static_cast<std::size_t>(ns));
  vtkCellArray * lines = polyData->GetLines();
  lines->InitTraversal();
  for (vtkIdType s = 0; s < ns; ++s)
  {
    lines->GetNextCell(ids);
    if (ids->GetNumberOfIds() != 2)
    {
      fail("line " + std::to_string(s) + " has " + std::to_string(ids->GetNumberOfIds()) +
           " points; a spring has two.");
    }
    for (vtkIdType k = 0; k < 2; ++k)
    {
      if (ids->GetId(k) < 0 || ids->GetId(k) >= nm)
      {
        fail("spring " + std::to_string(s) + " references mass " + std::to_string(ids->GetId(k)) +
             ", which does not exist (the file has " + std::to_string(nm) + " masses).");
      }
    }
    ModelType::Spring & spring = springs[s];
    spring.first = static_cast<ModelType::MassIndexType>(ids->GetId(0));
    spring.second = static_cast<ModelType::MassIndexType>(ids->GetId(1));
    const vtkIdType c = nv + s;
    spring.restLength = restLength->GetComponent(c, 0);
    for (unsigned int d = 0; d < 3; ++d)
    {
      spring.restDirection[d] = restDirection->GetComponent(c, d);
    }
    spring.stiffness = stiffness->GetComponent(c, 0);
  }
  auto & faces = model->GetFaces();
  faces.resize(static_cast<std::size_t>(nf));
  vtkCellArray * polys = polyData->GetPolys();
  polys->InitTraversal();
  for (vtkIdType f = 0; f < nf; ++f)
  {
    polys->GetNextCell(ids);
    if (ids->GetNumberOfIds() != 3)
    {
      fail("polygon " + std::to_string(f) + " has " + std::to_string(ids->GetNumberOfIds()) +
           " points; model faces are triangles.");
    }
    for (vtkIdType k = 0; k < 3; ++k)
    {
      if (ids->GetId(k) < 0 || ids->GetId(k) >= nm)
      {
        fail("face " + std::to_string(f) + " references mass " + std::to_string(ids->GetId(k)) +
             ", which does not exist (the file has " + std::to_string(nm) + " masses).");
      }
    }
    faces[f] = ModelType::Face{ static_cast<ModelType::MassIndexType>(ids->GetId(0)),
                                static_cast<ModelType::MassIndexType>(ids->GetId(1)),
                                static_cast<ModelType::MassIndexType>(ids->GetId(2)) };
  }
  model->Modified();
  try
  {
    model->Validate();
  }
  catch (const ExceptionObject & e)
  {
    fail(std::string("the model it holds is invalid: ") + e.GetDescription());
  }
  return model;
}

namespace
{
// VTK 9.1's XML reader trusts the sizes, types, names and positions the file declares. Found by fuzzing:
// - an array element with an unknown type attribute (type="Ynt32") makes vtkXMLReader::ReadXMLInformation
//   dereference a null array;
// - a compressed-data header declaring a huge block makes vtkXMLDataParser::ReadBlock allocate gigabytes;
// - a string array whose data holds more strings than the array has values: the string reader of
//   vtkXMLReader::ReadArrayValues stores every string of each 1024-byte chunk it reads, past the array's end;
// - the same overrun where our check looked at other bytes than VTK reads: VTK's appended data starts at the
//   first non-blank character after the first '>' following "<AppendedData", skipping it only when it is '_'
//   (vtkXMLDataParser::FindAppendedDataPosition), so "<AppendedData encoding="raw">8   _..." moved every
//   appended array 5 bytes earlier for VTK than for a check that starts after the '_';
// - two arrays with one name in <CellData> (or <PointData>): vtkXMLDataReader::SetupOutputData allocates one
//   output array per distinct name, ReadPieceData then fetches the output array by the element's position,
//   gets a null array for the extra element, and vtkXMLPolyDataReader::ReadArrayForCells dereferences it.
// CheckDeclaredSizes() checks these before VTK sees the text, locating every array's data exactly as VTK does,
// so a corrupt file is refused with a message instead.
struct SMSMXMLTag
{
  std::string                        name;
  std::map<std::string, std::string> attributes;              // values with entity references decoded
  std::size_t                        start{ 0 };              // the '<'
  std::size_t                        contentStart{ 0 };       // after the first '>' following the '<' (as VTK finds it)
  std::ptrdiff_t                     parent{ -1 };            // index of the enclosing element, -1 at the top
  bool                               greaterInValue{ false }; // an attribute value holds a raw '>'
};

bool
IsXMLSpace(char c)
{
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

std::size_t
SkipXMLSpace(const std::string & text, std::size_t pos)
{
  while (pos < text.size() && IsXMLSpace(text[pos]))
  {
    ++pos;
  }
  return pos;
}

/** An attribute value as expat hands it over: blanks normalised to spaces, the predefined entities and character
 * references decoded (others are left as they are: expat refuses them, and VTK then reads nothing). */
std::string
DecodeAttributeValue(const std::string & raw)
{
  std::string value;
  for (std::size_t i = 0; i < raw.size(); ++i)
  {
    const char c = raw[i];
    if (c == '\t' || c == '\n' || c == '\r')
    {
      value += ' ';
      continue;
    }
    if (c != '&')
    {
      value += c;
      continue;
    }
    const auto semicolon = raw.find(';', i);
    if (semicolon == std::string::npos || semicolon - i > 12)
    {
      value += c;
      continue;
    }
    const std::string                        entity = raw.substr(i + 1, semicolon - i - 1);
    static const std::map<std::string, char> named = {
      { "lt", '<' }, { "gt", '>' }, { "amp", '&' }, { "quot", '"' }, { "apos", '\'' }
    };
    const auto known = named.find(entity);
    long       code = -1;
    if (known != named.end())
    {
      code = known->second;
    }
    else if (entity.size() > 1 && entity[0] == '#')
    {
      const bool   hex = entity[1] == 'x';
      const char * digits = entity.c_str() + (hex ? 2 : 1);
      char *       end = nullptr;
      code = *digits != '\0' ? std::strtol(digits, &end, hex ? 16 : 10) : -1;
      if (end == nullptr || *end != '\0')
      {
        code = -1;
      }
    }
    if (code < 0 || code > 0x7f)
    {
      value += raw.substr(i, semicolon - i + 1); // a character beyond ASCII, or no reference: kept as written
    }
    else
    {
      value += static_cast<char>(code);
    }
    i = semicolon;
  }
  return value;
}

/** The start tags in [0, end) with their nesting (comments, processing instructions and CDATA skipped);
 * malformed attribute syntax stops the tag (expat rejects it, and VTK then reads nothing). Sets `doctype` when
 * the text holds a document type declaration. */
std::vector<SMSMXMLTag>
ScanStartTags(const std::string & text, std::size_t end, bool & doctype)
{
  std::vector<SMSMXMLTag>     tags;
  std::vector<std::ptrdiff_t> open;
  doctype = false;
  std::size_t pos = text.find('<');
  while (pos < end)
  {
    const auto skipTo = [&](const char * terminator, std::size_t from) {
      const auto stop = text.find(terminator, from);
      return stop == std::string::npos ? std::string::npos : text.find('<', stop);
    };
    if (text.compare(pos, 4, "<!--") == 0)
    {
      pos = skipTo("-->", pos + 4);
      continue;
    }
    if (text.compare(pos, 9, "<![CDATA[") == 0)
    {
      pos = skipTo("]]>", pos + 9);
      continue;
    }
    if (text.compare(pos, 2, "<?") == 0)
    {
      pos = skipTo("?>", pos + 2);
      continue;
    }
    if (text.compare(pos, 2, "<!") == 0)
    {
      doctype = true;
      pos = text.find('<', pos + 2);
      continue;
    }
    if (text.compare(pos, 2, "</") == 0)
    {
      if (!open.empty())
      {
        open.pop_back();
      }
      pos = text.find('<', pos + 2);
      continue;
    }
    SMSMXMLTag  tag;
    std::size_t i = pos + 1;
    while (i < end && !IsXMLSpace(text[i]) && text[i] != '>' && text[i] != '/')
    {
      ++i;
    }
    tag.name = text.substr(pos + 1, i - pos - 1);
    tag.start = pos;
    while (i < end)
    {
      i = std::min(SkipXMLSpace(text, i), end);
      if (i >= end || text[i] == '>' || text[i] == '/')
      {
        break;
      }
      const std::size_t nameStart = i;
      while (i < end && !IsXMLSpace(text[i]) && text[i] != '=' && text[i] != '>')
      {
        ++i;
      }
      const std::string attribute = text.substr(nameStart, i - nameStart);
      i = std::min(SkipXMLSpace(text, i), end);
      if (i >= end || text[i] != '=')
      {
        break;
      }
      i = std::min(SkipXMLSpace(text, i + 1), end);
      if (i >= end || (text[i] != '"' && text[i] != '\''))
      {
        break;
      }
      const char        quote = text[i++];
      const std::size_t valueEnd = text.find(quote, i);
      if (valueEnd == std::string::npos || valueEnd >= end)
      {
        break;
      }
      const std::string raw = text.substr(i, valueEnd - i);
      tag.greaterInValue = tag.greaterInValue || raw.find('>') != std::string::npos;
      tag.attributes[attribute] = DecodeAttributeValue(raw);
      i = valueEnd + 1;
    }
    const std::size_t close = text.find('>', i);
    const bool        selfClosing = close != std::string::npos && close > pos && text[close - 1] == '/';
    const std::size_t firstClose = text.find('>', pos);
    tag.contentStart = firstClose == std::string::npos ? text.size() : firstClose + 1;
    tag.parent = open.empty() ? -1 : open.back();
    if (!selfClosing)
    {
      open.push_back(static_cast<std::ptrdiff_t>(tags.size()));
    }
    tags.push_back(std::move(tag));
    pos = close == std::string::npos ? std::string::npos : text.find('<', close + 1);
  }
  return tags;
}

/** The value of a base64 digit, or -1 for any other character. */
int
Base64Digit(char c)
{
  if (c >= 'A' && c <= 'Z')
  {
    return c - 'A';
  }
  if (c >= 'a' && c <= 'z')
  {
    return c - 'a' + 26;
  }
  if (c >= '0' && c <= '9')
  {
    return c - '0' + 52;
  }
  return c == '+' ? 62 : (c == '/' ? 63 : -1);
}

/** Decodes the first `bytes` bytes of the base64 stream starting at text[pos]. Like vtkBase64InputStream, which
 * reads groups of four characters as they are, no blank is skipped inside a stream. False when the stream ends
 * ('=' padding) or holds another character first. */
bool
DecodeBase64Prefix(const std::string & text, std::size_t pos, std::size_t bytes, std::vector<unsigned char> & out)
{
  out.clear();
  unsigned int value = 0;
  int          bits = 0;
  for (; pos < text.size() && out.size() < bytes; ++pos)
  {
    const int d = Base64Digit(text[pos]);
    if (d < 0)
    {
      return false;
    }
    value = (value << 6) | static_cast<unsigned int>(d);
    bits += 6;
    if (bits >= 8)
    {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((value >> bits) & 0xFF));
    }
  }
  return out.size() == bytes;
}

/** Decodes one base64 stream of `bytes` bytes starting at text[pos]: the 4 * ceil(bytes / 3) characters that
 * encode it, '=' padding only in the last group, no blanks. Returns the position after them, or npos when the
 * text ends or holds another character first. */
std::size_t
DecodeBase64Stream(const std::string & text, std::size_t pos, std::size_t bytes, std::vector<unsigned char> & out)
{
  out.clear();
  const std::size_t characters = 4 * ((bytes + 2) / 3);
  if (pos > text.size() || text.size() - pos < characters)
  {
    return std::string::npos;
  }
  unsigned int value = 0;
  int          bits = 0;
  for (std::size_t used = 0; used < characters; ++used, ++pos)
  {
    const char c = text[pos];
    const int  d = Base64Digit(c);
    if (d < 0)
    {
      if (c != '=' || used + 4 < characters)
      {
        return std::string::npos;
      }
      continue; // padding of the last group
    }
    value = (value << 6) | static_cast<unsigned int>(d);
    bits += 6;
    if (bits >= 8)
    {
      bits -= 8;
      if (out.size() < bytes)
      {
        out.push_back(static_cast<unsigned char>((value >> bits) & 0xFF));
      }
    }
  }
  return out.size() == bytes ? pos : std::string::npos;
}

std::uint64_t
ReadWord(const unsigned char * p, std::size_t wordBytes, bool bigEndian)
{
  std::uint64_t v = 0;
  for (std::size_t b = 0; b < wordBytes; ++b)
  {
    v = (v << 8) | p[bigEndian ? b : wordBytes - 1 - b];
  }
  return v;
}

/** How a file's binary data is laid out (from the VTKFile and AppendedData elements). */
struct SMSMBinaryLayout
{
  std::size_t headerBytes{ 4 };
  bool        compressed{ false };
  bool        zlib{ false };
  bool        bigEndian{ false };
  std::size_t appendedStart{ std::string::npos };
  bool        appendedBase64{ true };
  double      limit{ 0.0 };
};

/** The bytes of one array's binary data (after its header), decoded and decompressed as VTK does. Returns false
 * when the data cannot be located or decoded. */
bool
DecodeBinaryArray(const std::string &          text,
                  std::size_t                  pos,
                  bool                         base64,
                  const SMSMBinaryLayout &     layout,
                  std::vector<unsigned char> & data)
{
  const std::size_t hb = layout.headerBytes;
  data.clear();
  if (!layout.compressed)
  {
    std::vector<unsigned char> header;
    std::uint64_t              count = 0;
    if (base64)
    {
      // Header and data form one base64 stream: decode the header's word first, then the whole stream.
      if (!DecodeBase64Prefix(text, pos, hb, header))
      {
        return false;
      }
      count = ReadWord(header.data(), hb, layout.bigEndian);
      if (static_cast<double>(count) > layout.limit)
      {
        return false;
      }
      std::vector<unsigned char> all;
      if (DecodeBase64Stream(text, pos, hb + count, all) == std::string::npos)
      {
        return false;
      }
      data.assign(all.begin() + static_cast<std::ptrdiff_t>(hb), all.end());
    }
    else
    {
      if (pos + hb > text.size())
      {
        return false;
      }
      count = ReadWord(reinterpret_cast<const unsigned char *>(text.data() + pos), hb, layout.bigEndian);
      if (pos + hb + count > text.size())
      {
        return false;
      }
      data.assign(text.begin() + static_cast<std::ptrdiff_t>(pos + hb),
                  text.begin() + static_cast<std::ptrdiff_t>(pos + hb + count));
    }
  }
  else
  {
    if (!layout.zlib)
    {
      return false;
    }
    // Header: block count, block size, last block size, then each block's compressed size.
    std::vector<unsigned char> first;
    if (!(base64 ? DecodeBase64Prefix(text, pos, 3 * hb, first) : pos + 3 * hb <= text.size()))
    {
      return false;
    }
    const unsigned char * f = base64 ? first.data() : reinterpret_cast<const unsigned char *>(text.data() + pos);
    const std::uint64_t   blocks = ReadWord(f, hb, layout.bigEndian);
    const std::uint64_t   blockSize = ReadWord(f + hb, hb, layout.bigEndian);
    const std::uint64_t   lastSize = ReadWord(f + 2 * hb, hb, layout.bigEndian);
    if (static_cast<double>(blocks) * static_cast<double>(hb) > layout.limit ||
        static_cast<double>(blocks) * static_cast<double>(blockSize) > layout.limit)
    {
      return false;
    }
    const std::size_t          headerSize = static_cast<std::size_t>((3 + blocks) * hb);
    std::vector<unsigned char> header;
    std::size_t                dataPos = 0;
    if (base64)
    {
      dataPos = DecodeBase64Stream(text, pos, headerSize, header);
      if (dataPos == std::string::npos)
      {
        return false;
      }
    }
    else
    {
      if (pos + headerSize > text.size())
      {
        return false;
      }
      header.assign(text.begin() + static_cast<std::ptrdiff_t>(pos),
                    text.begin() + static_cast<std::ptrdiff_t>(pos + headerSize));
      dataPos = pos + headerSize;
    }
    std::uint64_t compressedTotal = 0;
    for (std::uint64_t b = 0; b < blocks; ++b)
    {
      const std::uint64_t packedSize = ReadWord(header.data() + (3 + b) * hb, hb, layout.bigEndian);
      if (packedSize > text.size())
      {
        return false;
      }
      compressedTotal += packedSize;
    }
    if (static_cast<double>(compressedTotal) > static_cast<double>(text.size()))
    {
      return false;
    }
    std::vector<unsigned char> packed;
    if (base64)
    {
      if (DecodeBase64Stream(text, dataPos, compressedTotal, packed) == std::string::npos)
      {
        return false;
      }
    }
    else
    {
      if (dataPos + compressedTotal > text.size())
      {
        return false;
      }
      packed.assign(text.begin() + static_cast<std::ptrdiff_t>(dataPos),
                    text.begin() + static_cast<std::ptrdiff_t>(dataPos + compressedTotal));
    }
    std::size_t offset = 0;
    for (std::uint64_t b = 0; b < blocks; ++b)
    {
      const std::size_t          packedSize = ReadWord(header.data() + (3 + b) * hb, hb, layout.bigEndian);
      const std::size_t          size = (b + 1 == blocks && lastSize != 0) ? lastSize : blockSize;
      std::vector<unsigned char> block(size);
      uLongf                     produced = static_cast<uLongf>(size);
      if (size > 0 &&
          (::uncompress(block.data(), &produced, packed.data() + offset, static_cast<uLong>(packedSize)) != Z_OK ||
           produced != size))
      {
        return false;
      }
      data.insert(data.end(), block.begin(), block.end());
      offset += packedSize;
    }
  }
  return true;
}

/** Counts the strings of a binary string array (NUL-terminated, a final unterminated one counted too). */
bool
CountBinaryStrings(const std::string &      text,
                   std::size_t              pos,
                   bool                     base64,
                   const SMSMBinaryLayout & layout,
                   std::size_t &            strings)
{
  std::vector<unsigned char> data;
  if (!DecodeBinaryArray(text, pos, base64, layout, data))
  {
    return false;
  }
  strings = static_cast<std::size_t>(std::count(data.begin(), data.end(), 0));
  if (!data.empty() && data.back() != 0)
  {
    ++strings;
  }
  return true;
}

/** The size in bytes of the integer array types, 0 for the others. */
std::size_t
IntegerTypeBytes(const std::string & type)
{
  if (type == "Int8" || type == "UInt8")
  {
    return 1;
  }
  if (type == "Int16" || type == "UInt16")
  {
    return 2;
  }
  if (type == "Int32" || type == "UInt32")
  {
    return 4;
  }
  return type == "Int64" || type == "UInt64" ? 8 : 0;
}

std::string
ArrayName(const SMSMXMLTag & tag)
{
  const auto name = tag.attributes.find("Name");
  return name == tag.attributes.end() ? std::string("(unnamed)") : name->second.substr(0, 60);
}

/** A count or offset attribute: a plain decimal whole number (blanks around it allowed), as VTK's writer writes
 * it. VTK reads such attributes with operator>>, which stops at the first other character ("1e3" is 1 for VTK),
 * so anything else is refused rather than read differently. False when it is not one; value may be negative. */
bool
ParseCount(const std::string & text, double & value)
{
  std::size_t i = 0;
  while (i < text.size() && text[i] == ' ')
  {
    ++i;
  }
  bool negative = false;
  if (i < text.size() && (text[i] == '-' || text[i] == '+'))
  {
    negative = text[i] == '-';
    ++i;
  }
  const std::size_t digitsStart = i;
  value = 0.0;
  while (i < text.size() && text[i] >= '0' && text[i] <= '9')
  {
    value = 10.0 * value + (text[i] - '0');
    ++i;
  }
  const bool digits = i > digitsStart;
  while (i < text.size() && text[i] == ' ')
  {
    ++i;
  }
  if (negative)
  {
    value = -value;
  }
  return digits && i == text.size();
}

void
CheckDeclaredSizes(const std::string & contents, const std::string & source)
{
  auto corrupt = [&source](const std::string & what) {
    itkGenericExceptionMacro("Cannot read model file '" << source << "': " << what << "; the file is corrupt.");
  };
  // Data that a file of this size can hold: zlib expands at most about 1032 times, so this bounds every
  // allocation VTK makes from the declared sizes to a small multiple of what a real file needs.
  const double                  limit = 1100.0 * static_cast<double>(contents.size()) + 65536.0;
  const std::size_t             appended = std::min(contents.find("<AppendedData"), contents.size());
  bool                          doctype = false;
  const std::vector<SMSMXMLTag> tags = ScanStartTags(contents, appended, doctype);
  if (doctype)
  {
    corrupt("it holds a document type declaration (<!DOCTYPE ...>), which VTK XML files do not have");
  }

  // One of each structural element: VTK reads the first VTKFile, PolyData and FieldData, the last PointData and
  // CellData of a piece, and allocates the output from the first piece only.
  static const char * const single[] = { "VTKFile", "PolyData", "FieldData", "Piece",  "PointData", "CellData",
                                         "Points",  "Verts",    "Lines",     "Strips", "Polys" };
  for (const char * name : single)
  {
    const auto n = std::count_if(tags.begin(), tags.end(), [name](const SMSMXMLTag & t) { return t.name == name; });
    if (n > 1)
    {
      corrupt("it has " + std::to_string(n) + " <" + name + "> elements (a model file has at most one)");
    }
  }
  static const char * const containers[] = { "FieldData", "PointData", "CellData", "Points",
                                             "Verts",     "Lines",     "Strips",   "Polys" };
  for (const SMSMXMLTag & tag : tags)
  {
    const std::string parent = tag.parent >= 0 ? tags[static_cast<std::size_t>(tag.parent)].name : "";
    if (std::find(std::begin(containers), std::end(containers), parent) != std::end(containers) &&
        tag.name != "DataArray" && tag.name != "Array")
    {
      // VTK takes every element in these as an array (vtkXMLReader::ReadXMLInformation creates one for each
      // named element of <FieldData> and dereferences it).
      corrupt("the element <" + tag.name.substr(0, 40) + "> in <" + parent +
              "> is not an array (<DataArray> or <Array>)");
    }
    if (tag.greaterInValue)
    {
      // VTK finds an element's data after the first '>' of its tag, even one inside an attribute value.
      corrupt("an attribute value of the element <" + tag.name.substr(0, 40) + "> holds '>'");
    }
  }

  std::size_t headerBytes = 4;
  bool        compressed = false;
  bool        bigEndian = false;
  double      numberOfPoints = 0.0;
  double      numberOfCells = 0.0;
  for (const SMSMXMLTag & tag : tags)
  {
    if (tag.name == "VTKFile")
    {
      const auto header = tag.attributes.find("header_type");
      headerBytes = header != tag.attributes.end() && header->second == "UInt64" ? 8 : 4;
      const auto compressor = tag.attributes.find("compressor");
      if (compressor != tag.attributes.end() && compressor->second != "vtkZLibDataCompressor")
      {
        // Without a compressor it knows, VTK reads compressed data as if it were not compressed.
        corrupt("it names the compressor '" + compressor->second.substr(0, 40) +
                "' (model files are written uncompressed or with vtkZLibDataCompressor)");
      }
      compressed = compressor != tag.attributes.end();
      const auto order = tag.attributes.find("byte_order");
      bigEndian = order != tag.attributes.end() && order->second == "BigEndian";
    }
  }

  // Where VTK's appended data starts: the first non-blank character after the first '>' that follows
  // "<AppendedData", skipped when it is the '_' that VTK's writer puts there. A file without that '_' is not
  // one VTK wrote, and refusing it keeps the check and VTK reading the same bytes.
  std::size_t appendedStart = std::string::npos;
  bool        appendedBase64 = true;
  if (appended < contents.size())
  {
    const char after = appended + 13 < contents.size() ? contents[appended + 13] : '\0';
    if (!(IsXMLSpace(after) || after == '>' || after == '/'))
    {
      corrupt("it has an element whose name starts with AppendedData but is not <AppendedData>");
    }
    const std::size_t             close = contents.find('>', appended);
    bool                          unused = false;
    const std::vector<SMSMXMLTag> appendedTag =
      ScanStartTags(contents, close == std::string::npos ? contents.size() : close + 1, unused);
    const std::size_t first = close == std::string::npos ? contents.size() : SkipXMLSpace(contents, close + 1);
    if (appendedTag.empty() || appendedTag.back().greaterInValue || first >= contents.size() || contents[first] != '_')
    {
      corrupt("its <AppendedData> section does not start with '_'");
    }
    const auto encoding = appendedTag.back().attributes.find("encoding");
    appendedBase64 = encoding == appendedTag.back().attributes.end() || encoding->second != "raw";
    appendedStart = first + 1;
  }

  static const char * const knownTypes[] = { "Int8",  "UInt8",  "Int16",   "UInt16",  "Int32",  "UInt32",
                                             "Int64", "UInt64", "Float32", "Float64", "String", "Bit" };
  static const char * const pieceCounts[] = { "NumberOfPoints", "NumberOfVerts", "NumberOfLines",
                                              "NumberOfStrips", "NumberOfPolys", "NumberOfCells" };
  for (const SMSMXMLTag & tag : tags)
  {
    for (const char * count : pieceCounts)
    {
      const auto it = tag.attributes.find(count);
      double     value = 0.0;
      if (it == tag.attributes.end())
      {
        continue;
      }
      if (!ParseCount(it->second, value))
      {
        corrupt(std::string("it declares ") + count + "=\"" + it->second.substr(0, 30) + "\", not a whole number");
      }
      if (value < 0.0 || 8.0 * value > limit)
      {
        corrupt(std::string("it declares ") + count + "=\"" + it->second.substr(0, 30) +
                "\", more than a file of this size can hold");
      }
      // PolyData cells are verts, lines, strips and polys (NumberOfCells belongs to other data sets).
      if (tag.name == "Piece" && std::string(count) == "NumberOfPoints")
      {
        numberOfPoints = value;
      }
      else if (tag.name == "Piece" && std::string(count) != "NumberOfCells")
      {
        numberOfCells += value;
      }
    }
  }

  // Where each array's data is, for the checks of values below.
  struct ArrayLocation
  {
    bool        found{ false };
    bool        ascii{ false };
    std::size_t pos{ 0 };
    bool        base64{ true };
  };
  std::vector<ArrayLocation> locations(tags.size());

  std::map<std::pair<std::ptrdiff_t, std::string>, int> arrayNames;
  for (const SMSMXMLTag & tag : tags)
  {
    if (tag.name != "DataArray" && tag.name != "Array")
    {
      continue;
    }
    ArrayLocation &   location = locations[static_cast<std::size_t>(&tag - tags.data())];
    const std::string container = tag.parent >= 0 ? tags[static_cast<std::size_t>(tag.parent)].name : "";
    const auto        name = tag.attributes.find("Name");
    if (name != tag.attributes.end() && ++arrayNames[{ tag.parent, name->second }] == 2)
    {
      // VTK allocates one output array per name, then reads each element into the array at its position.
      corrupt("two arrays in <" + container.substr(0, 40) + "> are named '" + name->second.substr(0, 60) + "'");
    }
    const auto type = tag.attributes.find("type");
    bool       known = false;
    for (const char * typeName : knownTypes)
    {
      known = known || (type != tag.attributes.end() && type->second == typeName);
    }
    if (!known)
    {
      corrupt("an array element <" + tag.name + "> has " +
              (type == tag.attributes.end() ? std::string("no type")
                                            : "the unknown type '" + type->second.substr(0, 40) + "'") +
              " (VTK array types are Int8 to UInt64, Float32, Float64, String and Bit)");
    }
    double     tuples = 0.0;
    double     components = 1.0;
    const auto t = tag.attributes.find("NumberOfTuples");
    const auto c = tag.attributes.find("NumberOfComponents");
    if (c != tag.attributes.end() && (!ParseCount(c->second, components) || components < 0.0 || components > 4096.0))
    {
      corrupt("an array declares NumberOfComponents=\"" + c->second.substr(0, 30) + "\"");
    }
    if (t != tag.attributes.end() &&
        (!ParseCount(t->second, tuples) || tuples < 0.0 || tuples * std::max(components, 1.0) > limit))
    {
      corrupt("an array declares NumberOfTuples=\"" + t->second.substr(0, 30) +
              "\", not a whole number a file of this size can hold");
    }
    // The values VTK allocates for the array: field data arrays by their NumberOfTuples, point and cell data
    // arrays by the piece's counts.
    double allocated = tuples;
    if (container == "PointData")
    {
      allocated = numberOfPoints;
    }
    else if (container == "CellData")
    {
      allocated = numberOfCells;
    }
    allocated *= std::max(components, 1.0);
    if (type->second == "String" && container != "FieldData" && container != "PointData" && container != "CellData")
    {
      corrupt("the string array '" + ArrayName(tag) + "' is in <" + container.substr(0, 40) +
              ">, where VTK expects numbers");
    }

    // Where VTK reads the data (vtkXMLReader::ReadArrayValues): appended when the element has an offset,
    // whatever its format says; else inline, binary (base64) for format="binary" and ASCII otherwise.
    // Binary data starts with a header of sizes (header_type words): uncompressed, the byte count; compressed,
    // the block count, the block size, the last block's size, then each block's compressed size.
    const auto  format = tag.attributes.find("format");
    std::size_t headerPos = std::string::npos;
    bool        base64 = true;
    const auto  o = tag.attributes.find("offset");
    if (o != tag.attributes.end())
    {
      if (appendedStart == std::string::npos)
      {
        corrupt("the array '" + ArrayName(tag) + "' has an offset into appended data, but there is no <AppendedData>");
      }
      double offset = 0.0;
      if (!ParseCount(o->second, offset) || offset < 0.0 ||
          offset >= static_cast<double>(contents.size() - appendedStart))
      {
        corrupt("an appended array has a missing or out-of-range offset");
      }
      headerPos = appendedStart + static_cast<std::size_t>(offset);
      base64 = appendedBase64;
    }
    else if (format != tag.attributes.end() && format->second == "binary")
    {
      headerPos = SkipXMLSpace(contents, tag.contentStart); // VTK skips the blanks before inline data
    }
    location.found = true;
    location.ascii = headerPos == std::string::npos;
    location.pos = location.ascii ? SkipXMLSpace(contents, tag.contentStart) : headerPos;
    location.base64 = base64;
    if (headerPos == std::string::npos)
    {
      if (type->second == "String")
      {
        // ASCII string arrays are character codes, read as VTK reads them (operator>> into a short, C locale,
        // stopping at the first failure); each 0 ends a string.
        const std::size_t  dataStart = SkipXMLSpace(contents, tag.contentStart);
        const std::size_t  dataEnd = std::min(contents.find('<', dataStart), contents.size());
        std::istringstream codes(contents.substr(dataStart, dataEnd - dataStart));
        codes.imbue(std::locale::classic());
        short       code = 0;
        std::size_t strings = 0;
        bool        open = false;
        while (codes >> code)
        {
          open = code != 0;
          strings += open ? 0 : 1;
        }
        strings += open ? 1 : 0;
        if (static_cast<double>(strings) > allocated)
        {
          corrupt("the string array '" + ArrayName(tag) + "' holds " + std::to_string(strings) +
                  " strings, more than its " + std::to_string(static_cast<long long>(allocated)) + " values");
        }
      }
      continue;
    }
    const std::size_t          words = compressed ? 3 : 1;
    std::vector<unsigned char> bytes;
    if (base64)
    {
      if (!DecodeBase64Prefix(contents, headerPos, words * headerBytes, bytes))
      {
        corrupt("the binary data of the array '" + ArrayName(tag) + "' does not start with a base64 header");
      }
    }
    else
    {
      if (headerPos + words * headerBytes > contents.size())
      {
        corrupt("an appended array's header lies past the end of the file");
      }
      bytes.assign(contents.begin() + static_cast<std::ptrdiff_t>(headerPos),
                   contents.begin() + static_cast<std::ptrdiff_t>(headerPos + words * headerBytes));
    }
    double header[3] = { 0.0, 0.0, 0.0 };
    for (std::size_t w = 0; w < words; ++w)
    {
      header[w] = static_cast<double>(ReadWord(bytes.data() + w * headerBytes, headerBytes, bigEndian));
    }
    const bool tooLarge = compressed ? (header[0] > limit || header[1] > limit || header[2] > limit ||
                                        header[0] * header[1] > limit || header[2] > std::max(header[1], 0.0))
                                     : header[0] > limit;
    if (tooLarge)
    {
      corrupt("the binary header of an array declares more data than a file of this size can hold");
    }
    if (compressed)
    {
      // vtkXMLDataParser::ReadBlock allocates each block's compressed size as declared: every one must lie in
      // the file, and so must the list of them.
      if (header[0] * static_cast<double>(headerBytes) > static_cast<double>(contents.size()))
      {
        corrupt("the compression header of the array '" + ArrayName(tag) + "' lists more blocks than the file holds");
      }
      const std::size_t          headerSize = (3 + static_cast<std::size_t>(header[0])) * headerBytes;
      std::vector<unsigned char> sizes;
      if (base64 ? DecodeBase64Stream(contents, headerPos, headerSize, sizes) == std::string::npos
                 : headerPos + headerSize > contents.size())
      {
        corrupt("the compression header of the array '" + ArrayName(tag) + "' is cut short");
      }
      if (!base64)
      {
        sizes.assign(contents.begin() + static_cast<std::ptrdiff_t>(headerPos),
                     contents.begin() + static_cast<std::ptrdiff_t>(headerPos + headerSize));
      }
      double total = 0.0;
      for (std::size_t b = 3; b * headerBytes < headerSize; ++b)
      {
        total += static_cast<double>(ReadWord(sizes.data() + b * headerBytes, headerBytes, bigEndian));
      }
      if (total > static_cast<double>(contents.size()))
      {
        corrupt("the compression header of the array '" + ArrayName(tag) +
                "' declares more compressed data than the file holds");
      }
    }
    // VTK 9.1 writes past the end of a string array whose data holds more strings than the array's values.
    if (type->second == "String")
    {
      SMSMBinaryLayout layout;
      layout.headerBytes = headerBytes;
      layout.compressed = compressed;
      layout.zlib = compressed;
      layout.bigEndian = bigEndian;
      layout.limit = limit;
      std::size_t strings = 0;
      if (!CountBinaryStrings(contents, headerPos, base64, layout, strings))
      {
        corrupt("the data of the string array '" + ArrayName(tag) + "' cannot be decoded");
      }
      if (static_cast<double>(strings) > allocated)
      {
        corrupt("the string array '" + ArrayName(tag) + "' holds " + std::to_string(strings) +
                " strings, more than its " + std::to_string(static_cast<long long>(allocated)) + " values");
      }
    }
  }

  // VTK allocates each cell block's connectivity from the last value of its "offsets" array
  // (vtkXMLUnstructuredDataReader::ReadCellArray) before it reads the connectivity: an offset beyond the
  // connectivity data the file holds would allocate that much.
  SMSMBinaryLayout layout;
  layout.headerBytes = headerBytes;
  layout.compressed = compressed;
  layout.zlib = compressed;
  layout.bigEndian = bigEndian;
  layout.limit = limit;
  // The values of an integer array: all of them, or the first maximumValues.
  auto readValues = [&](std::size_t index, const std::string & what, std::size_t maximumValues) {
    const SMSMXMLTag &    tag = tags[index];
    const ArrayLocation & location = locations[index];
    const std::string     type = tag.attributes.at("type");
    const std::size_t     word = IntegerTypeBytes(type);
    if (word == 0)
    {
      corrupt("the " + what + " are of type " + type.substr(0, 20) + ", not integers");
    }
    std::vector<double> values;
    if (location.ascii)
    {
      const std::size_t  dataEnd = std::min(contents.find('<', location.pos), contents.size());
      std::istringstream in(contents.substr(location.pos, dataEnd - location.pos));
      in.imbue(std::locale::classic());
      double value = 0.0;
      while (values.size() < maximumValues && in >> value)
      {
        values.push_back(value);
      }
      return values;
    }
    std::vector<unsigned char> bytes;
    if (!DecodeBinaryArray(contents, location.pos, location.base64, layout, bytes))
    {
      corrupt("the " + what + " cannot be decoded");
    }
    const bool signedType = type[0] == 'I';
    for (std::size_t k = 0; k + word <= bytes.size() && values.size() < maximumValues; k += word)
    {
      const std::uint64_t raw = ReadWord(bytes.data() + k, word, bigEndian);
      double              value = static_cast<double>(raw);
      if (signedType && word < 8 && (raw >> (8 * word - 1)) != 0)
      {
        value -= std::ldexp(1.0, static_cast<int>(8 * word));
      }
      else if (signedType && word == 8)
      {
        value = static_cast<double>(static_cast<std::int64_t>(raw));
      }
      values.push_back(value);
    }
    return values;
  };
  const SMSMXMLTag * piece = nullptr;
  for (const SMSMXMLTag & tag : tags)
  {
    piece = tag.name == "Piece" ? &tag : piece;
  }
  for (const char * block : { "Verts", "Lines", "Strips", "Polys" })
  {
    double cellCount = 0.0;
    if (piece == nullptr || piece->attributes.count(std::string("NumberOf") + block) == 0 ||
        !ParseCount(piece->attributes.at(std::string("NumberOf") + block), cellCount) || cellCount <= 0.0)
    {
      continue;
    }
    std::ptrdiff_t container = -1;
    std::ptrdiff_t offsets = -1;
    std::ptrdiff_t connectivity = -1;
    for (std::size_t i = 0; i < tags.size(); ++i)
    {
      container = tags[i].name == block ? static_cast<std::ptrdiff_t>(i) : container;
    }
    for (std::size_t i = 0; i < tags.size() && container >= 0; ++i)
    {
      const auto name = tags[i].attributes.find("Name");
      if (tags[i].parent != container || !locations[i].found || name == tags[i].attributes.end())
      {
        continue;
      }
      offsets = offsets < 0 && name->second == "offsets" ? static_cast<std::ptrdiff_t>(i) : offsets;
      connectivity = connectivity < 0 && name->second == "connectivity" ? static_cast<std::ptrdiff_t>(i) : connectivity;
    }
    if (offsets < 0 || connectivity < 0)
    {
      continue; // VTK reports the missing array before it allocates anything
    }
    const std::string where = std::string("<") + block + ">";
    const auto        offsetValues =
      readValues(static_cast<std::size_t>(offsets), "offsets of " + where, static_cast<std::size_t>(cellCount) + 1);
    const double largest = offsetValues.empty() ? 0.0 : *std::max_element(offsetValues.begin(), offsetValues.end());
    const auto   connectivityValues = readValues(static_cast<std::size_t>(connectivity),
                                               "connectivity of " + where,
                                               static_cast<std::size_t>(std::max(0.0, std::min(largest, limit))) + 1);
    if (largest > static_cast<double>(connectivityValues.size()))
    {
      std::ostringstream reach;
      reach << std::setprecision(15) << largest;
      corrupt("the offsets of " + where + " reach " + reach.str() + ", beyond its " +
              std::to_string(connectivityValues.size()) + " connectivity values");
    }
  }
}

StableMassSpringModel::Pointer
ReadWithVTK(vtkXMLPolyDataReader * reader, const std::string & source)
{
  std::string messages;
  {
    ScopedOutputCapture capture;
    reader->Update();
    messages = capture.Text();
  }
  if (reader->GetErrorCode() != 0 || messages.find("ERROR") != std::string::npos ||
      messages.find("rror") != std::string::npos)
  {
    std::string reason = messages.empty() ? std::string("VTK could not parse it") : FirstLine(messages);
    itkGenericExceptionMacro("Cannot read model file '" << source << "': it is not a valid VTK XML PolyData file ("
                                                        << reason << "); it may be truncated or corrupt.");
  }
  return SMSMPolyDataToModel(reader->GetOutput(), source);
}
} // namespace

StableMassSpringModel::Pointer
ReadStableMassSpringModel(const std::string & fileName)
{
  if (fileName.empty())
  {
    itkGenericExceptionMacro("No model file name given.");
  }
  if (!itksys::SystemTools::FileExists(fileName, true))
  {
    itkGenericExceptionMacro("Cannot read model file '" << fileName << "': no such file.");
  }
  // Read the bytes ourselves: VTK's reader reports a missing or empty file only through its error output.
  std::ifstream in(fileName, std::ios::binary);
  if (!in)
  {
    itkGenericExceptionMacro("Cannot read model file '" << fileName << "': it cannot be opened.");
  }
  std::ostringstream contents;
  contents << in.rdbuf();
  return ParseStableMassSpringModel(contents.str(), fileName);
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
  CheckDeclaredSizes(fileContents, sourceName);
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->ReadFromInputStringOn();
  reader->SetInputString(fileContents);
  return ReadWithVTK(reader, sourceName);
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

  static std::atomic<unsigned long> counter{ 0 };
  const std::string                 temporary =
    m_FileName + ".writing-" + std::to_string(static_cast<long>(::getpid())) + "-" + std::to_string(counter++);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(temporary.c_str());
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
    std::remove(temporary.c_str());
    itkExceptionMacro("Cannot write model file '"
                      << m_FileName
                      << "': " << (messages.empty() ? std::string("VTK's writer failed") : FirstLine(messages))
                      << " (is the folder there and writable?)");
  }
  if (std::rename(temporary.c_str(), m_FileName.c_str()) != 0)
  {
    std::remove(temporary.c_str());
    itkExceptionMacro("Cannot write model file '" << m_FileName << "': renaming the temporary file failed.");
  }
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

} // end namespace itk
