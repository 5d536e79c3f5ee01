/*=========================================================================
 *
 *  StableMassSpringModels: the compiled part of the Python package (smsm._core)
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The pure-Python layer (smsm/__init__.py) converts nibabel images and NumPy arrays into the plain form this
// module takes: a float32 array indexed [i, j, k] in ITK index order (Fortran order, x fastest, which is ITK's
// buffer order) and the grid's spacing, origin and direction in ITK's LPS physical space. Everything here works
// on that form; no RAS/LPS conversion happens in C++.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "itkAffineTransform.h"
#include "itkMatrixOffsetTransformBase.h"
#include "itkMultiThreaderBase.h"
#include "itkSMSMImageIO.h"
#include "itkSMSMMessage.h"
#include "itkSMSMGenerationSettings.h"
#include "itkSMSMOptionRanges.h"
#include "itkSMSMSegmentationSettings.h"
#include "itkSMSMLandmarkFile.h"
#include "itkSMSMPhantom.h"
#include "itkSMSMRegistrationFilter.h"
#include "itkSMSMSurfaceFile.h"
#include "itkSMSMSegmentationMetrics.h"
#include "itkSMSMTransformFile.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"
#include "itkStableMassSpringModelGenerator.h"
#include "smsmPythonStructures.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <functional>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#ifndef SMSM_VERSION
#  define SMSM_VERSION "unknown"
#endif

namespace py = pybind11;

namespace
{
using ImageType = itk::Image<float, 3>;
using MaskType = itk::Image<unsigned char, 3>;
using ModelType = itk::StableMassSpringModel;
using GeneratorType = itk::StableMassSpringModelGenerator<ImageType, ImageType>;
using RegistrationType = itk::SMSMRegistrationFilter<ImageType, MaskType>;
using FloatArray = py::array_t<float, py::array::f_style | py::array::forcecast>;
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/** A model held by Python, with the file it was read from (empty when it was made in memory). */
struct PyModel
{
  ModelType::Pointer model;
  std::string        file;
};

/** An image in the plain form of this module. */
struct Grid
{
  std::array<double, 3> spacing{ { 1.0, 1.0, 1.0 } };
  std::array<double, 3> origin{ { 0.0, 0.0, 0.0 } };
  std::array<double, 9> direction{ { 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 } };
};

Grid
GridFromPython(const DoubleArray & spacing, const DoubleArray & origin, const DoubleArray & direction)
{
  if (spacing.size() != 3 || origin.size() != 3 || direction.size() != 9)
  {
    throw py::value_error("spacing and origin need 3 values and direction 3 x 3");
  }
  Grid grid;
  for (unsigned int d = 0; d < 3; ++d)
  {
    grid.spacing[d] = spacing.data()[d];
    grid.origin[d] = origin.data()[d];
    if (!std::isfinite(grid.spacing[d]) || grid.spacing[d] <= 0.0)
    {
      throw py::value_error("spacing must be finite and positive along every axis");
    }
    // As for image files: NIfTI (and nibabel's float32 headers) hold at most float32's 3.4e38.
    if (grid.spacing[d] > std::numeric_limits<float>::max())
    {
      throw py::value_error("spacing must be at most 3.4e+38 (the largest a NIfTI file holds)");
    }
    if (!std::isfinite(grid.origin[d]) || std::fabs(grid.origin[d]) > std::numeric_limits<float>::max())
    {
      throw py::value_error("origin must be finite and at most 3.4e+38 in magnitude");
    }
  }
  for (unsigned int i = 0; i < 9; ++i)
  {
    grid.direction[i] = direction.data()[i];
    if (!std::isfinite(grid.direction[i]))
    {
      throw py::value_error("direction must be finite");
    }
  }
  return grid;
}

template <typename TImage>
void
ApplyGrid(TImage * image, const Grid & grid)
{
  typename TImage::SpacingType   spacing;
  typename TImage::PointType     origin;
  typename TImage::DirectionType direction;
  for (unsigned int r = 0; r < 3; ++r)
  {
    spacing[r] = grid.spacing[r];
    origin[r] = grid.origin[r];
    for (unsigned int c = 0; c < 3; ++c)
    {
      direction[r][c] = grid.direction[3 * r + c];
    }
  }
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction); // throws for a singular matrix
}

/** A float image from an [i, j, k] array (copied) and its grid. */
ImageType::Pointer
MakeImage(const FloatArray & data, const Grid & grid)
{
  if (data.ndim() != 3)
  {
    throw py::value_error("an image must have 3 dimensions, this one has " + std::to_string(data.ndim()));
  }
  ImageType::SizeType size;
  for (unsigned int d = 0; d < 3; ++d)
  {
    if (data.shape(d) < 1)
    {
      throw py::value_error("an image must have at least one voxel along every axis");
    }
    size[d] = static_cast<itk::SizeValueType>(data.shape(d));
  }
  auto image = ImageType::New();
  image->SetRegions(ImageType::RegionType(size));
  ApplyGrid(image.GetPointer(), grid);
  image->Allocate();
  std::memcpy(image->GetBufferPointer(), data.data(), sizeof(float) * static_cast<std::size_t>(data.size()));
  return image;
}


/** The voxels of an image as an [i, j, k] array (copied). */
template <typename TPixel>
py::array_t<TPixel, py::array::f_style>
ToArray(const itk::Image<TPixel, 3> * image)
{
  const auto                              size = image->GetLargestPossibleRegion().GetSize();
  py::array_t<TPixel, py::array::f_style> out(
    { static_cast<py::ssize_t>(size[0]), static_cast<py::ssize_t>(size[1]), static_cast<py::ssize_t>(size[2]) });
  std::memcpy(out.mutable_data(), image->GetBufferPointer(), sizeof(TPixel) * size[0] * size[1] * size[2]);
  return out;
}

/** spacing, origin, direction (LPS) of an ITK image, as NumPy arrays. */
template <typename TImage>
py::tuple
GridToPython(const TImage * image)
{
  py::array_t<double> spacing(3);
  py::array_t<double> origin(3);
  py::array_t<double> direction({ 3, 3 });
  auto                s = spacing.mutable_unchecked<1>();
  auto                o = origin.mutable_unchecked<1>();
  auto                m = direction.mutable_unchecked<2>();
  for (unsigned int r = 0; r < 3; ++r)
  {
    s(r) = image->GetSpacing()[r];
    o(r) = image->GetOrigin()[r];
    for (unsigned int c = 0; c < 3; ++c)
    {
      m(r, c) = image->GetDirection()[r][c];
    }
  }
  return py::make_tuple(spacing, origin, direction);
}

/** Sets ITK's global thread counts for the lifetime of the object (0: leave them), as `smsm --threads N`
 * does for the whole program; the previous values come back afterwards. One call at a time changes them: the
 * lock is taken without the GIL (a call holding it could wait for one whose observer needs the GIL), and it is
 * recursive (a progress callable may start another call). */
class ThreadScope
{
public:
  explicit ThreadScope(int threads)
      : m_Threads(threads)
  {
    if (m_Threads > 0)
    {
      {
        py::gil_scoped_release release;
        m_Lock = std::unique_lock<std::recursive_mutex>(Mutex());
      }
      m_Default = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
      m_Maximum = itk::MultiThreaderBase::GetGlobalMaximumNumberOfThreads();
      itk::MultiThreaderBase::SetGlobalMaximumNumberOfThreads(static_cast<itk::ThreadIdType>(m_Threads));
      itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(static_cast<itk::ThreadIdType>(m_Threads));
    }
  }
  ~ThreadScope()
  {
    if (m_Threads > 0)
    {
      itk::MultiThreaderBase::SetGlobalMaximumNumberOfThreads(m_Maximum);
      itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(m_Default);
    }
  }
  ThreadScope(const ThreadScope &) = delete;
  ThreadScope &
  operator=(const ThreadScope &) = delete;

private:
  static std::recursive_mutex &
  Mutex()
  {
    static std::recursive_mutex mutex;
    return mutex;
  }
  int                                    m_Threads;
  std::unique_lock<std::recursive_mutex> m_Lock;
  itk::ThreadIdType                      m_Default{ 0 };
  itk::ThreadIdType                      m_Maximum{ 0 };
};

/** Observes a filter while it runs without the GIL: on its progress events it calls the Python progress
 * callable with the fraction done, and it checks for Ctrl-C (PyErr_CheckSignals, at most every 20 ms when no
 * callable is given). The GIL is taken only inside the observer. A signal or an exception of the callable
 * aborts the filter (AbortGenerateDataOn: it stops at its next check and throws itk::ProcessAborted); Run()
 * then raises the Python exception (KeyboardInterrupt for Ctrl-C) instead. */
class PythonObserver
{
public:
  /** `stage` names the part of the work at a fraction done ("region marking", "adaptation", ...). */
  PythonObserver(itk::ProcessObject * filter, py::object progress, std::function<std::string(double)> stage)
      : m_Filter(filter)
      , m_Progress(std::move(progress))
      , m_Stage(std::move(stage))
  {
    const auto onProgress = [this](const itk::EventObject &) { this->Observe(true); };
    const auto onIteration = [this](const itk::EventObject &) { this->Observe(false); };
    m_Filter->AddObserver(itk::ProgressEvent(), onProgress);
    m_Filter->AddObserver(itk::IterationEvent(), onIteration);
  }

  /** Update() (or `work`, which updates the filter) without the GIL; then the Python error of the observer, if any,
   * else the work's exception. */
  void
  Run(const std::function<void()> & work = {})
  {
    std::exception_ptr failure;
    {
      py::gil_scoped_release release;
      try
      {
        work ? work() : m_Filter->Update();
      }
      catch (...)
      {
        failure = std::current_exception();
      }
    }
    m_Filter->RemoveAllObservers();
    if (m_PythonError)
    {
      std::rethrow_exception(m_PythonError);
    }
    if (failure)
    {
      std::rethrow_exception(failure);
    }
  }

private:
  void
  Observe(bool progressEvent)
  {
    // Steps of the generator may run at the same time and report from several threads.
    const std::lock_guard<std::mutex> lock(m_Mutex);
    if (m_PythonError)
    {
      m_Filter->AbortGenerateDataOn();
      return;
    }
    const bool call = progressEvent && !m_Progress.is_none();
    const auto now = std::chrono::steady_clock::now();
    if (!call && now - m_LastCheck < std::chrono::milliseconds(20))
    {
      return;
    }
    m_LastCheck = now;
    py::gil_scoped_acquire gil;
    try
    {
      if (PyErr_CheckSignals() != 0)
      {
        throw py::error_already_set();
      }
      if (call)
      {
        const double fraction = static_cast<double>(m_Filter->GetProgress());
        m_Progress(fraction, m_Stage(fraction));
      }
    }
    catch (...)
    {
      m_PythonError = std::current_exception();
      m_Filter->AbortGenerateDataOn();
    }
  }

  itk::ProcessObject *                  m_Filter;
  py::object                            m_Progress;
  std::function<std::string(double)>    m_Stage;
  std::exception_ptr                    m_PythonError;
  std::mutex                            m_Mutex;
  std::chrono::steady_clock::time_point m_LastCheck{};
};

// ---------------------------------------------------------------------------------------------------------
// Settings: the Python layer checks the kinds of the keywords of a settings table and passes a dict of plain
// values (float or int for numbers, str for choices, bool for flags); the library validates them.

void
StoreSettings(itk::SMSMSettings & settings, const py::dict & params)
{
  for (const auto & item : params)
  {
    const auto name = item.first.cast<std::string>();
    if (item.second.is_none())
    {
      continue;
    }
    const itk::SMSMSetting & entry = settings.Entry(name);
    switch (entry.kind)
    {
      case itk::SMSMSetting::Kind::Flag:
        settings.SetFlag(name, item.second.cast<bool>());
        break;
      case itk::SMSMSetting::Kind::Choice:
        settings.SetChoice(name, item.second.cast<std::string>());
        break;
      case itk::SMSMSetting::Kind::List:
        settings.SetList(name, item.second.cast<std::vector<double>>());
        break;
      default:
        settings.SetNumber(name, item.second.cast<double>());
        break;
    }
  }
}

bool
Has(const py::dict & params, const char * key)
{
  return params.contains(key) && !params[key].is_none();
}

double
Number(const py::dict & params, const char * key)
{
  return params[key].cast<double>();
}

void
RejectUnknown(const py::dict & params, const std::vector<std::string> & known)
{
  for (const auto & item : params)
  {
    const auto key = item.first.cast<std::string>();
    if (std::find(known.begin(), known.end(), key) == known.end())
    {
      throw py::value_error("unknown parameter '" + key + "'");
    }
  }
}

/** The rows of a settings table for the Python layer. */
py::list
SettingsTable(const std::vector<itk::SMSMSetting> & table)
{
  py::list rows;
  for (const itk::SMSMSetting & entry : table)
  {
    py::dict row;
    row["name"] = entry.name;
    row["option"] = itk::SMSMSettingOption(entry.name);
    row["kind"] = entry.kind == itk::SMSMSetting::Kind::Number
                    ? "number"
                    : (entry.kind == itk::SMSMSetting::Kind::Choice
                         ? "choice"
                         : (entry.kind == itk::SMSMSetting::Kind::List ? "list" : "flag"));
    row["minimum"] = entry.range.minimum;
    row["maximum"] = entry.range.maximum;
    row["minimum_open"] = entry.range.minimumOpen;
    row["whole"] = entry.range.whole;
    row["choices"] = entry.choices;
    row["default"] = entry.defaultValue;
    row["default_text"] = entry.defaultText;
    row["unit"] = entry.unit;
    row["documentation"] = entry.documentation;
    row["excludes"] = entry.excludes;
    rows.append(row);
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------------------
// Model

std::string
KindName(ModelType::GroupKind kind)
{
  std::ostringstream text;
  text << kind;
  return text.str();
}

/** The statistics `smsm info --json` prints, as a dict with the same keys and values. */
py::dict
ModelInfo(const PyModel & m)
{
  const ModelType &             model = *m.model;
  const ModelType::Statistics   stats = model.ComputeStatistics();
  const ModelType::SurfaceCheck surface = model.CheckSurface();
  py::dict                      info;
  info["file"] = m.file.empty() ? py::object(py::none()) : py::object(py::str(m.file));
  info["sensors"] = stats.sensors;
  info["springs"] = stats.springs;
  info["faces"] = stats.faces;
  info["groups"] = stats.groups;
  info["mean_degree"] = stats.meanDegree;
  info["inter_group_springs"] = stats.interGroupSprings;
  info["torsion_frame"] = itk::ToString(model.GetTorsionFrame());
  const auto fidelity = model.GetGenerationParameters().find("generator.fidelity_dice");
  info["fidelity_dice"] = fidelity == model.GetGenerationParameters().end()
                            ? py::object(py::none())
                            : py::object(py::float_(std::strtod(fidelity->second.c_str(), nullptr)));
  std::size_t profiled = 0;
  for (const auto & mass : model.GetMasses())
  {
    profiled += mass.profile.empty() ? 0 : 1;
  }
  info["contour_profiles"] = profiled;
  const ModelType::PlacementImage & placement = model.GetPlacementImage();
  if (placement.IsEmpty())
  {
    info["placement_image"] = py::none();
  }
  else
  {
    py::dict placementInfo;
    placementInfo["size"] =
      py::cast(std::vector<std::size_t>{ placement.size[0], placement.size[1], placement.size[2] });
    placementInfo["spacing_mm"] = placement.spacing[0];
    placementInfo["source"] = placement.fromMask ? "smoothed sample mask" : "sample image";
    // As `smsm info`: 16-bit intensities and an 8-bit mask, before the file's compression.
    placementInfo["bytes"] = 3 * placement.GetNumberOfVoxels();
    info["placement_image"] = placementInfo;
  }
  py::dict surfaceInfo;
  surfaceInfo["closed"] = surface.closed;
  surfaceInfo["manifold"] = surface.manifold;
  surfaceInfo["consistently_oriented"] = surface.consistentlyOriented;
  surfaceInfo["components"] = surface.components;
  surfaceInfo["euler_characteristic"] = surface.eulerCharacteristic;
  surfaceInfo["enclosed_volume_mm3"] = surface.enclosedVolume;
  info["surface"] = surfaceInfo;
  py::list perGroup;
  for (std::size_t g = 0; g < stats.perGroup.size(); ++g)
  {
    const auto & gs = stats.perGroup[g];
    py::dict     group;
    group["name"] = gs.name;
    group["kind"] = KindName(gs.kind);
    group["label"] = model.GetGroup(static_cast<ModelType::GroupIndexType>(g)).sourceLabel;
    group["sensors"] = gs.sensors;
    group["springs"] = gs.springs;
    group["links"] = gs.links;
    group["faces"] = gs.faces;
    group["mean_degree"] = gs.meanDegree;
    if (gs.faces > 0)
    {
      const auto groupSurface = model.CheckSurface(static_cast<ModelType::GroupIndexType>(g));
      group["closed"] = groupSurface.closed;
      group["manifold"] = groupSurface.manifold;
    }
    perGroup.append(group);
  }
  info["per_group"] = perGroup;
  info["generation_parameters"] = model.GetGenerationParameters();
  return info;
}

py::array_t<double>
Masses(const PyModel & m)
{
  const auto &        masses = m.model->GetMasses();
  py::array_t<double> out({ static_cast<py::ssize_t>(masses.size()), static_cast<py::ssize_t>(3) });
  auto                a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < masses.size(); ++i)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      a(i, d) = masses[i].position[d];
    }
  }
  return out;
}

void
SetMasses(PyModel & m, const DoubleArray & positions)
{
  auto & masses = m.model->GetMasses();
  if (positions.ndim() != 2 || positions.shape(0) != static_cast<py::ssize_t>(masses.size()) || positions.shape(1) != 3)
  {
    throw py::value_error("masses must be an array of shape (" + std::to_string(masses.size()) + ", 3)");
  }
  const auto a = positions.unchecked<2>();
  for (py::ssize_t i = 0; i < positions.shape(0); ++i)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (!std::isfinite(a(i, d)))
      {
        throw py::value_error("masses must be finite");
      }
    }
  }
  for (std::size_t i = 0; i < masses.size(); ++i)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      masses[i].position[d] = a(i, d);
    }
  }
  m.model->Modified();
}

/** One value per mass, per spring or per face, as a NumPy array of shape (n) or (n, width). */
template <typename T, typename TItems, typename TGet>
py::array_t<T>
PerItem(const TItems & items, unsigned int width, TGet get)
{
  std::vector<py::ssize_t> shape{ static_cast<py::ssize_t>(items.size()) };
  if (width > 1)
  {
    shape.push_back(width);
  }
  py::array_t<T> out(shape);
  T *            data = out.mutable_data();
  for (std::size_t i = 0; i < items.size(); ++i)
  {
    for (unsigned int c = 0; c < width; ++c)
    {
      data[i * width + c] = get(items[i], c);
    }
  }
  return out;
}

PyModel
LoadModel(const std::string & path)
{
  PyModel m;
  {
    py::gil_scoped_release release;
    m.model = itk::ReadStableMassSpringModel(path);
  }
  m.file = path;
  return m;
}

void
SaveModel(PyModel & m, const std::string & path)
{
  {
    py::gil_scoped_release release;
    itk::WriteStableMassSpringModel(m.model, path);
  }
  m.file = path;
}

/** The model's closed surface (points (N, 3) float64 mm, triangles (F, 3) int64) in "lps" or "ras"; written to
 * `path` as well when it is not empty (.stl, .obj, .ply or .vtp; itk::SMSMWriteSurface). */
py::tuple
Surface(const PyModel & m, const std::string & coordinates, const std::string & path)
{
  const itk::SMSMCoordinates convention = itk::SMSMCoordinatesFromString(coordinates);
  itk::SMSMSurfaceMesh       mesh;
  {
    py::gil_scoped_release release;
    mesh = itk::SMSMExtractSurface(*m.model, convention);
    if (!path.empty())
    {
      itk::SMSMWriteSurface(*m.model, path, convention);
    }
  }
  py::array_t<double>       points({ static_cast<py::ssize_t>(mesh.points.size()), py::ssize_t{ 3 } });
  py::array_t<std::int64_t> triangles({ static_cast<py::ssize_t>(mesh.triangles.size()), py::ssize_t{ 3 } });
  auto                      p = points.mutable_unchecked<2>();
  auto                      t = triangles.mutable_unchecked<2>();
  for (std::size_t i = 0; i < mesh.points.size(); ++i)
  {
    for (py::ssize_t c = 0; c < 3; ++c)
    {
      p(i, c) = mesh.points[i][c];
    }
  }
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
  {
    for (py::ssize_t c = 0; c < 3; ++c)
    {
      t(i, c) = static_cast<std::int64_t>(mesh.triangles[i][c]);
    }
  }
  return py::make_tuple(points, triangles);
}

/** ITK's warnings, collected by the module's output window until the package takes them. */
std::vector<std::string> &
LibraryWarnings()
{
  static std::vector<std::string> lines;
  return lines;
}

std::mutex &
LibraryWarningsMutex()
{
  static std::mutex mutex;
  return mutex;
}

PyModel
CopyModel(const PyModel & m)
{
  PyModel copy;
  copy.model = ModelType::New();
  copy.model->DeepCopy(m.model);
  copy.file = m.file;
  return copy;
}

// ---------------------------------------------------------------------------------------------------------
// Images

/** The interrupt check of image reads (SMSMSetImageReadInterruptCheck): runs Python's signal handlers, in the
 * main thread. A KeyboardInterrupt stays pending in the thread's state and ReadImage raises it. */
bool
PythonSignalPending()
{
  const PyGILState_STATE state = PyGILState_Ensure();
  const bool             pending = PyErr_CheckSignals() != 0;
  PyGILState_Release(state);
  return pending;
}

py::tuple
ReadImage(const std::string & path, const std::string & seriesUID, bool allowIrregularSlices)
{
  ImageType::Pointer image;
  std::exception_ptr failure;
  {
    py::gil_scoped_release release;
    try
    {
      image = itk::SMSMReadImage<ImageType>(path, seriesUID, allowIrregularSlices);
    }
    catch (...)
    {
      failure = std::current_exception();
    }
  }
  if (failure)
  {
    if (PyErr_Occurred() != nullptr)
    {
      throw py::error_already_set(); // Ctrl-C during the read: KeyboardInterrupt
    }
    std::rethrow_exception(failure);
  }
  const py::tuple grid = GridToPython(image.GetPointer());
  return py::make_tuple(ToArray(image.GetPointer()), grid[0], grid[1], grid[2]);
}

// ---------------------------------------------------------------------------------------------------------
// Generation

/** Update() (or `work`) without the GIL, with the threads and the progress callable (named by the generator's
 * step). */
void
RunGeneration(GeneratorType *               generator,
              int                           threads,
              const py::object &            progress,
              const std::function<void()> & work = {})
{
  const ThreadScope threadScope(threads);
  if (threads > 0)
  {
    generator->SetNumberOfWorkUnits(static_cast<itk::ThreadIdType>(threads));
  }
  PythonObserver observer(generator, progress, [generator](double) {
    const std::string step = generator->GetCurrentStep();
    return step.empty() ? std::string("generate") : step;
  });
  observer.Run(work);
}

/** (model, details, regions) as the Python layer takes them; the model records the files it was made from. */
py::tuple
GenerationToPython(GeneratorType *                                          generator,
                   const std::vector<std::pair<std::string, std::string>> & files,
                   const ModelType *                                        set,
                   const std::vector<itk::SMSMStructureSummary> &           summaries)
{
  PyModel result;
  result.model = ModelType::New();
  result.model->DeepCopy(set != nullptr ? set : generator->GetOutput());
  for (const auto & file : files)
  {
    result.model->SetGenerationParameter("generator." + file.first, file.second);
  }
  py::dict details;
  details["sensor_spacing_mm"] = generator->GetEffectiveSensorSpacing();
  details["surface_edge_length_mm"] = generator->GetEffectiveSurfaceEdgeLength();
  details["object_thickness_mm"] = generator->GetObjectThickness();
  details["fidelity_dice"] = generator->GetFidelity();
  details["profiles"] = result.model->GetProfileSettings().IsEnabled();
  py::dict seconds;
  for (const auto & step : generator->GetStepTimes())
  {
    seconds[py::str(step.first)] = step.second;
  }
  details["seconds"] = seconds;
  if (set != nullptr)
  {
    details["structures"] = smsm::python::StructureSummariesToPython(summaries);
  }
  const auto * regions = set != nullptr ? nullptr : generator->GetRegions();
  py::object   regionArray = regions != nullptr ? py::object(ToArray(regions)) : py::object(py::none());
  return py::make_tuple(result, details, regionArray);
}

py::tuple
Generate(const FloatArray &  segmentationData,
         const DoubleArray & spacing,
         const DoubleArray & origin,
         const DoubleArray & direction,
         const py::object &  imageData,
         const py::dict &    params,
         int                 threads,
         const py::object &  progress)
{
  // The files the images came from are recorded in the model; the rest are settings.
  // A model of several structures (labels=[...]): one sub-model per label, assembled (itkSMSMStructureSet.h).
  py::dict                                         settingValues;
  py::dict                                         structureValues;
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto & item : params)
  {
    const auto name = item.first.cast<std::string>();
    if (name == "segmentation_file" || name == "image_file")
    {
      files.emplace_back(name, item.second.cast<std::string>());
    }
    else if (smsm::python::IsStructureSetSetting(name))
    {
      structureValues[item.first] = item.second;
    }
    else
    {
      settingValues[item.first] = item.second;
    }
  }
  itk::SMSMGenerationSettings   settings;
  itk::SMSMStructureSetSettings structureSettings;
  StoreSettings(settings, settingValues);
  StoreSettings(structureSettings, structureValues);
  structureSettings.ValidateSet();
  const Grid grid = GridFromPython(spacing, origin, direction);
  const auto segmentation = MakeImage(segmentationData, grid);
  settings.CheckModelSize(segmentation.GetPointer());
  auto generator = GeneratorType::New();
  generator->SetSegmentation(segmentation);
  if (!imageData.is_none())
  {
    generator->SetIntensityImage(MakeImage(imageData.cast<FloatArray>(), grid));
  }
  settings.ApplyTo(generator.GetPointer());
  const std::vector<int> labels =
    structureSettings.Requested() ? structureSettings.Labels(segmentation.GetPointer()) : std::vector<int>{};
  std::vector<itk::SMSMStructureSummary> summaries;
  ModelType::Pointer                     set;
  RunGeneration(
    generator, threads, progress, labels.empty() ? std::function<void()>{} : [&]() {
      set = itk::SMSMGenerateStructureSet(generator, labels, &summaries);
    });
  return GenerationToPython(generator, files, set, summaries);
}

// ---------------------------------------------------------------------------------------------------------
// Segmentation

/** A 4 x 4 homogeneous matrix (LPS, model points to image points) as an ITK affine transform. */
RegistrationType::TransformType::ConstPointer
MatrixTransform(const DoubleArray & matrix)
{
  if (matrix.ndim() != 2 || matrix.shape(0) != 4 || matrix.shape(1) != 4)
  {
    throw py::value_error("initial_transform must be a 4 x 4 matrix or a transform file name");
  }
  const auto m = matrix.unchecked<2>();
  for (unsigned int r = 0; r < 4; ++r)
  {
    for (unsigned int c = 0; c < 4; ++c)
    {
      if (!std::isfinite(m(r, c)))
      {
        throw py::value_error("initial_transform must be finite");
      }
    }
  }
  if (m(3, 0) != 0.0 || m(3, 1) != 0.0 || m(3, 2) != 0.0 || m(3, 3) != 1.0)
  {
    throw py::value_error("initial_transform must be an affine matrix: its last row must be 0, 0, 0, 1");
  }
  auto                                              transform = itk::AffineTransform<double, 3>::New();
  itk::AffineTransform<double, 3>::MatrixType       linear;
  itk::AffineTransform<double, 3>::OutputVectorType translation;
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      linear[r][c] = m(r, c);
    }
    translation[r] = m(r, 3);
  }
  transform->SetMatrix(linear);
  transform->SetTranslation(translation);
  return transform.GetPointer();
}

RegistrationType::PointListType
PointsFromPython(const DoubleArray & points, const char * what)
{
  if (points.ndim() != 2 || points.shape(1) != 3)
  {
    throw py::value_error(std::string(what) + " landmarks must be an array of shape (n, 3)");
  }
  RegistrationType::PointListType list;
  const auto                      a = points.unchecked<2>();
  for (py::ssize_t i = 0; i < points.shape(0); ++i)
  {
    RegistrationType::PointType p;
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (!std::isfinite(a(i, d)))
      {
        throw py::value_error(std::string(what) + " landmarks must be finite");
      }
      p[d] = a(i, d);
    }
    list.push_back(p);
  }
  return list;
}

/** The initial transform (a file name or a 4 x 4 matrix), checked against the model and the image. */
RegistrationType::TransformType::ConstPointer
InitialTransformFromPython(const py::object & initialTransform, const ModelType & model, const ImageType * image)
{
  if (py::isinstance<py::str>(initialTransform))
  {
    const auto fileName = initialTransform.cast<std::string>();
    const auto transform = itk::SMSMReadTransformFile(fileName);
    itk::SMSMSegmentationSettings::CheckInitialTransform(
      transform, model, image, "Initial transform '" + fileName + "'");
    return transform;
  }
  const auto transform = MatrixTransform(initialTransform.cast<DoubleArray>());
  itk::SMSMSegmentationSettings::CheckInitialTransform(transform, model, image, "The initial_transform matrix");
  return transform;
}

/** The landmarks (two files or two (n, 3) arrays), checked, on the filter. */
void
SetLandmarksFromPython(RegistrationType * filter, const py::object & landmarks)
{
  const auto pair = landmarks.cast<py::tuple>();
  if (pair.size() != 2)
  {
    throw py::value_error("landmarks must be a pair (model points, image points)");
  }
  RegistrationType::PointListType modelPoints;
  RegistrationType::PointListType imagePoints;
  std::string                     modelSource = "The model landmarks";
  std::string                     imageSource = "the image landmarks";
  if (py::isinstance<py::str>(pair[0]) && py::isinstance<py::str>(pair[1]))
  {
    modelSource = "Landmark file '" + pair[0].cast<std::string>() + "'";
    imageSource = "Landmark file '" + pair[1].cast<std::string>() + "'";
    modelPoints = itk::ReadSMSMLandmarks(pair[0].cast<std::string>());
    imagePoints = itk::ReadSMSMLandmarks(pair[1].cast<std::string>());
  }
  else
  {
    modelPoints = PointsFromPython(pair[0].cast<DoubleArray>(), "model");
    imagePoints = PointsFromPython(pair[1].cast<DoubleArray>(), "image");
  }
  itk::SMSMSegmentationSettings::CheckLandmarks(modelPoints, imagePoints, modelSource, imageSource);
  filter->SetLandmarks(modelPoints, imagePoints);
}

/** Update() without the GIL, with the threads and the progress callable; the warnings are returned, not printed
 * (ITK's switch is global, so it is restored afterwards). */
void
RunSegmentation(RegistrationType *            filter,
                int                           threads,
                const py::object &            progress,
                const std::function<void()> & work = {})
{
  const bool        warningDisplay = itk::Object::GetGlobalWarningDisplay();
  const ThreadScope threadScope(threads);
  itk::Object::SetGlobalWarningDisplay(false);
  if (threads > 0)
  {
    filter->SetNumberOfWorkUnits(static_cast<itk::ThreadIdType>(threads));
  }
  // The registration filter's progress: up to 0.1 the placement and the sensors' set-up, then the iterations up to
  // 0.9, then the voxelisation of the deformed surface (itkSMSMRegistrationFilter.hxx).
  PythonObserver observer(filter, progress, [](double fraction) {
    return std::string(fraction < 0.1 ? "placement" : (fraction < 0.9 ? "adaptation" : "voxelisation"));
  });
  try
  {
    observer.Run(work);
  }
  catch (...)
  {
    itk::Object::SetGlobalWarningDisplay(warningDisplay);
    throw;
  }
  itk::Object::SetGlobalWarningDisplay(warningDisplay);
}

py::dict
SegmentationToPython(RegistrationType * filter, const std::string & placement);

/** The result of a model of several structures: the label map, the deformed set, and per structure its result
 * (smsmPythonStructures.h). */
py::dict
StructureSetToPython(RegistrationType * filter, const itk::SMSMStructureSetResult & set, const std::string & placement)
{
  PyModel deformed;
  deformed.model = ModelType::New();
  deformed.model->DeepCopy(set.deformed.GetPointer());
  py::dict result;
  result["segmentation"] = ToArray(set.labels.GetPointer());
  result["model"] = deformed;
  smsm::python::StructureSetToPython(set, result);
  result["torsion_frame"] = itk::ToString(filter->GetTorsionFrame());
  result["placement"] = placement;
  result["automatic_placement"] = smsm::python::PlacementToPython(set.placement);
  return result;
}

py::dict
Segment(const PyModel &     model,
        const FloatArray &  imageData,
        const DoubleArray & spacing,
        const DoubleArray & origin,
        const DoubleArray & direction,
        const py::object &  initialTransform,
        const py::object &  landmarks,
        const py::dict &    params,
        int                 threads,
        const py::object &  progress)
{
  itk::SMSMSegmentationSettings settings;
  StoreSettings(settings, params);
  const bool given = !initialTransform.is_none() || !landmarks.is_none();
  const auto placement = settings.ResolvePlacement(given, model.model->HasPlacementImage());
  const auto image = MakeImage(imageData, GridFromPython(spacing, origin, direction));
  auto       filter = RegistrationType::New();
  filter->SetModel(model.model);
  filter->SetImage(image);
  settings.ApplyTo(filter.GetPointer(), placement.placement);
  if (!initialTransform.is_none())
  {
    filter->SetInitialTransform(InitialTransformFromPython(initialTransform, *model.model, image));
  }
  if (!landmarks.is_none())
  {
    SetLandmarksFromPython(filter, landmarks);
  }
  if (model.model->HasStructures())
  {
    itk::SMSMStructureSetResult set;
    RunSegmentation(filter, threads, progress, [&]() { set = itk::SMSMSegmentStructureSet(*model.model, filter); });
    py::dict result = StructureSetToPython(filter, set, placement.placement);
    result["note"] = placement.note;
    return result;
  }
  RunSegmentation(filter, threads, progress);
  itk::SMSMSegmentationSettings::CheckSegmentationNotEmpty(filter->GetSegmentation(), "The segmentation");
  py::dict result = SegmentationToPython(filter, placement.placement);
  result["note"] = placement.note;
  return result;
}

/** The result as the Python layer returns it (SegmentationResult). */
py::dict
SegmentationToPython(RegistrationType * filter, const std::string & placement)
{
  PyModel deformed;
  deformed.model = ModelType::New();
  deformed.model->DeepCopy(filter->GetOutputModel());
  py::dict result;
  result["segmentation"] = ToArray(filter->GetSegmentation());
  result["model"] = deformed;
  result["iterations"] = filter->GetNumberOfIterationsRun();
  result["converged"] = filter->GetConverged();
  result["status"] = std::string(filter->GetStatus());
  result["quality"] = smsm::python::QualityToPython(filter->GetQuality());
  result["seconds"] = filter->GetElapsedSeconds();
  result["max_displacement_mm"] = filter->GetLastMaximumDisplacement();
  result["torsion_frame"] = itk::ToString(filter->GetTorsionFrame());
  result["placement"] = placement;
  result["automatic_placement"] = placement == "auto"
                                    ? smsm::python::PlacementToPython(filter->GetAutomaticPlacementResult())
                                    : py::object(py::none());
  py::list           warnings;
  std::istringstream lines(filter->GetWarnings());
  for (std::string line; std::getline(lines, line);)
  {
    if (!line.empty())
    {
      warnings.append(line);
    }
  }
  result["warnings"] = warnings;
  return result;
}

// ---------------------------------------------------------------------------------------------------------
// Phantoms and metrics

std::array<double, 3>
Triple(const py::dict & params, const char * key, std::array<double, 3> fallback)
{
  if (!Has(params, key))
  {
    return fallback;
  }
  const auto values = params[key].cast<std::vector<double>>();
  if (values.size() == 1)
  {
    return { { values[0], values[0], values[0] } };
  }
  if (values.size() != 3)
  {
    throw py::value_error(std::string(key) + " must be one number or three");
  }
  return { { values[0], values[1], values[2] } };
}

py::dict
Phantom(const py::dict & params, bool anotherPatient)
{
  RejectUnknown(params,
                { "kind",
                  "seed",
                  "size",
                  "spacing",
                  "direction",
                  "scale",
                  "rotate",
                  "rotate_axis",
                  "translate",
                  "deform",
                  "defect",
                  "noise",
                  "blur",
                  "gaps" });
  itk::SMSMPhantomParameters p;
  const std::string          kind = Has(params, "kind") ? params["kind"].cast<std::string>() : "ventricle";
  if (kind == "ventricle" || kind == "lv")
  {
    p.kind = itk::SMSMPhantomKind::Ventricle;
  }
  else if (kind == "cartilage")
  {
    p.kind = itk::SMSMPhantomKind::Cartilage;
  }
  else
  {
    throw py::value_error("kind must be 'ventricle' (or 'lv') or 'cartilage', not '" + kind + "'");
  }
  if (Has(params, "seed"))
  {
    p.seed = params["seed"].cast<std::uint32_t>();
  }
  const std::array<double, 3> size = Triple(params, "size", { { 128.0, 128.0, 128.0 } });
  for (unsigned int d = 0; d < 3; ++d)
  {
    if (size[d] != std::floor(size[d]) || size[d] < 1.0 || size[d] > 1024.0)
    {
      throw py::value_error("size must be whole voxel counts from 1 to 1024");
    }
    p.size[d] = static_cast<unsigned int>(size[d]);
  }
  p.spacing = Triple(params, "spacing", p.spacing);
  if (Has(params, "direction"))
  {
    const DoubleArray direction = params["direction"].cast<DoubleArray>();
    if (direction.size() != 9)
    {
      throw py::value_error("direction must be a 3 x 3 matrix");
    }
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int c = 0; c < 3; ++c)
      {
        p.gridDirection[r][c] = direction.data()[3 * r + c];
      }
    }
  }
  if (Has(params, "scale"))
  {
    p.scale = Number(params, "scale");
  }
  if (Has(params, "rotate"))
  {
    p.rotationDegrees = Number(params, "rotate");
  }
  const auto axis = Triple(params, "rotate_axis", { { 1.0, 0.0, 0.0 } });
  p.rotationAxis = itk::SMSMPhantomVector(axis[0], axis[1], axis[2]);
  const auto shift = Triple(params, "translate", { { 0.0, 0.0, 0.0 } });
  p.translation = itk::SMSMPhantomVector(shift[0], shift[1], shift[2]);
  if (Has(params, "deform"))
  {
    p.deformation = Number(params, "deform");
  }
  if (Has(params, "defect"))
  {
    p.defectFraction = Number(params, "defect");
  }
  if (Has(params, "noise"))
  {
    p.noise = Number(params, "noise");
  }
  if (Has(params, "blur"))
  {
    p.blurFWHM = Number(params, "blur");
  }
  if (Has(params, "gaps"))
  {
    p.gaps = params["gaps"].cast<unsigned int>();
  }
  if (anotherPatient)
  {
    p = itk::SMSMAnotherPatient(p);
  }
  itk::SMSMPhantom phantom;
  {
    py::gil_scoped_release release;
    phantom = itk::MakeSMSMPhantom(p);
  }
  py::dict result;
  result["image"] = ToArray(phantom.image.GetPointer());
  result["segmentation"] = ToArray(phantom.segmentation.GetPointer());
  result["regions"] = ToArray(phantom.regions.GetPointer());
  const py::tuple grid = GridToPython(phantom.image.GetPointer());
  result["spacing"] = grid[0];
  result["origin"] = grid[1];
  result["direction"] = grid[2];
  result["parameters"] = phantom.parameters;
  const auto          landmarks = itk::SMSMPhantomLandmarks(phantom);
  py::array_t<double> points({ static_cast<py::ssize_t>(landmarks.size()), static_cast<py::ssize_t>(3) });
  auto                a = points.mutable_unchecked<2>();
  for (std::size_t i = 0; i < landmarks.size(); ++i)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      a(i, d) = landmarks[i][d];
    }
  }
  result["landmarks"] = points;
  result["landmark_names"] = itk::SMSMPhantomLandmarkNames(p.kind);
  return result;
}

py::dict
Evaluate(const FloatArray &  referenceData,
         const DoubleArray & referenceSpacing,
         const DoubleArray & referenceOrigin,
         const DoubleArray & referenceDirection,
         const FloatArray &  segmentationData,
         const DoubleArray & spacing,
         const DoubleArray & origin,
         const DoubleArray & direction,
         double              label)
{
  const auto reference =
    MakeImage(referenceData, GridFromPython(referenceSpacing, referenceOrigin, referenceDirection));
  const auto               segmentation = MakeImage(segmentationData, GridFromPython(spacing, origin, direction));
  itk::SMSMLabelEvaluation evaluation;
  {
    py::gil_scoped_release release;
    evaluation = itk::SMSMEvaluateSegmentation(reference, segmentation, label);
  }
  const auto metricsDict = [](const itk::SMSMSegmentationMetrics & metrics) {
    py::dict result;
    result["dice"] = metrics.dice;
    result["jaccard"] = metrics.jaccard;
    result["hausdorff_mm"] = metrics.hausdorff;
    result["hausdorff95_mm"] = metrics.hausdorff95;
    result["mean_surface_distance_mm"] = metrics.meanSurfaceDistance;
    result["reference_voxels"] = metrics.referenceVoxels;
    result["segmentation_voxels"] = metrics.segmentationVoxels;
    result["intersection_voxels"] = metrics.intersectionVoxels;
    return result;
  };
  py::dict result = metricsDict(evaluation.metrics);
  result["label"] = std::isnan(evaluation.label) ? py::object(py::none()) : py::object(py::float_(evaluation.label));
  py::list perLabel;
  for (const auto & entry : evaluation.perLabel)
  {
    py::dict one = metricsDict(entry.second);
    one["label"] = entry.first;
    perLabel.append(one);
  }
  result["per_label"] = perLabel;
  result["warnings"] = evaluation.warnings;
  return result;
}
/** A row of option_ranges: where a numeric parameter is given and its range. */
py::dict
RangeRow(const std::string &          command,
         const std::string &          option,
         const std::string &          function,
         const std::string &          name,
         const itk::SMSMNumberRange & range)
{
  py::dict row;
  row["command"] = command;
  row["option"] = option;
  row["function"] = function;
  row["name"] = name;
  row["minimum"] = range.minimum;
  row["maximum"] = range.maximum;
  row["minimum_open"] = range.minimumOpen;
  row["whole"] = range.whole;
  return row;
}

/** ITK's warnings as collected lines (take_warnings) and the library's errors as Python exceptions. */
void
BindMessages(py::module_ & m)
{
  m.def(
    "take_warnings",
    []() {
      const std::lock_guard<std::mutex> lock(LibraryWarningsMutex());
      std::vector<std::string>          lines;
      lines.swap(LibraryWarnings());
      return lines;
    },
    "The ITK warnings collected since the last call, one line each (and forgets them).");


  // Errors of the library carry the message the smsm program prints (after "smsm: error: ").
  py::register_exception_translator([](std::exception_ptr p) {
    try
    {
      if (p)
      {
        std::rethrow_exception(p);
      }
    }
    catch (const itk::InvalidArgumentError & e)
    {
      // Settings that contradict each other (placement = auto with landmarks): an argument error.
      PyErr_SetString(PyExc_ValueError, itk::SMSMOneLineMessage(e.GetDescription()).c_str());
    }
    catch (const itk::ExceptionObject & e)
    {
      PyErr_SetString(PyExc_RuntimeError, itk::SMSMOneLineMessage(e.GetDescription()).c_str());
    }
  });
}

/** The Model class: a model held in memory, its file and its arrays. */
void
BindModel(py::module_ & m)
{
  py::class_<PyModel>(m, "Model", "A Stable Mass-Spring Model held in memory (see smsm.Model).")
    .def_static("load", &LoadModel, py::arg("path"), "Reads a model file (.vtp).")
    .def("save", &SaveModel, py::arg("path"), "Writes the model file (.vtp); validates the model first.")
    .def("copy", &CopyModel, "A deep copy.")
    .def("surface",
         &Surface,
         py::arg("coordinates"),
         py::arg("path"),
         "The closed surface: (points (N, 3) mm, triangles (F, 3)) in 'lps' or 'ras'; also written to path unless it "
         "is empty.")
    .def_property_readonly(
      "file", [](const PyModel & model) { return model.file; }, "The file read or last written ('' if none).")
    .def("info", &ModelInfo, "The statistics of `smsm info --json`, as a dict.")
    .def_property("masses", &Masses, &SetMasses, "Mass positions, (N, 3) float64, mm, world (LPS).")
    .def_property_readonly(
      "mass_quality",
      [](const PyModel & model) -> py::object {
        const std::vector<float> & quality = model.model->GetMassQuality();
        if (quality.empty())
        {
          return py::none();
        }
        py::array_t<double> out(static_cast<py::ssize_t>(quality.size()));
        auto                a = out.mutable_unchecked<1>();
        for (std::size_t i = 0; i < quality.size(); ++i)
        {
          a(i) = quality[i];
        }
        return std::move(out);
      },
      "Per-mass quality in [0, 1] of a segmented model (None for a generated one).")
    .def_property_readonly(
      "springs",
      [](const PyModel & model) {
        return PerItem<std::int64_t>(model.model->GetSprings(), 2, [](const ModelType::Spring & s, unsigned int c) {
          return static_cast<std::int64_t>(c == 0 ? s.first : s.second);
        });
      },
      "Spring mass indices, (M, 2) int64.")
    .def_property_readonly(
      "faces",
      [](const PyModel & model) {
        return PerItem<std::int64_t>(model.model->GetFaces(), 3, [](const ModelType::Face & f, unsigned int c) {
          return static_cast<std::int64_t>(c == 0 ? f.a : (c == 1 ? f.b : f.c));
        });
      },
      "Face mass indices, (F, 3) int64.")
    .def_property_readonly(
      "mass_groups",
      [](const PyModel & model) {
        return PerItem<std::int64_t>(model.model->GetMasses(), 1, [](const ModelType::Mass & mass, unsigned int) {
          return static_cast<std::int64_t>(mass.group);
        });
      },
      "Sensor group of each mass, (N,) int64.")
    .def_property_readonly(
      "sensor_kinds",
      [](const PyModel & model) {
        return PerItem<std::uint8_t>(model.model->GetMasses(), 1, [](const ModelType::Mass & mass, unsigned int) {
          return static_cast<std::uint8_t>(mass.sensorKind);
        });
      },
      "Sensor kind of each mass, (N,) uint8: 0 intensity, 1 contour.")
    .def_property_readonly(
      "normals",
      [](const PyModel & model) {
        return PerItem<double>(
          model.model->GetMasses(), 3, [](const ModelType::Mass & mass, unsigned int c) { return mass.normal[c]; });
      },
      "Contour sensor normals, (N, 3) float64 (zero for intensity sensors).")
    .def_property_readonly(
      "target_intensities",
      [](const PyModel & model) {
        return PerItem<double>(
          model.model->GetMasses(), 1, [](const ModelType::Mass & mass, unsigned int) { return mass.targetIntensity; });
      },
      "Intensity sensor targets, (N,) float64.")
    .def_property_readonly(
      "rest_lengths",
      [](const PyModel & model) {
        return PerItem<double>(
          model.model->GetSprings(), 1, [](const ModelType::Spring & s, unsigned int) { return s.restLength; });
      },
      "Spring rest lengths, (M,) float64, mm.")
    .def_property_readonly(
      "rest_directions",
      [](const PyModel & model) {
        return PerItem<double>(
          model.model->GetSprings(), 3, [](const ModelType::Spring & s, unsigned int c) { return s.restDirection[c]; });
      },
      "Spring rest directions, (M, 3) float64 unit vectors.")
    .def_property_readonly(
      "stiffnesses",
      [](const PyModel & model) {
        return PerItem<double>(
          model.model->GetSprings(), 1, [](const ModelType::Spring & s, unsigned int) { return s.stiffness; });
      },
      "Spring stiffnesses, (M,) float64.")
    .def_property_readonly(
      "group_names",
      [](const PyModel & model) {
        std::vector<std::string> names;
        for (const auto & group : model.model->GetGroups())
        {
          names.push_back(group.name);
        }
        return names;
      },
      "Names of the sensor groups.")
    .def_property_readonly(
      "torsion_frame",
      [](const PyModel & model) { return itk::ToString(model.model->GetTorsionFrame()); },
      "Torsion frame: 'world', 'model' or 'mass'.");
}

/** The settings tables, their ranges and their check. */
void
BindSettings(py::module_ & m)
{
  m.def(
    "option_ranges",
    []() {
      py::list table;
      for (const itk::SMSMOptionRange & entry : itk::SMSMOptionRanges())
      {
        if (entry.pythonName[0] == '\0')
        {
          continue;
        }
        table.append(RangeRow(entry.command, entry.option, entry.pythonFunction, entry.pythonName, entry.range));
      }
      // The numeric settings of generation and segmentation, from their tables.
      for (const auto & function : { std::make_pair("generate", &itk::SMSMGenerationSettings::Table()),
                                     std::make_pair("segment", &itk::SMSMSegmentationSettings::Table()) })
      {
        for (const itk::SMSMSetting & entry : *function.second)
        {
          if (entry.kind != itk::SMSMSetting::Kind::Number)
          {
            continue;
          }
          table.append(
            RangeRow(function.first, itk::SMSMSettingOption(entry.name), function.first, entry.name, entry.range));
        }
      }
      return table;
    },
    "The ranges of the numeric parameters, shared with the smsm program: a list of dicts (command, option, "
    "function, name, minimum, maximum, minimum_open, whole).");
  m.def(
    "generation_settings",
    []() { return SettingsTable(itk::SMSMGenerationSettings::Table()); },
    "The settings of smsm.generate (itk::SMSMGenerationSettings::Table()): a list of dicts (name, option, kind, "
    "minimum, maximum, minimum_open, whole, choices, default, default_text, unit, documentation, excludes).");
  m.def(
    "structure_set_settings",
    []() { return SettingsTable(itk::SMSMStructureSetSettings::Table()); },
    "The settings of smsm.generate that choose the structures of a model of several "
    "(itk::SMSMStructureSetSettings::Table()), as generation_settings.");
  m.def(
    "segmentation_settings",
    []() { return SettingsTable(itk::SMSMSegmentationSettings::Table()); },
    "The settings of smsm.segment (itk::SMSMSegmentationSettings::Table()), as generation_settings.");
  m.def(
    "check_settings",
    [](const std::string & function, const py::dict & params, bool transformOrLandmarksGiven) {
      if (function == "generate")
      {
        py::dict generation;
        py::dict structures;
        for (const auto & item : params)
        {
          (smsm::python::IsStructureSetSetting(item.first.cast<std::string>()) ? structures : generation)[item.first] =
            item.second;
        }
        itk::SMSMGenerationSettings settings;
        StoreSettings(settings, generation);
        settings.Validate();
        itk::SMSMStructureSetSettings structureSettings;
        StoreSettings(structureSettings, structures);
        structureSettings.ValidateSet();
        return;
      }
      itk::SMSMSegmentationSettings settings;
      StoreSettings(settings, params);
      settings.CheckPlacementSettings(transformOrLandmarksGiven);
    },
    py::arg("function"),
    py::arg("params"),
    py::arg("transform_or_landmarks_given") = false,
    "Validates the settings of 'generate' or 'segment' before any input is read (ValueError naming the setting).");
}

/** The functions over plain arrays: read_image, generate, segment, phantom, evaluate. */
void
BindFunctions(py::module_ & m)
{
  m.def("read_image",
        &ReadImage,
        py::arg("path"),
        py::arg("series_uid") = "",
        py::arg("allow_irregular_slices") = false,
        "Reads a 3D image file or DICOM folder as float32: (array [i, j, k], spacing, origin, direction) in LPS.");
  m.def("generate",
        &Generate,
        py::arg("segmentation"),
        py::arg("spacing"),
        py::arg("origin"),
        py::arg("direction"),
        py::arg("image"),
        py::arg("params"),
        py::arg("threads"),
        py::arg("progress"),
        "Generates a model: returns (model, details, regions).");
  m.def("segment",
        &Segment,
        py::arg("model"),
        py::arg("image"),
        py::arg("spacing"),
        py::arg("origin"),
        py::arg("direction"),
        py::arg("initial_transform"),
        py::arg("landmarks"),
        py::arg("params"),
        py::arg("threads"),
        py::arg("progress"),
        "Segments an image: returns a dict of the results.");
  m.def("phantom",
        &Phantom,
        py::arg("params"),
        py::arg("another_patient"),
        "Makes a phantom: returns a dict of arrays, grid and landmarks.");
  m.def("evaluate",
        &Evaluate,
        py::arg("reference"),
        py::arg("reference_spacing"),
        py::arg("reference_origin"),
        py::arg("reference_direction"),
        py::arg("segmentation"),
        py::arg("spacing"),
        py::arg("origin"),
        py::arg("direction"),
        py::arg("label"),
        "Dice, Jaccard and surface distances of a segmentation against a reference (label NaN: every non-zero "
        "voxel; per label for two label maps).");
}

} // namespace

PYBIND11_MODULE(_core, m)
{
  m.doc() = "The compiled part of the smsm package: the StableMassSpringModels library on plain arrays. Use the "
            "functions of the smsm package, which take nibabel images, files and NumPy arrays.";
  m.attr("__version__") = SMSM_VERSION;
  itk::SMSMSetImageReadInterruptCheck(&PythonSignalPending);
  // ITK's warnings (itkWarningMacro) are collected as one-line texts, from any thread, and the package raises
  // them as Python warnings (smsm.SMSMWarning) when the call that caused them returns (take_warnings).
  {
    auto window = itk::SMSMOneLineOutputWindow::New();
    window->SetCallback([](const std::string & line) {
      const std::lock_guard<std::mutex> lock(LibraryWarningsMutex());
      LibraryWarnings().push_back(line);
    });
    itk::OutputWindow::SetInstance(window);
  }
  BindMessages(m);
  BindModel(m);
  BindSettings(m);
  BindFunctions(m);
}
