/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The benchmark suite: time and memory of model generation against volume size, registration speed, and the
// peers a user would pick instead, on the same inputs. Utilities/benchmark.sh runs it (one child process per
// case and size, so the memory peak is per size) and writes Documentation/benchmarks/. Not a test.
//
//   smsmSuiteBenchmark generation --preset ventricle|cartilage --size N [--repeats R] [--peer-repeats R]
//   smsmSuiteBenchmark segmentation [--repeats R]      (peers: only the ITK peers of the ventricle segmentation)
//   smsmSuiteBenchmark report RAW.csv OUTPUT_DIR [--note TEXT]...
//
// The first two print raw rows "section,case,size,quantity,value" on stdout; report turns the rows into
// results.md, results.csv and plot-data.tsv (the input of smsmBenchmarkPlot).

#include "itkBinaryMask3DMeshSource.h"
#include "itkBinaryThresholdImageFilter.h"
#include "itkChangeInformationImageFilter.h"
#include "itkDefaultDynamicMeshTraits.h"
#include "itkDeformableSimplexMesh3DFilter.h"
#include "itkGeodesicActiveContourLevelSetImageFilter.h"
#include "itkGradientMagnitudeRecursiveGaussianImageFilter.h"
#include "itkGradientRecursiveGaussianImageFilter.h"
#include "itkImageRegionConstIterator.h"
#include "itkMesh.h"
#include "itkMultiThreaderBase.h"
#include "itkSMSMPhantom.h"
#include "itkSMSMRegistrationFilter.h"
#include "itkSMSMSegmentationMetrics.h"
#include "itkSigmoidImageFilter.h"
#include "itkSignedMaurerDistanceMapImageFilter.h"
#include "itkSimplexMesh.h"
#include "itkSimplexMeshToTriangleMeshFilter.h"
#include "itkStableMassSpringModelGenerator.h"
#include "itkSurfaceSensorMeshFilter.h"
#include "itkTriangleMeshToBinaryImageFilter.h"
#include "itkTriangleCell.h"
#include "itkTriangleMeshToSimplexMeshFilter.h"

#ifdef SMSM_BENCHMARK_HAVE_MESH3
#  include "smsmMesh3Peer.h"
#endif

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace
{
/** The stated memory bound of the generation: peak RSS / input bytes (uint8 segmentation + float image). */
constexpr double kMemoryBound = 1.5;

using ImageType = itk::Image<float, 3>;
using MaskType = itk::Image<unsigned char, 3>;
using GeneratorType = itk::StableMassSpringModelGenerator<MaskType, ImageType>;
using RegistrationType = itk::SMSMRegistrationFilter<ImageType, MaskType>;
using Clock = std::chrono::steady_clock;

constexpr double NaN = std::numeric_limits<double>::quiet_NaN();

double
Seconds(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double
Median(std::vector<double> values)
{
  if (values.empty())
  {
    return NaN;
  }
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

/** One raw row on stdout. */
void
Row(const std::string & section,
    const std::string & kase,
    unsigned int        size,
    const std::string & quantity,
    double              value)
{
  std::printf("%s,%s,%u,%s,%.9g\n", section.c_str(), kase.c_str(), size, quantity.c_str(), value);
  std::fflush(stdout);
}

// --- Memory of this process (Linux): the peak is reset between phases so each phase gets its own. ---

double
StatusMegabytes(const char * key)
{
  std::ifstream     status("/proc/self/status");
  std::string       line;
  const std::size_t length = std::strlen(key);
  while (std::getline(status, line))
  {
    if (line.compare(0, length, key) == 0 && line.size() > length && line[length] == ':')
    {
      return std::atof(line.c_str() + length + 1) / 1024.0; // kB -> MB
    }
  }
  return NaN;
}

/** Resets VmHWM to the current RSS (Linux >= 4.0: write 5 to clear_refs); false when not permitted. */
bool
ResetPeakMemory()
{
  std::ofstream clear("/proc/self/clear_refs");
  if (!clear)
  {
    return false;
  }
  clear << "5";
  clear.close();
  return static_cast<bool>(clear) && StatusMegabytes("VmHWM") <= StatusMegabytes("VmRSS") * 1.01 + 1.0;
}

double
LoadAverage()
{
  std::ifstream in("/proc/loadavg");
  double        load = NaN;
  in >> load;
  return load;
}

// --- Phantoms ---

/** The phantoms of the scaling study: the same physical phantom on N^3 grids over a fixed field of view. */
itk::SMSMPhantomParameters
ScalingPhantom(const std::string & preset, unsigned int n)
{
  itk::SMSMPhantomParameters p;
  const bool                 cartilage = preset == "cartilage";
  p.kind = cartilage ? itk::SMSMPhantomKind::Cartilage : itk::SMSMPhantomKind::Ventricle;
  const double fov = cartilage ? 80.0 : 128.0;
  p.size = { { n, n, n } };
  p.spacing = { { fov / n, fov / n, fov / n } };
  return p;
}

/** Sample and patient of the segmentation study (those of `smsm demo`). */
void
SegmentationPhantoms(const std::string &          preset,
                     itk::SMSMPhantomParameters & sample,
                     itk::SMSMPhantomParameters & patient)
{
  const bool cartilage = preset == "cartilage";
  sample = itk::SMSMPhantomParameters();
  sample.kind = cartilage ? itk::SMSMPhantomKind::Cartilage : itk::SMSMPhantomKind::Ventricle;
  const unsigned int n = cartilage ? 112 : 96;
  const double       s = cartilage ? 0.7 : 1.5;
  sample.size = { { n, n, n } };
  sample.spacing = { { s, s, s } };
  sample.seed = 1;
  patient = itk::SMSMAnotherPatient(sample);
}

MaskType::Pointer
LabelMask(const MaskType * labels, unsigned char label)
{
  auto mask = MaskType::New();
  mask->CopyInformation(labels);
  mask->SetRegions(labels->GetLargestPossibleRegion());
  mask->Allocate();
  const unsigned char * in = labels->GetBufferPointer();
  unsigned char *       out = mask->GetBufferPointer();
  const std::size_t     n = labels->GetBufferedRegion().GetNumberOfPixels();
  for (std::size_t i = 0; i < n; ++i)
  {
    out[i] = in[i] == label ? 1 : 0;
  }
  return mask;
}

/** Seconds of one named step in SurfaceSensorMeshFilter::GetTimings() ("name 0.01 s, ..."), summed over retries. */
double
TimingOf(const std::string & timings, const std::string & step)
{
  double      total = 0.0;
  bool        found = false;
  std::size_t at = 0;
  while ((at = timings.find(step + " ", at)) != std::string::npos)
  {
    if (at == 0 || timings[at - 1] == ' ')
    {
      total += std::atof(timings.c_str() + at + step.size() + 1);
      found = true;
    }
    at += step.size();
  }
  return found ? total : NaN;
}

void
ConfigureGenerator(GeneratorType * generator, const std::string & preset, const itk::SMSMPhantom & phantom)
{
  generator->ApplyPreset(preset);
  generator->SetSegmentation(phantom.segmentation);
  generator->SetIntensityImage(phantom.image);
}

// --- generation: every step and the whole generation on one grid, and the surface / mesh peers ---

using TriangleMeshTraits = itk::DefaultDynamicMeshTraits<double, 3, 3, double, double>;
using TriangleMeshType = itk::Mesh<double, 3, TriangleMeshTraits>;
using SimplexMeshType = itk::SimplexMesh<double, 3, TriangleMeshTraits>;
using TriangleCellType = itk::TriangleCell<TriangleMeshType::CellType>;

int
RunGeneration(const std::string & preset, unsigned int n, unsigned int repeats, unsigned int peerRepeats)
{
  const std::string section = "gen";
  Row(section, preset, n, "load average", LoadAverage());
  Row(section, preset, n, "threads", itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads());
  auto       start = Clock::now();
  auto       phantom = itk::MakeSMSMPhantom(ScalingPhantom(preset, n));
  const auto phantomSeconds = Seconds(start);
  phantom.regions = nullptr; // the generator marks its own regions
  const double voxels = static_cast<double>(n) * n * n;
  Row(section, preset, n, "voxels", voxels);
  Row(section, preset, n, "spacing mm", phantom.segmentation->GetSpacing()[0]);
  Row(section, preset, n, "phantom seconds (untimed)", phantomSeconds);
  Row(section, preset, n, "input MB", voxels * (sizeof(unsigned char) + sizeof(float)) / (1024.0 * 1024.0));

  // The whole generation, repeated; the generator reports every step. The first run gives the memory peak, the
  // model and the regions; with Mesh_3, most of the other runs alternate with its timed runs (both then see the
  // same load of a shared machine, which matters for their ratio).
  const bool                                 resetOk = ResetPeakMemory();
  const double                               baseline = StatusMegabytes("VmRSS");
  std::map<std::string, std::vector<double>> steps;
  GeneratorType::Pointer                     generator;
  unsigned int                               generationRuns = 0;
  const auto                                 runGeneration = [&]() {
    // Every timed run (of the generation and of Mesh_3) starts with the free heap memory returned to the system,
    // as in a fresh process: otherwise a run reuses the pages the run before it freed (measured at 512^3: Mesh_3
    // takes 43 ms right after a generation run, 430 ms after a trim; the generation 150 ms vs 190 ms).
    malloc_trim(0);
    generator = GeneratorType::New();
    ConfigureGenerator(generator, preset, phantom);
    const auto runStart = Clock::now();
    generator->Update();
    const double                  whole = Seconds(runStart);
    std::map<std::string, double> sums;
    for (const auto & step : generator->GetStepTimes())
    {
      std::string name = step.first;
      if (name == "total")
      {
        continue;
      }
      name = name.substr(0, name.find(" ("));
      sums[name] += step.second;
    }
    for (const auto & s : sums)
    {
      steps[s.first].push_back(s.second);
    }
    steps["whole generation"].push_back(whole);
    ++generationRuns;
  };
  runGeneration();
  const double peak = StatusMegabytes("VmHWM");
  Row(section, preset, n, "memory peak reset", resetOk ? 1.0 : 0.0);
  Row(section, preset, n, "memory baseline MB", baseline);
  Row(section, preset, n, "memory peak MB", peak);
  itk::StableMassSpringModel::Pointer model = generator->GetOutput();
  const auto                          stats = model->ComputeStatistics();
  Row(section, preset, n, "model masses", static_cast<double>(model->GetNumberOfMasses()));
  Row(section, preset, n, "model springs", static_cast<double>(stats.springs));
  Row(section, preset, n, "model faces", static_cast<double>(stats.faces));
  std::size_t surfaceMasses = 0;
  for (const auto & g : stats.perGroup)
  {
    if (g.kind == itk::StableMassSpringModel::GroupKind::Surface)
    {
      surfaceMasses += g.sensors;
    }
  }
  Row(section, preset, n, "model surface masses", static_cast<double>(surfaceMasses));

  // The regions the generator made: the masks of the peers.
  MaskType::Pointer regions = const_cast<MaskType *>(generator->GetRegions());
  MaskType::Pointer object = LabelMask(regions, 1);
  generator = nullptr;


  // SurfaceSensorMeshFilter alone, as the generator runs it, for its dense-surface step.
  {
    std::vector<double> whole, dense;
    std::string         factors;
    std::size_t         denseFaces = 0;
    for (unsigned int r = 0; r < peerRepeats; ++r)
    {
      using SurfaceType = itk::SurfaceSensorMeshFilter<MaskType, ImageType>;
      auto reference = GeneratorType::New();
      reference->ApplyPreset(preset);
      auto surface = SurfaceType::New();
      surface->SetInput(regions);
      surface->SetRegionLabel(1);
      surface->SetIntensityImage(phantom.image);
      surface->SetTargetNumberOfFaces(reference->GetSurfaceTargetNumberOfFaces());
      surface->SetTargetEdgeLength(reference->GetSurfaceEdgeLength() > 0.0 ? reference->GetSurfaceEdgeLength()
                                                                           : reference->GetSensorSpacing());
      malloc_trim(0); // as before every timed run
      start = Clock::now();
      surface->Update();
      whole.push_back(Seconds(start));
      dense.push_back(TimingOf(surface->GetTimings(), "dense surface"));
      const auto & group = surface->GetOutput()->GetGroup(0);
      factors = group.parameters.count("downsampling-factors") ? group.parameters.at("downsampling-factors") : "?";
      denseFaces = group.parameters.count("dense-faces") ? std::stoul(group.parameters.at("dense-faces")) : 0;
    }
    Row(section, preset, n, "peer SurfaceSensorMeshFilter seconds", Median(whole));
    Row(section, preset, n, "peer SurfaceSensorMeshFilter dense surface seconds", Median(dense));
    Row(section, preset, n, "peer SurfaceSensorMeshFilter dense faces", static_cast<double>(denseFaces));
    Row(section, preset, n, "peer SurfaceSensorMeshFilter downsampling", std::atof(factors.c_str()));
  }

  // ITK's BinaryMask3DMeshSource on the same object mask (full resolution).
  {
    ResetPeakMemory();
    const double        before = StatusMegabytes("VmRSS");
    std::vector<double> times;
    double              nodes = 0.0, cells = 0.0;
    for (unsigned int r = 0; r < peerRepeats; ++r)
    {
      using SourceType = itk::BinaryMask3DMeshSource<MaskType, TriangleMeshType>;
      auto source = SourceType::New();
      source->SetInput(object);
      source->SetObjectValue(1);
      malloc_trim(0);
      start = Clock::now();
      source->Update();
      times.push_back(Seconds(start));
      nodes = static_cast<double>(source->GetNumberOfNodes());
      cells = static_cast<double>(source->GetNumberOfCells());
    }
    Row(section, preset, n, "peer BinaryMask3DMeshSource seconds", Median(times));
    Row(section, preset, n, "peer BinaryMask3DMeshSource vertices", nodes);
    Row(section, preset, n, "peer BinaryMask3DMeshSource triangles", cells);
    Row(section, preset, n, "peer BinaryMask3DMeshSource extra MB", StatusMegabytes("VmHWM") - before);
  }

#ifdef SMSM_BENCHMARK_HAVE_MESH3
  // CGAL Mesh_3 on the label image, tuned to about the model's vertex count.
  // The generation runs to interleave with each of the peerRepeats timed Mesh_3 runs.
  const unsigned int generationsPerPeerRun = std::max(1u, (std::max(repeats, 1u) - 1) / std::max(peerRepeats, 1u));
  const auto         interleavedGenerations = [&]() {
    for (unsigned int g = 0; g < generationsPerPeerRun && generationRuns < repeats; ++g)
    {
      runGeneration();
    }
    malloc_trim(0); // as before every generation run
  };
  try
  {
    const auto &                size = regions->GetLargestPossibleRegion().GetSize();
    const std::array<double, 3> spacing{ regions->GetSpacing()[0], regions->GetSpacing()[1], regions->GetSpacing()[2] };
    const std::array<double, 3> origin{ regions->GetOrigin()[0], regions->GetOrigin()[1], regions->GetOrigin()[2] };
    const auto                  mesh3 = smsmBenchmark::RunMesh3(regions->GetBufferPointer(),
                                               { size[0], size[1], size[2] },
                                               spacing,
                                               origin,
                                               model->GetNumberOfMasses(),
                                               peerRepeats,
                                               interleavedGenerations);
    Row(section, preset, n, "peer Mesh_3 seconds", mesh3.seconds);
    Row(section, preset, n, "peer Mesh_3 vertices", static_cast<double>(mesh3.vertices));
    Row(section, preset, n, "peer Mesh_3 cells", static_cast<double>(mesh3.cells));
    Row(section, preset, n, "peer Mesh_3 size mm", mesh3.size);
    Row(section, preset, n, "peer Mesh_3 tuning runs", mesh3.tuningRuns);
    std::fprintf(stderr, "Mesh_3 %s %u^3: %s\n", preset.c_str(), n, mesh3.criteria.c_str());
  }
  catch (const std::exception & e)
  {
    std::fprintf(stderr, "Mesh_3 peer failed: %s\n", e.what());
  }
#endif
  // The generation runs left (all but the first without Mesh_3).
  while (generationRuns < repeats)
  {
    runGeneration();
  }
  generator = nullptr;
  Row(section, preset, n, "repeats", generationRuns);
  Row(section, preset, n, "peer repeats", peerRepeats);
  for (const auto & s : steps)
  {
    Row(section, preset, n, "time " + s.first, Median(s.second));
  }
  return 0;
}

// --- segmentation: SMSM registration speed, and the ITK peers on the ventricle patient ---

double
Dice(const MaskType * reference, const MaskType * segmentation)
{
  const auto m = itk::ComputeSMSMSegmentationMetrics(reference, segmentation);
  std::fprintf(stderr,
               "  Dice %.4f (reference %zu voxels, segmentation %zu, both %zu)\n",
               m.dice,
               m.referenceVoxels,
               m.segmentationVoxels,
               m.intersectionVoxels);
  return m.dice;
}

/** Median of |grad I| (recursive Gaussian, sigma in mm) on the boundary voxels of a mask (K1: edges) and over
 * the whole image (K2: homogeneous parts); the sigmoid parameters of ITK's Software Guide come from them. */
void
EdgeStatistics(const ImageType * image, const MaskType * mask, double sigma, double & k1, double & k2)
{
  using MagnitudeType = itk::GradientMagnitudeRecursiveGaussianImageFilter<ImageType, ImageType>;
  auto magnitude = MagnitudeType::New();
  magnitude->SetInput(image);
  magnitude->SetSigma(sigma);
  magnitude->Update();
  const ImageType *     g = magnitude->GetOutput();
  const auto            size = mask->GetLargestPossibleRegion().GetSize();
  const unsigned char * m = mask->GetBufferPointer();
  const float *         v = g->GetBufferPointer();
  std::vector<double>   edge, all;
  const std::size_t     sx = size[0], sy = size[1], sz = size[2];
  for (std::size_t z = 1; z + 1 < sz; ++z)
  {
    for (std::size_t y = 1; y + 1 < sy; ++y)
    {
      for (std::size_t x = 1; x + 1 < sx; ++x)
      {
        const std::size_t i = x + sx * (y + sy * z);
        all.push_back(v[i]);
        if (m[i] != 0 && (m[i - 1] == 0 || m[i + 1] == 0 || m[i - sx] == 0 || m[i + sx] == 0 || m[i - sx * sy] == 0 ||
                          m[i + sx * sy] == 0))
        {
          edge.push_back(v[i]);
        }
      }
    }
  }
  k1 = Median(edge);
  k2 = Median(all);
}

/** A copy of the image's header on the unit grid (spacing 1, origin 0, identity direction), sharing the pixels:
 * DeformableSimplexMesh3DFilter reads its gradient image at mesh positions taken as voxel indices. */
template <typename TImage>
typename TImage::Pointer
OnUnitGrid(const TImage * image)
{
  using ChangeType = itk::ChangeInformationImageFilter<TImage>;
  auto                           change = ChangeType::New();
  typename TImage::SpacingType   spacing(1.0);
  typename TImage::PointType     origin(0.0);
  typename TImage::DirectionType direction;
  direction.SetIdentity();
  change->SetInput(image);
  change->SetOutputSpacing(spacing);
  change->SetOutputOrigin(origin);
  change->SetOutputDirection(direction);
  change->ChangeSpacingOn();
  change->ChangeOriginOn();
  change->ChangeDirectionOn();
  change->Update();
  typename TImage::Pointer out = change->GetOutput();
  out->DisconnectPipeline();
  return out;
}

void
RunSmsmSegmentation(const std::string & preset, unsigned int repeats)
{
  const std::string          section = "seg";
  itk::SMSMPhantomParameters sampleParameters, patientParameters;
  SegmentationPhantoms(preset, sampleParameters, patientParameters);
  const auto sample = itk::MakeSMSMPhantom(sampleParameters);
  const auto patient = itk::MakeSMSMPhantom(patientParameters);
  const auto n = sampleParameters.size[0];
  Row(section, preset, n, "load average", LoadAverage());

  auto generator = GeneratorType::New();
  ConfigureGenerator(generator, preset, sample);
  auto start = Clock::now();
  generator->Update();
  Row(section, preset, n, "smsm generation seconds", Seconds(start));
  itk::StableMassSpringModel::Pointer model = generator->GetOutput();
  Row(section, preset, n, "smsm model masses", static_cast<double>(model->GetNumberOfMasses()));

  std::vector<double> wall, elapsed, features, rate;
  double              dice = NaN, iterations = 0.0, converged = 0.0;
  for (unsigned int r = 0; r < repeats; ++r)
  {
    auto registration = RegistrationType::New();
    registration->SetModel(model);
    registration->SetImage(patient.image);
    start = Clock::now();
    registration->Update();
    wall.push_back(Seconds(start));
    elapsed.push_back(registration->GetElapsedSeconds());
    features.push_back(registration->GetFeatureSeconds());
    iterations = registration->GetNumberOfIterationsRun();
    converged = registration->GetConverged() ? 1.0 : 0.0;
    const double dynamics = registration->GetElapsedSeconds() - registration->GetFeatureSeconds();
    rate.push_back(dynamics > 0.0 ? iterations / dynamics : NaN);
    dice = Dice(patient.segmentation, registration->GetSegmentation());
  }
  Row(section, preset, n, "smsm repeats", repeats);
  Row(section, preset, n, "smsm seconds", Median(wall));
  Row(section, preset, n, "smsm filter elapsed seconds", Median(elapsed));
  Row(section, preset, n, "smsm feature seconds", Median(features));
  Row(section, preset, n, "smsm iterations", iterations);
  Row(section, preset, n, "smsm converged", converged);
  Row(section, preset, n, "smsm iterations per second", Median(rate));
  Row(section, preset, n, "smsm dice", dice);
}

/** DeformableSimplexMesh3DFilter from the sample's surface on the patient image (ventricle). */
void
RunSimplexPeer(const itk::SMSMPhantom & sample, const itk::SMSMPhantom & patient, double k1, double k2, unsigned int n)
{
  const std::string section = "seg";
  const std::string kase = "ventricle";
  // Unit grid: the filter treats positions as voxel indices (sigma 1 voxel = the grid spacing in mm).
  auto samplePatient = OnUnitGrid<ImageType>(patient.image);
  auto sampleMask = OnUnitGrid<MaskType>(sample.segmentation);

  auto start = Clock::now();
  using SourceType = itk::BinaryMask3DMeshSource<MaskType, TriangleMeshType>;
  auto source = SourceType::New();
  source->SetInput(sampleMask);
  source->SetObjectValue(1);
  using ToSimplexType = itk::TriangleMeshToSimplexMeshFilter<TriangleMeshType, SimplexMeshType>;
  auto toSimplex = ToSimplexType::New();
  toSimplex->SetInput(source->GetOutput());
  toSimplex->Update();
  SimplexMeshType::Pointer simplex = toSimplex->GetOutput();
  simplex->DisconnectPipeline();
  const double initialSeconds = Seconds(start);

  // Edge map as in ITK's DeformableSimplexMesh3DFilter test: |grad| (recursive Gaussian) -> sigmoid (0..1,
  // high on edges) -> gradient (recursive Gaussian).
  start = Clock::now();
  using MagnitudeType = itk::GradientMagnitudeRecursiveGaussianImageFilter<ImageType, ImageType>;
  using SigmoidType = itk::SigmoidImageFilter<ImageType, ImageType>;
  using DeformType = itk::DeformableSimplexMesh3DFilter<SimplexMeshType, SimplexMeshType>;
  using GradientType = itk::GradientRecursiveGaussianImageFilter<ImageType, DeformType::GradientImageType>;
  auto magnitude = MagnitudeType::New();
  magnitude->SetInput(samplePatient);
  magnitude->SetSigma(1.0);
  auto sigmoid = SigmoidType::New();
  sigmoid->SetInput(magnitude->GetOutput());
  sigmoid->SetOutputMinimum(0.0f);
  sigmoid->SetOutputMaximum(1.0f);
  sigmoid->SetAlpha((k1 - k2) / 6.0);
  sigmoid->SetBeta(0.5 * (k1 + k2));
  auto gradient = GradientType::New();
  gradient->SetInput(sigmoid->GetOutput());
  gradient->SetSigma(1.0);
  gradient->Update();
  const double featureSeconds = Seconds(start);

  start = Clock::now();
  auto deform = DeformType::New();
  deform->SetInput(simplex);
  deform->SetGradient(gradient->GetOutput());
  deform->SetAlpha(0.1);
  deform->SetBeta(0.1);
  deform->SetGamma(0.05);
  deform->SetRigidity(1);
  deform->SetIterations(500);
  deform->Update();
  const double deformSeconds = Seconds(start);

  start = Clock::now();
  using ToTriangleType = itk::SimplexMeshToTriangleMeshFilter<SimplexMeshType, TriangleMeshType>;
  auto toTriangles = ToTriangleType::New();
  toTriangles->SetInput(deform->GetOutput());
  using VoxeliseType = itk::TriangleMeshToBinaryImageFilter<TriangleMeshType, MaskType>;
  auto voxelise = VoxeliseType::New();
  toTriangles->Update();
  // SimplexMeshToTriangleMeshFilter builds its output with AutomaticTopologyMeshSource, which also adds the
  // vertices and edges as cells; TriangleMeshToBinaryImageFilter reads every cell as a triangle, so keep only those.
  auto triangles = TriangleMeshType::New();
  triangles->SetPoints(toTriangles->GetOutput()->GetPoints());
  for (auto c = toTriangles->GetOutput()->GetCells()->Begin(); c != toTriangles->GetOutput()->GetCells()->End(); ++c)
  {
    if (c.Value()->GetNumberOfPoints() == 3)
    {
      TriangleMeshType::CellAutoPointer cell;
      cell.TakeOwnership(new TriangleCellType);
      cell->SetPointIds(c.Value()->PointIdsBegin(), c.Value()->PointIdsEnd());
      triangles->SetCell(triangles->GetNumberOfCells(), cell);
    }
  }
  voxelise->SetInput(triangles);
  voxelise->SetInfoImage(sampleMask);
  voxelise->SetInsideValue(1);
  voxelise->SetOutsideValue(0);
  voxelise->Update();
  const double      voxeliseSeconds = Seconds(start);
  MaskType::Pointer result = voxelise->GetOutput();
  result->DisconnectPipeline();
  result->CopyInformation(patient.segmentation);

  Row(section, kase, n, "simplex initial mesh seconds", initialSeconds);
  Row(section, kase, n, "simplex mesh points", static_cast<double>(simplex->GetNumberOfPoints()));
  Row(section, kase, n, "simplex feature seconds", featureSeconds);
  Row(section, kase, n, "simplex deformation seconds", deformSeconds);
  Row(section, kase, n, "simplex voxelisation seconds", voxeliseSeconds);
  Row(section, kase, n, "simplex seconds", featureSeconds + deformSeconds + voxeliseSeconds);
  Row(section, kase, n, "simplex dice", Dice(patient.segmentation, result));
}

/** GeodesicActiveContourLevelSetImageFilter from the sample's segmentation on the patient image. */
void
RunLevelSetPeer(const itk::SMSMPhantom & sample,
                const itk::SMSMPhantom & patient,
                double                   k1,
                double                   k2,
                double                   propagation,
                unsigned int             n)
{
  const std::string section = "seg";
  const std::string kase = "ventricle";
  const std::string name = "level set p" + std::to_string(static_cast<int>(propagation));
  auto              start = Clock::now();
  using DistanceType = itk::SignedMaurerDistanceMapImageFilter<MaskType, ImageType>;
  auto distance = DistanceType::New();
  distance->SetInput(sample.segmentation);
  distance->SetInsideIsPositive(false);
  distance->SetSquaredDistance(false);
  distance->SetUseImageSpacing(true);
  distance->Update();
  const double initialSeconds = Seconds(start);

  start = Clock::now();
  const double spacing = patient.image->GetSpacing()[0];
  using MagnitudeType = itk::GradientMagnitudeRecursiveGaussianImageFilter<ImageType, ImageType>;
  using SigmoidType = itk::SigmoidImageFilter<ImageType, ImageType>;
  auto magnitude = MagnitudeType::New();
  magnitude->SetInput(patient.image);
  magnitude->SetSigma(spacing);
  auto sigmoid = SigmoidType::New();
  sigmoid->SetInput(magnitude->GetOutput());
  sigmoid->SetOutputMinimum(0.0f);
  sigmoid->SetOutputMaximum(1.0f);
  sigmoid->SetAlpha(-(k1 - k2) / 6.0);
  sigmoid->SetBeta(0.5 * (k1 + k2));
  sigmoid->Update();
  const double featureSeconds = Seconds(start);

  start = Clock::now();
  using LevelSetType = itk::GeodesicActiveContourLevelSetImageFilter<ImageType, ImageType>;
  auto levelSet = LevelSetType::New();
  levelSet->SetInput(distance->GetOutput());
  levelSet->SetFeatureImage(sigmoid->GetOutput());
  levelSet->SetPropagationScaling(propagation);
  levelSet->SetCurvatureScaling(1.0);
  levelSet->SetAdvectionScaling(1.0);
  levelSet->SetMaximumRMSError(0.02);
  levelSet->SetNumberOfIterations(300);
  using ThresholdType = itk::BinaryThresholdImageFilter<ImageType, MaskType>;
  auto threshold = ThresholdType::New();
  threshold->SetInput(levelSet->GetOutput());
  threshold->SetLowerThreshold(-1e30f);
  threshold->SetUpperThreshold(0.0f);
  threshold->SetInsideValue(1);
  threshold->SetOutsideValue(0);
  threshold->Update();
  const double levelSetSeconds = Seconds(start);

  Row(section, kase, n, name + " initial distance seconds", initialSeconds);
  Row(section, kase, n, name + " feature seconds", featureSeconds);
  Row(section, kase, n, name + " evolution seconds", levelSetSeconds);
  Row(section, kase, n, name + " iterations", static_cast<double>(levelSet->GetElapsedIterations()));
  Row(section, kase, n, name + " seconds", featureSeconds + levelSetSeconds);
  Row(section, kase, n, name + " dice", Dice(patient.segmentation, threshold->GetOutput()));
}

int
RunSegmentation(unsigned int repeats, bool peersOnly)
{
  if (!peersOnly)
  {
    RunSmsmSegmentation("ventricle", repeats);
    RunSmsmSegmentation("cartilage", repeats);
  }

  itk::SMSMPhantomParameters sampleParameters, patientParameters;
  SegmentationPhantoms("ventricle", sampleParameters, patientParameters);
  const auto   sample = itk::MakeSMSMPhantom(sampleParameters);
  const auto   patient = itk::MakeSMSMPhantom(patientParameters);
  const auto   n = sampleParameters.size[0];
  const double spacing = sampleParameters.spacing[0];
  double       k1 = NaN, k2 = NaN;
  EdgeStatistics(sample.image, sample.segmentation, spacing, k1, k2);
  Row("seg", "ventricle", n, "sigmoid K1 (edge |grad|)", k1);
  Row("seg", "ventricle", n, "sigmoid K2 (median |grad|)", k2);
  try
  {
    RunSimplexPeer(sample, patient, k1, k2, n);
  }
  catch (const itk::ExceptionObject & e)
  {
    std::fprintf(stderr, "simplex peer failed: %s\n", e.GetDescription());
  }
  for (const double propagation : { 0.0, 1.0 })
  {
    try
    {
      RunLevelSetPeer(sample, patient, k1, k2, propagation, n);
    }
    catch (const itk::ExceptionObject & e)
    {
      std::fprintf(stderr, "level set peer failed: %s\n", e.GetDescription());
    }
  }
  return 0;
}

// --- report: raw rows -> results.md, results.csv, plot-data.tsv ---

struct Raw
{
  // [section][case][size][quantity] = value
  std::map<std::string, std::map<std::string, std::map<unsigned int, std::map<std::string, double>>>> rows;

  double
  Get(const std::string & s, const std::string & c, unsigned int n, const std::string & q) const
  {
    const auto a = rows.find(s);
    if (a == rows.end())
      return NaN;
    const auto b = a->second.find(c);
    if (b == a->second.end())
      return NaN;
    const auto d = b->second.find(n);
    if (d == b->second.end())
      return NaN;
    const auto e = d->second.find(q);
    return e == d->second.end() ? NaN : e->second;
  }
};

/** Least-squares slope of log(time) against log(voxels); NaN with fewer than two valid points. */
double
GrowthExponent(const std::vector<double> & x, const std::vector<double> & y)
{
  double      sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::size_t m = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
  {
    if (std::isfinite(x[i]) && std::isfinite(y[i]) && x[i] > 0 && y[i] > 0)
    {
      const double lx = std::log(x[i]), ly = std::log(y[i]);
      sx += lx;
      sy += ly;
      sxx += lx * lx;
      sxy += lx * ly;
      ++m;
    }
  }
  if (m < 2)
  {
    return NaN;
  }
  const double den = m * sxx - sx * sx;
  return den > 0 ? (m * sxy - sx * sy) / den : NaN;
}

std::string
Fmt(double v, int precision = 3)
{
  if (!std::isfinite(v))
  {
    return "–";
  }
  std::ostringstream out;
  out << std::setprecision(precision) << v;
  return out.str();
}

std::string
Ms(double seconds)
{
  if (!std::isfinite(seconds))
  {
    return "–";
  }
  std::ostringstream out;
  out << std::fixed << std::setprecision(seconds < 0.1 ? 1 : 0) << 1000.0 * seconds;
  return out.str();
}

int
RunReport(const std::string & rawPath, const std::string & outDir, const std::vector<std::string> & notes)
{
  std::ifstream in(rawPath);
  if (!in)
  {
    std::fprintf(stderr, "cannot read %s\n", rawPath.c_str());
    return 1;
  }
  Raw         raw;
  std::string line;
  while (std::getline(in, line))
  {
    std::vector<std::string> f;
    std::stringstream        ss(line);
    std::string              field;
    while (std::getline(ss, field, ','))
    {
      f.push_back(field);
    }
    if (f.size() != 5 || (f[0] != "gen" && f[0] != "seg"))
    {
      continue;
    }
    raw.rows[f[0]][f[1]][static_cast<unsigned int>(std::atoi(f[2].c_str()))][f[3]] = std::atof(f[4].c_str());
  }

  std::ofstream csv(outDir + "/results.csv");
  csv << "section,case,size,quantity,value\n";
  for (const auto & s : raw.rows)
    for (const auto & c : s.second)
      for (const auto & n : c.second)
        for (const auto & q : n.second)
          csv << s.first << ',' << c.first << ',' << n.first << ',' << q.first << ',' << std::setprecision(9)
              << q.second << '\n';

  std::ofstream md(outDir + "/results.md");
  std::ofstream plot(outDir + "/plot-data.tsv");
  md << "# Benchmark results\n\n";
  md << "Written by `Utilities/benchmark.sh` (program `Testing/Benchmarks/smsmSuiteBenchmark.cxx`). Times are "
        "wall-clock "
        "medians of the repeats (ms unless stated); every size runs in its own process, so the memory peak is per "
        "size. Reproduce with `bash Utilities/benchmark.sh --mesh3` (without `--mesh3` the CGAL Mesh_3 peer is not "
        "built).\n\n";
  for (const auto & note : notes)
  {
    md << "- " << note << "\n";
  }
  md << "\n";

  const std::vector<std::string> steps{ "region marking", "sensor thinning", "Delaunay springs",
                                        "surface mesh",   "assembly",        "whole generation" };
  std::map<std::string, double>  wholeExponent;
  if (raw.rows.count("gen"))
  {
    for (const auto & c : raw.rows.at("gen"))
    {
      const std::string &       preset = c.first;
      std::vector<unsigned int> sizes;
      for (const auto & n : c.second)
        sizes.push_back(n.first);
      std::vector<double> voxels;
      for (auto n : sizes)
        voxels.push_back(raw.Get("gen", preset, n, "voxels"));

      md << "## Generation, " << preset << " preset\n\n";
      md << "Phantom `" << preset << "` (" << (preset == "cartilage" ? "FOV 80 mm" : "FOV 128 mm")
         << ", the same physical shape on every grid; the phantom itself is not timed). Spacing (mm):";
      for (auto n : sizes)
        md << " " << n << "^3: " << Fmt(raw.Get("gen", preset, n, "spacing mm"), 4) << ";";
      md << " runs (generation / peers):";
      for (auto n : sizes)
        md << " " << Fmt(raw.Get("gen", preset, n, "repeats"), 2) << " / "
           << Fmt(raw.Get("gen", preset, n, "peer repeats"), 2) << (n == sizes.back() ? "" : ";");
      md << ".\n\n| step (ms) |";
      for (auto n : sizes)
        md << " " << n << "^3 |";
      md << " k (time ~ voxels^k), all sizes | k, two largest sizes |\n|---|";
      for (std::size_t i = 0; i < sizes.size(); ++i)
        md << "---:|";
      md << "---:|---:|\n";
      for (const auto & step : steps)
      {
        std::vector<double> t;
        for (auto n : sizes)
          t.push_back(raw.Get("gen", preset, n, "time " + step));
        const double k = GrowthExponent(voxels, t);
        // The local exponent between the two largest grids, where fixed costs no longer hide the growth.
        const double kLarge = sizes.size() >= 2 ? GrowthExponent({ voxels[sizes.size() - 2], voxels.back() },
                                                                 { t[sizes.size() - 2], t.back() })
                                                : NaN;
        if (step == "whole generation")
        {
          wholeExponent[preset] = k;
          wholeExponent[preset + ", two largest sizes"] = kLarge;
        }
        md << "| " << (step == "whole generation" ? "**whole generation**" : step) << " |";
        for (double v : t)
          md << " " << Ms(v) << " |";
        md << " " << Fmt(k, 3) << " | " << Fmt(kLarge, 3) << " |\n";
        csv << "fit," << preset << ",0,exponent " << step << ',' << std::setprecision(6) << k << '\n';
        csv << "fit," << preset << ",0,exponent two largest sizes " << step << ',' << std::setprecision(6) << kLarge
            << '\n';
        for (std::size_t i = 0; i < sizes.size(); ++i)
          if (std::isfinite(t[i]))
            plot << preset << '\t' << step << '\t' << voxels[i] << '\t' << t[i] << '\n';
        if (step == "whole generation")
        {
          if (std::isfinite(t.back()))
            for (std::size_t i = 0; i < sizes.size(); ++i)
              plot << preset << "\treference: time ~ voxels\t" << voxels[i] << '\t'
                   << t.back() * voxels[i] / voxels.back() << '\n';
        }
      }
      md << "\nModel: ";
      for (auto n : sizes)
        md << n << "^3 " << Fmt(raw.Get("gen", preset, n, "model masses"), 5) << " masses ("
           << Fmt(raw.Get("gen", preset, n, "model surface masses"), 5) << " surface), "
           << Fmt(raw.Get("gen", preset, n, "model springs"), 5) << " springs; ";
      md << "\n\n| memory | ";
      for (auto n : sizes)
        md << n << "^3 | ";
      md << "\n|---|";
      for (std::size_t i = 0; i < sizes.size(); ++i)
        md << "---:|";
      md << "\n| input (uint8 segmentation + float image), MB |";
      for (auto n : sizes)
        md << " " << Fmt(raw.Get("gen", preset, n, "input MB"), 4) << " |";
      md << "\n| process RSS before generation (inputs held), MB |";
      for (auto n : sizes)
        md << " " << Fmt(raw.Get("gen", preset, n, "memory baseline MB"), 4) << " |";
      md << "\n| peak RSS during generation, MB |";
      for (auto n : sizes)
        md << " " << Fmt(raw.Get("gen", preset, n, "memory peak MB"), 4) << " |";
      md << "\n| **peak / input bytes** |";
      for (auto n : sizes)
        md << " " << Fmt(raw.Get("gen", preset, n, "memory peak MB") / raw.Get("gen", preset, n, "input MB"), 3)
           << " |";
      md << "\n| (peak − before) / segmentation bytes |";
      for (auto n : sizes)
        md << " "
           << Fmt((raw.Get("gen", preset, n, "memory peak MB") - raw.Get("gen", preset, n, "memory baseline MB")) /
                    (raw.Get("gen", preset, n, "input MB") / 5.0),
                  3)
           << " |";
      {
        // The stated bound, at the largest size (at small sizes the process's own tens of MB dominate).
        const unsigned int largest = sizes.back();
        const double       ratio =
          raw.Get("gen", preset, largest, "memory peak MB") / raw.Get("gen", preset, largest, "input MB");
        md << "\n\nMemory bound: the peak during generation stays within " << Fmt(kMemoryBound, 2)
           << " times the input's bytes on large inputs; at " << largest << "^3 it is " << Fmt(ratio, 3) << " ("
           << (std::isfinite(ratio) && ratio <= kMemoryBound ? "met" : "NOT met") << ").";
      }
      md << "\n\n";

      // Peers of the generation.
      md << "Peers on the same masks (ms; ratio = SMSM / peer, below 1 means SMSM is faster):\n\n| | ";
      for (auto n : sizes)
        md << n << "^3 | ";
      md << "\n|---|";
      for (std::size_t i = 0; i < sizes.size(); ++i)
        md << "---:|";
      auto rowOf = [&](const std::string & label, const std::function<std::string(unsigned int)> & cell) {
        md << "\n| " << label << " |";
        for (auto n : sizes)
          md << " " << cell(n) << " |";
      };
      auto g = [&](unsigned int n, const std::string & q) { return raw.Get("gen", preset, n, q); };
      rowOf("SurfaceSensorMeshFilter (whole, standalone)",
            [&](unsigned int n) { return Ms(g(n, "peer SurfaceSensorMeshFilter seconds")); });
      rowOf("  its dense surface step (marching cubes + smoothing)",
            [&](unsigned int n) { return Ms(g(n, "peer SurfaceSensorMeshFilter dense surface seconds")); });
      rowOf("  mask downsampling factor / dense triangles", [&](unsigned int n) {
        return Fmt(g(n, "peer SurfaceSensorMeshFilter downsampling"), 2) + " / " +
               Fmt(g(n, "peer SurfaceSensorMeshFilter dense faces"), 7);
      });
      rowOf("ITK BinaryMask3DMeshSource (object mask, full resolution)",
            [&](unsigned int n) { return Ms(g(n, "peer BinaryMask3DMeshSource seconds")); });
      rowOf("  its triangles", [&](unsigned int n) { return Fmt(g(n, "peer BinaryMask3DMeshSource triangles"), 8); });
      rowOf("**ratio SurfaceSensorMeshFilter / BinaryMask3DMeshSource**", [&](unsigned int n) {
        return Fmt(g(n, "peer SurfaceSensorMeshFilter seconds") / g(n, "peer BinaryMask3DMeshSource seconds"), 3);
      });
      rowOf("ratio dense surface step / BinaryMask3DMeshSource", [&](unsigned int n) {
        return Fmt(
          g(n, "peer SurfaceSensorMeshFilter dense surface seconds") / g(n, "peer BinaryMask3DMeshSource seconds"), 3);
      });
      bool haveMesh3 = false;
      for (auto n : sizes)
        haveMesh3 = haveMesh3 || std::isfinite(g(n, "peer Mesh_3 seconds"));
      if (haveMesh3)
      {
        rowOf("CGAL Mesh_3 (label image, tuned to the model's vertex count)",
              [&](unsigned int n) { return Ms(g(n, "peer Mesh_3 seconds")); });
        rowOf("  Mesh_3 vertices / model masses", [&](unsigned int n) {
          return Fmt(g(n, "peer Mesh_3 vertices"), 6) + " / " + Fmt(g(n, "model masses"), 6);
        });
        rowOf("  Mesh_3 facet/cell size (mm)", [&](unsigned int n) { return Fmt(g(n, "peer Mesh_3 size mm"), 3); });
        rowOf("**ratio whole generation / Mesh_3**",
              [&](unsigned int n) { return Fmt(g(n, "time whole generation") / g(n, "peer Mesh_3 seconds"), 3); });
        for (std::size_t i = 0; i < sizes.size(); ++i)
          if (std::isfinite(g(sizes[i], "peer Mesh_3 seconds")))
            plot << preset << "\tpeer CGAL Mesh_3\t" << voxels[i] << '\t' << g(sizes[i], "peer Mesh_3 seconds") << '\n';
      }
      else
      {
        md << "\n| CGAL Mesh_3 | not built (configure with -DSMSM_BENCHMARK_MESH3=ON) |";
      }
      for (std::size_t i = 0; i < sizes.size(); ++i)
        if (std::isfinite(g(sizes[i], "peer BinaryMask3DMeshSource seconds")))
          plot << preset << "\tpeer ITK BinaryMask3DMeshSource\t" << voxels[i] << '\t'
               << g(sizes[i], "peer BinaryMask3DMeshSource seconds") << '\n';
      md << "\n\nLoad average (1 min) at the start of each size:";
      for (auto n : sizes)
        md << " " << n << "^3: " << Fmt(g(n, "load average"), 3) << ";";
      md << " threads: " << Fmt(g(sizes.front(), "threads"), 2) << ".\n\n";
    }
  }
  for (const auto & e : wholeExponent)
  {
    md << "Growth exponent of the whole generation, " << e.first << ": **k = " << Fmt(e.second, 3)
       << "** (target k <= 1.05: " << (std::isfinite(e.second) && e.second <= 1.05 ? "met" : "NOT met") << ").\n\n";
  }

  if (raw.rows.count("seg"))
  {
    auto s = [&](const std::string & c, unsigned int n, const std::string & q) { return raw.Get("seg", c, n, q); };
    md << "## Segmentation (registration)\n\n";
    md << "Model generated from the sample phantom (ventricle 96^3 at 1.5 mm, cartilage 112^3 at 0.7 mm, the `smsm "
          "demo` cases), SMSMRegistrationFilter with default parameters, model placed at the identity, on the patient "
          "phantom (ventricle: 25% perfusion defect, scale 1.1, rotated 10 degrees about (1,1,0), shifted 4 mm, "
          "deformed 2 mm; cartilage: scale 1.05, 6 degrees, 1 mm deformation, 4 gaps). Dice against the true wall / "
          "cartilage.\n\n";
    md << "| case | time to convergence incl. features + voxelisation (ms) | of which features (ms) | iterations | "
          "converged | iterations/s (dynamics) | Dice |\n|---|---:|---:|---:|---:|---:|---:|\n";
    for (const auto & c : raw.rows.at("seg"))
    {
      for (const auto & n : c.second)
      {
        if (!std::isfinite(s(c.first, n.first, "smsm seconds")))
          continue;
        md << "| " << c.first << " (" << n.first << "^3, " << Fmt(s(c.first, n.first, "smsm model masses"), 5)
           << " masses) | " << Ms(s(c.first, n.first, "smsm seconds")) << " | "
           << Ms(s(c.first, n.first, "smsm feature seconds")) << " | " << Fmt(s(c.first, n.first, "smsm iterations"), 5)
           << " | " << (s(c.first, n.first, "smsm converged") > 0.5 ? "yes" : "no") << " | "
           << Fmt(s(c.first, n.first, "smsm iterations per second"), 4) << " | "
           << Fmt(s(c.first, n.first, "smsm dice"), 3) << " |\n";
      }
    }
    const double ventricle = s("ventricle", 96, "smsm seconds");
    md << "\nTarget: ventricle segmentation under 100 ms including the feature computation: "
       << (std::isfinite(ventricle) && ventricle < 0.1 ? "met" : "NOT met") << " (" << Ms(ventricle) << " ms).\n\n";

    md << "### Peers on the ventricle patient (same image, same start: the sample's segmentation / surface)\n\n";
    md << "| method | time on the patient image (ms) | SMSM / peer time | Dice (true wall) | details |\n"
          "|---|---:|---:|---:|---|\n";
    md << "| SMSM (SMSMRegistrationFilter, defaults) | " << Ms(ventricle) << " | 1 | "
       << Fmt(s("ventricle", 96, "smsm dice"), 3) << " | " << Fmt(s("ventricle", 96, "smsm iterations"), 5)
       << " iterations; model generation (once, from the sample): " << Ms(s("ventricle", 96, "smsm generation seconds"))
       << " ms |\n";
    const double simplex = s("ventricle", 96, "simplex seconds");
    md << "| ITK DeformableSimplexMesh3DFilter | " << Ms(simplex) << " | " << Fmt(ventricle / simplex, 3) << " | "
       << Fmt(s("ventricle", 96, "simplex dice"), 3) << " | edge map "
       << Ms(s("ventricle", 96, "simplex feature seconds")) << " ms, 500 iterations "
       << Ms(s("ventricle", 96, "simplex deformation seconds")) << " ms, voxelisation "
       << Ms(s("ventricle", 96, "simplex voxelisation seconds")) << " ms; initial mesh ("
       << Fmt(s("ventricle", 96, "simplex mesh points"), 6) << " simplex points) "
       << Ms(s("ventricle", 96, "simplex initial mesh seconds")) << " ms |\n";
    for (const std::string p : { "0", "1" })
    {
      const std::string name = "level set p" + p;
      const double      t = s("ventricle", 96, name + " seconds");
      md << "| ITK GeodesicActiveContourLevelSetImageFilter, propagation " << p << " | " << Ms(t) << " | "
         << Fmt(ventricle / t, 3) << " | " << Fmt(s("ventricle", 96, name + " dice"), 3) << " | speed image "
         << Ms(s("ventricle", 96, name + " feature seconds")) << " ms, "
         << Fmt(s("ventricle", 96, name + " iterations"), 4) << " iterations "
         << Ms(s("ventricle", 96, name + " evolution seconds")) << " ms; initial signed distance "
         << Ms(s("ventricle", 96, name + " initial distance seconds")) << " ms |\n";
    }
    md
      << "\nPeer parameters (from ITK's own examples and the Software Guide): sigmoid alpha = (K1 − K2)/6 and beta = "
         "(K1 + K2)/2 with K1 = "
      << Fmt(s("ventricle", 96, "sigmoid K1 (edge |grad|)"), 4)
      << " (median gradient magnitude on the sample segmentation's boundary voxels) and K2 = "
      << Fmt(s("ventricle", 96, "sigmoid K2 (median |grad|)"), 4)
      << " (median over the sample image), gradient magnitude by recursive Gaussian of sigma 1.5 mm (one voxel). "
         "Simplex mesh: BinaryMask3DMeshSource of the sample segmentation -> TriangleMeshToSimplexMeshFilter; edge map "
         "= sigmoid (alpha > 0, high on edges) -> GradientRecursiveGaussian (sigma 1 voxel), as in ITK's "
         "DeformableSimplexMesh3DFilter test; alpha 0.1, beta 0.1 (towards edges), gamma 0.05, rigidity 1, 500 "
         "iterations (the test runs 100 x 5); computed on the unit grid because the filter reads the gradient at "
         "positions taken as voxel indices; SimplexMeshToTriangleMeshFilter -> TriangleMeshToBinaryImageFilter. "
         "Level set: initial level set = signed Maurer distance of the sample segmentation (mm, negative inside), "
         "speed = sigmoid with alpha < 0 (low on edges), curvature scaling 1, advection scaling 1 (the example's "
         "values), propagation scaling 0 and 1, maximum RMS error 0.02, 300 iterations, threshold at 0. The time of "
         "each method counts what it does on the patient image (features, evolution, voxelisation), not the "
         "preparation from the sample (model generation, initial mesh, initial distance map), listed separately.\n\n";
  }
  md << "![time against voxels](time-vs-size.png)\n";
  std::printf("wrote %s/results.md, results.csv, plot-data.tsv\n", outDir.c_str());
  return 0;
}

int
Usage(const char * program)
{
  std::fprintf(stderr,
               "usage: %s generation --preset ventricle|cartilage --size N [--repeats R] [--peer-repeats R]\n"
               "       %s segmentation|peers [--repeats R]\n"
               "       %s report RAW.csv OUTPUT_DIR [--note TEXT]...\n",
               program,
               program,
               program);
  return 2;
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc < 2)
  {
    return Usage(argv[0]);
  }
  const std::string        mode = argv[1];
  std::string              preset = "ventricle";
  unsigned int             size = 128, repeats = 3, peerRepeats = 0;
  std::vector<std::string> positional, notes;
  for (int i = 2; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--preset" && i + 1 < argc)
      preset = argv[++i];
    else if (a == "--size" && i + 1 < argc)
      size = static_cast<unsigned int>(std::atoi(argv[++i]));
    else if (a == "--repeats" && i + 1 < argc)
      repeats = static_cast<unsigned int>(std::max(1, std::atoi(argv[++i])));
    else if (a == "--peer-repeats" && i + 1 < argc)
      peerRepeats = static_cast<unsigned int>(std::max(1, std::atoi(argv[++i])));
    else if (a == "--note" && i + 1 < argc)
      notes.emplace_back(argv[++i]);
    else if (!a.empty() && a[0] != '-')
      positional.push_back(a);
    else
      return Usage(argv[0]);
  }
  try
  {
    if (mode == "generation" && (preset == "ventricle" || preset == "cartilage") && size >= 16 && size <= 1024)
    {
      return RunGeneration(preset, size, repeats, peerRepeats > 0 ? peerRepeats : repeats);
    }
    if (mode == "segmentation" || mode == "peers")
    {
      return RunSegmentation(repeats, mode == "peers");
    }
    if (mode == "report" && positional.size() == 2)
    {
      return RunReport(positional[0], positional[1], notes);
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    std::fprintf(stderr, "smsmSuiteBenchmark: %s\n", e.GetDescription());
    return 1;
  }
  catch (const std::exception & e)
  {
    std::fprintf(stderr, "smsmSuiteBenchmark: %s\n", e.what());
    return 1;
  }
  return Usage(argv[0]);
}
