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

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <unistd.h>

namespace itk {
namespace {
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
  }
  ~ScopedOutputCapture() { vtkOutputWindow::SetInstance(m_Previous); }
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
    m.polarity = static_cast<int>(polarity->GetComponent(i, 0));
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

namespace {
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
