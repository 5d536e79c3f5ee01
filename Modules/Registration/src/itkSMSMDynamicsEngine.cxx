/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "detail/itkSMSMDynamicsEngine.h"
#include "detail/itkSMSMVectorMath.h"

#include "itkMacro.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <tuple>
#include <utility>

namespace itk
{

namespace
{
using V3 = SMSMVector3;
using namespace SMSMVectorMath;
using M3 = SMSMMatrix3;

inline void
AddScaled(V3 & a, const V3 & b, double s)
{
  a[0] += s * b[0];
  a[1] += s * b[1];
  a[2] += s * b[2];
}
inline V3
Mul(const M3 & R, const V3 & v)
{
  return { R[0] * v[0] + R[1] * v[1] + R[2] * v[2],
           R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
           R[6] * v[0] + R[7] * v[1] + R[8] * v[2] };
}
inline bool
Finite(const V3 & a)
{
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
}

/** The mass-weighted centroid of points and their RMS distance from it. */
std::pair<V3, double>
CentroidAndRadius(const std::vector<V3> & points, const std::vector<double> & mass, double totalMass)
{
  V3 c{ 0, 0, 0 };
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    AddScaled(c, points[i], mass[i] / totalMass);
  }
  double r2 = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    const V3 d = Sub(points[i], c);
    r2 += mass[i] * Dot(d, d);
  }
  return { c, points.empty() ? 0.0 : std::sqrt(r2 / totalMass) };
}

/** a^p for a in [0, 1]: repeated squaring when p is a small whole number (the usual case), else std::pow. */
inline double
AlignmentPower(double a, double p)
{
  if (p >= 0.0 && p <= 64.0 && p == std::floor(p))
  {
    auto   e = static_cast<unsigned int>(p);
    double result = 1.0;
    double base = a;
    while (e != 0)
    {
      if (e & 1u)
      {
        result *= base;
      }
      base *= base;
      e >>= 1u;
    }
    return result;
  }
  return std::pow(a, p);
}

void
Parallel(MultiThreaderBase * threader, std::size_t n, const std::function<void(std::size_t)> & f)
{
  // Small problems run serially: the thread pool's overhead would dominate. Either way every item is
  // computed by the same code into its own slot, so the results do not depend on the choice.
  if (threader == nullptr || n < 64 || threader->GetNumberOfWorkUnits() < 2)
  {
    for (std::size_t i = 0; i < n; ++i)
    {
      f(i);
    }
    return;
  }
  threader->ParallelizeArray(
    0, n, [&f](SizeValueType i) { f(i); }, nullptr);
}

void
BuildRows(std::size_t                                                  n,
          const std::vector<std::pair<std::uint32_t, std::uint32_t>> & pairs,
          std::vector<std::size_t> &                                   start,
          std::vector<std::uint32_t> &                                 list)
{
  // pairs: (row, value), appended in ascending value order per row by a stable counting sort.
  start.assign(n + 1, 0);
  for (const auto & p : pairs)
  {
    ++start[p.first + 1];
  }
  for (std::size_t i = 0; i < n; ++i)
  {
    start[i + 1] += start[i];
  }
  list.assign(pairs.size(), 0);
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (const auto & p : pairs)
  {
    list[fill[p.first]++] = p.second;
  }
}
} // namespace

void
SMSMDynamicsEngine::Initialize(const ModelType &                model,
                               const std::vector<SMSMVector3> & initialPositions,
                               const std::vector<double> &      sensorWeights,
                               const Parameters &               parameters,
                               const SMSMImageFeatures *        features)
{
  const std::size_t n = model.GetNumberOfMasses();
  if (initialPositions.size() != n || sensorWeights.size() != n)
  {
    itkGenericExceptionMacro("SMSMDynamicsEngine: " << n << " masses but " << initialPositions.size()
                                                    << " initial positions and " << sensorWeights.size()
                                                    << " sensor weights.");
  }
  if (!(parameters.timeStep > 0.0) || !(parameters.maximumStepLength > 0.0) || !(parameters.damping >= 0.0))
  {
    itkGenericExceptionMacro("SMSMDynamicsEngine: the time step and the step cap must be positive and the "
                             "damping non-negative.");
  }
  m_Parameters = parameters;
  m_Features = (features != nullptr && !features->IsEmpty()) ? features : nullptr;
  m_Rest.resize(n);
  m_Positions = initialPositions;
  m_NewPositions = initialPositions;
  m_Velocities.assign(n, V3{ 0, 0, 0 });
  m_NewVelocities.assign(n, V3{ 0, 0, 0 });
  m_Mass.resize(n);
  m_Fixed.resize(n);
  m_Kind.resize(n);
  m_Target.resize(n);
  m_Tolerance.resize(n);
  m_Polarity.resize(n);
  m_RestNormal.assign(n, V3{ 0, 0, 0 });
  m_SensorWeight = sensorWeights;
  m_TotalMass = 0.0;
  for (std::size_t i = 0; i < n; ++i)
  {
    const ModelType::Mass & mass = model.GetMasses()[i];
    m_Rest[i] = { mass.position[0], mass.position[1], mass.position[2] };
    if (!Finite(m_Rest[i]) || !Finite(m_Positions[i]))
    {
      itkGenericExceptionMacro("SMSMDynamicsEngine: mass " << i << " has a non-finite position.");
    }
    if (!(mass.mass > 0.0) || !std::isfinite(mass.mass))
    {
      itkGenericExceptionMacro("SMSMDynamicsEngine: mass " << i << " has mass value " << mass.mass
                                                           << "; mass values must be positive.");
    }
    m_Mass[i] = mass.mass;
    m_TotalMass += mass.mass;
    m_Fixed[i] = mass.fixed ? 1 : 0;
    m_Kind[i] = mass.sensorKind == StableMassSpringModelEnums::SensorKind::Contour ? 1 : 0;
    m_Target[i] = mass.targetIntensity;
    m_Tolerance[i] = mass.intensityTolerance > 0.0 ? mass.intensityTolerance : 1.0;
    m_Polarity[i] = mass.polarity < 0 ? -1.0 : 1.0;
    if (!std::isfinite(m_SensorWeight[i]))
    {
      m_SensorWeight[i] = 0.0;
    }
  }
  // Springs and adjacency.
  m_Springs.clear();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::size_t s = 0; s < model.GetNumberOfSprings(); ++s)
  {
    const ModelType::Spring & spring = model.GetSprings()[s];
    if (spring.first >= n || spring.second >= n || spring.first == spring.second)
    {
      itkGenericExceptionMacro("SMSMDynamicsEngine: spring " << s << " joins masses " << spring.first << " and "
                                                             << spring.second << " (the model has " << n
                                                             << " masses); validate the model.");
    }
    SpringData d;
    d.a = spring.first;
    d.b = spring.second;
    d.restLength = spring.restLength;
    d.restDirection = { spring.restDirection[0], spring.restDirection[1], spring.restDirection[2] };
    d.stiffness = spring.stiffness;
    const double dn = Norm(d.restDirection);
    if (!(d.restLength > 0.0) || !std::isfinite(d.restLength) || !(dn > 0.0) || !std::isfinite(dn))
    {
      itkGenericExceptionMacro("SMSMDynamicsEngine: spring " << s << " has rest length " << d.restLength
                                                             << " and a rest direction of length " << dn
                                                             << "; anchor the model (Anchor()).");
    }
    d.restDirection = { d.restDirection[0] / dn, d.restDirection[1] / dn, d.restDirection[2] / dn };
    m_Springs.push_back(d);
    pairs.emplace_back(d.a, static_cast<std::uint32_t>(s));
    pairs.emplace_back(d.b, static_cast<std::uint32_t>(s));
  }
  BuildRows(n, pairs, m_SpringStart, m_SpringList);
  m_SpringForce.assign(m_Springs.size(), V3{ 0, 0, 0 });
  m_SpringEnergy.assign(m_Springs.size(), { 0.0, 0.0 });
  // Mass scaling: a bound on the stiffness acting on each mass (springs, torsion, sensor) sets the
  // smallest inertia for which the explicit step stays stable.
  m_Inertia.resize(n);
  m_Stiffness.resize(n);
  {
    const double dt2 = m_Parameters.timeStep * m_Parameters.timeStep;
    for (std::size_t i = 0; i < n; ++i)
    {
      double stiffness = std::abs(m_SensorWeight[i]);
      for (std::size_t k = m_SpringStart[i]; k < m_SpringStart[i + 1]; ++k)
      {
        stiffness += std::abs(m_Parameters.springWeight * m_Springs[m_SpringList[k]].stiffness) +
                     std::abs(m_Parameters.torsionWeight);
      }
      m_Stiffness[i] = stiffness;
      m_Inertia[i] = std::max(m_Mass[i], dt2 * stiffness);
      if (!std::isfinite(m_Inertia[i]))
      {
        itkGenericExceptionMacro("SMSMDynamicsEngine: mass " << i
                                                             << " gets a non-finite inertia; the weights, the spring "
                                                                "stiffnesses and the time step must be finite.");
      }
    }
  }
  this->ReconstructRestShape();
  // Rest centroid and radius.
  std::tie(m_RestCentroid, m_RestRadius) = CentroidAndRadius(m_Rest, m_Mass, m_TotalMass);
  m_SizeFactor = 1.0;


  // Rest normals: area-weighted normals of the rest shape's faces; the model's stored normal for masses
  // on no face.
  for (std::size_t f = 0; f < model.GetNumberOfFaces(); ++f)
  {
    const ModelType::Face & face = model.GetFaces()[f];
    if (face.a >= n || face.b >= n || face.c >= n)
    {
      itkGenericExceptionMacro("SMSMDynamicsEngine: face " << f << " references a mass that does not exist.");
    }
    const V3 c = Cross(Sub(m_Rest[face.b], m_Rest[face.a]), Sub(m_Rest[face.c], m_Rest[face.a]));
    for (std::uint32_t v : { face.a, face.b, face.c })
    {
      AddScaled(m_RestNormal[v], c, 1.0);
    }
  }
  m_HasContourSensors = false;
  m_EdgeShift.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
  {
    double length = Norm(m_RestNormal[i]);
    if (!(length > 0.0))
    {
      const auto & stored = model.GetMasses()[i].normal;
      m_RestNormal[i] = { stored[0], stored[1], stored[2] };
      length = Norm(m_RestNormal[i]);
    }
    m_RestNormal[i] = length > 0.0 && std::isfinite(length)
                        ? V3{ m_RestNormal[i][0] / length, m_RestNormal[i][1] / length, m_RestNormal[i][2] / length }
                        : V3{ 0, 0, 0 };
    m_HasContourSensors = m_HasContourSensors || (m_Kind[i] == 1 && m_SensorWeight[i] != 0.0);
  }
  // Mean curvature of the rest surface at each mass, from its face neighbours: for a neighbour j at
  // offset d = x_i - x_j, 2 n_i.d / |d|^2 is the normal curvature along d (1/R on a sphere of radius R,
  // positive where convex). Interior edges are seen from both faces, so every neighbour counts equally.
  std::vector<double>      curvatureSum(n, 0.0);
  std::vector<std::size_t> curvatureCount(n, 0);
  for (const ModelType::Face & face : model.GetFaces())
  {
    const std::uint32_t v[3] = { face.a, face.b, face.c };
    for (unsigned int e = 0; e < 3; ++e)
    {
      const std::uint32_t i = v[e];
      const std::uint32_t j = v[(e + 1) % 3];
      const V3            d = Sub(m_Rest[i], m_Rest[j]);
      const double        d2 = Dot(d, d);
      if (d2 > 0.0)
      {
        curvatureSum[i] += 2.0 * Dot(m_RestNormal[i], d) / d2;
        curvatureSum[j] -= 2.0 * Dot(m_RestNormal[j], d) / d2;
        ++curvatureCount[i];
        ++curvatureCount[j];
      }
    }
  }
  m_MeanCurvature.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
  {
    if (curvatureCount[i] > 0)
    {
      m_MeanCurvature[i] = curvatureSum[i] / static_cast<double>(curvatureCount[i]);
    }
  }

  // Learned profiles of the contour sensors.
  const ModelType::ProfileSettings & profiles = model.GetProfileSettings();
  m_ProfileHalfLength = profiles.IsEnabled() ? profiles.halfLength : 0;
  m_ProfileLevels = profiles.IsEnabled() ? profiles.levels : 0;
  const std::size_t profileValues = std::size_t{ profiles.Width() } * m_ProfileLevels;
  m_HasProfile.assign(n, 0);
  m_Profiles.assign(profileValues * n, 0.0f);
  for (std::size_t i = 0; i < n && profileValues > 0; ++i)
  {
    const std::vector<float> & profile = model.GetMasses()[i].profile;
    if (m_Kind[i] == 1 && profile.size() == profileValues)
    {
      std::copy(profile.begin(), profile.end(), m_Profiles.begin() + static_cast<std::ptrdiff_t>(i * profileValues));
      m_HasProfile[i] = 1;
    }
  }

  // 1- and 2-ring neighbourhoods for the mass frame.
  m_RingStart.assign(1, 0);
  m_RingList.clear();
  m_RingRestCentroid.assign(n, V3{ 0, 0, 0 });
  m_RingRegularisation.assign(n, 0.0);
  m_MassCovariance.assign(n, M3{});
  m_SpringRotation.assign(m_Springs.size(), M3{ 1, 0, 0, 0, 1, 0, 0, 0, 1 });
  if (m_Parameters.frame == TorsionFrame::Mass)
  {
    auto neighbour = [this](std::size_t i, std::uint32_t s) {
      return m_Springs[s].a == i ? m_Springs[s].b : m_Springs[s].a;
    };
    for (std::size_t i = 0; i < n; ++i)
    {
      std::set<std::uint32_t> ring{ static_cast<std::uint32_t>(i) };
      for (std::size_t k = m_SpringStart[i]; k < m_SpringStart[i + 1]; ++k)
      {
        const std::uint32_t j = neighbour(i, m_SpringList[k]);
        ring.insert(j);
        for (std::size_t l = m_SpringStart[j]; l < m_SpringStart[j + 1]; ++l)
        {
          ring.insert(neighbour(j, m_SpringList[l]));
        }
      }
      double mass = 0.0;
      V3     c{ 0, 0, 0 };
      for (std::uint32_t k : ring)
      {
        m_RingList.push_back(k);
        mass += m_Mass[k];
        AddScaled(c, m_Rest[k], m_Mass[k]);
      }
      c = { c[0] / mass, c[1] / mass, c[2] / mass };
      double spread = 0.0;
      for (std::uint32_t k : ring)
      {
        const V3 d = Sub(m_Rest[k], c);
        spread += m_Mass[k] * Dot(d, d);
      }
      m_RingRestCentroid[i] = c;
      // Regularisation towards the model rotation: tiny for a well-spread neighbourhood, decisive for
      // the undetermined rotation of a collinear one.
      m_RingRegularisation[i] = 0.05 * spread + 1e-12;
      m_RingStart.push_back(m_RingList.size());
    }
  }

  this->ComputeSamplingPatterns();
  m_Results.assign(n, MassResult{});
  m_ProfileTarget.assign(n, V3{ 0, 0, 0 });
  m_ProfileTargetValid.assign(n, 0);
  m_ModelRotation = M3{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  m_NormalRotation = m_ModelRotation;
}

void
SMSMDynamicsEngine::SetLevel(const Parameters & parameters, const SMSMImageFeatures * features)
{
  if (parameters.timeStep != m_Parameters.timeStep || parameters.springWeight != m_Parameters.springWeight ||
      parameters.torsionWeight != m_Parameters.torsionWeight || parameters.frame != m_Parameters.frame)
  {
    itkGenericExceptionMacro("SMSMDynamicsEngine::SetLevel: the time step, the weights and the torsion frame of a "
                             "level must be those the engine was initialised with.");
  }
  m_Parameters = parameters;
  m_Features = (features != nullptr && !features->IsEmpty()) ? features : nullptr;
  this->ComputeSamplingPatterns();
  std::fill(m_ProfileTargetValid.begin(), m_ProfileTargetValid.end(), 0);
}

void
SMSMDynamicsEngine::ComputeSamplingPatterns()
{
  const std::size_t n = m_Positions.size();
  // The smoothed edge lies sigma^2 H inside the true one on a convex part. Bounded: a crease or a noisy vertex
  // must not move the edge by more than a third of sigma.
  const double sigma = m_Parameters.edgeSmoothingSigma;
  m_EdgeShift.assign(n, 0.0);
  for (std::size_t i = 0; i < n && sigma > 0.0; ++i)
  {
    m_EdgeShift[i] = std::clamp(sigma * sigma * m_MeanCurvature[i], -sigma / 3.0, sigma / 3.0);
  }
  m_IntensityOffsets.clear();
  const double rho = std::max(0.0, m_Parameters.intensitySensorRadius);
  const double h = m_Parameters.intensitySampleSpacing > 0.0 ? m_Parameters.intensitySampleSpacing : rho;
  if (rho > 0.0 && h > 0.0)
  {
    const int k = std::min(8, static_cast<int>(std::floor(rho / h + 1e-9)));
    for (int z = -k; z <= k; ++z)
    {
      for (int y = -k; y <= k; ++y)
      {
        for (int x = -k; x <= k; ++x)
        {
          const V3 o{ x * h, y * h, z * h };
          if (Dot(o, o) <= rho * rho * (1.0 + 1e-9))
          {
            m_IntensityOffsets.push_back(o);
          }
        }
      }
    }
  }
  m_IntensityIndexOffsets.clear();
  if (m_Features != nullptr)
  {
    for (const V3 & o : m_IntensityOffsets)
    {
      m_IntensityIndexOffsets.push_back(m_Features->OffsetToIndex(o));
    }
  }
  m_ContourSteps.clear();
  const double L = std::max(0.0, m_Parameters.contourSearchDistance);
  const double ds = m_Parameters.contourSampleStep > 0.0 ? m_Parameters.contourSampleStep : std::max(L, 1.0);
  const int    ks = std::min(400, static_cast<int>(std::floor(L / ds + 1e-9)));
  for (int k = -ks; k <= ks; ++k)
  {
    m_ContourSteps.push_back(k * ds);
  }
}

void
SMSMDynamicsEngine::ReconstructRestShape()
{
  // The rest shape is what the springs' rest vectors L_ij d_ij describe. For an anchored model it is the
  // mass positions (kept exactly); otherwise (e.g. the deformed output of an earlier adaptation) it is the
  // least-squares solution of X_j - X_i = L_ij d_ij, found by conjugate gradients on the graph Laplacian
  // starting from the positions, which keeps each connected component's centroid.
  const std::size_t n = m_Rest.size();
  double            mismatch = 0.0;
  double            scale = 0.0;
  for (const SpringData & s : m_Springs)
  {
    const V3 r = Sub(m_Rest[s.b], m_Rest[s.a]);
    const V3 e{ r[0] - s.restLength * s.restDirection[0],
                r[1] - s.restLength * s.restDirection[1],
                r[2] - s.restLength * s.restDirection[2] };
    mismatch = std::max(mismatch, Norm(e));
    scale = std::max(scale, s.restLength);
  }
  if (!(mismatch > 1e-9 * std::max(scale, 1.0)))
  {
    return;
  }
  std::vector<double> degree(n, 0.0);
  std::vector<V3>     b(n, V3{ 0, 0, 0 });
  for (const SpringData & s : m_Springs)
  {
    degree[s.a] += 1.0;
    degree[s.b] += 1.0;
    AddScaled(b[s.b], s.restDirection, s.restLength);
    AddScaled(b[s.a], s.restDirection, -s.restLength);
  }
  auto apply = [&](const std::vector<V3> & x, std::vector<V3> & y) {
    for (std::size_t i = 0; i < n; ++i)
    {
      y[i] = { degree[i] * x[i][0], degree[i] * x[i][1], degree[i] * x[i][2] };
    }
    for (const SpringData & s : m_Springs)
    {
      AddScaled(y[s.a], x[s.b], -1.0);
      AddScaled(y[s.b], x[s.a], -1.0);
    }
  };
  std::vector<V3> x = m_Rest;
  std::vector<V3> r(n), p(n), q(n);
  apply(x, q);
  double rr = 0.0;
  double bb = 0.0;
  for (std::size_t i = 0; i < n; ++i)
  {
    r[i] = Sub(b[i], q[i]);
    p[i] = r[i];
    rr += Dot(r[i], r[i]);
    bb += Dot(b[i], b[i]);
  }
  for (unsigned int iteration = 0; iteration < 10 * n + 100 && rr > 1e-28 * std::max(bb, 1e-30); ++iteration)
  {
    apply(p, q);
    double pq = 0.0;
    for (std::size_t i = 0; i < n; ++i)
    {
      pq += Dot(p[i], q[i]);
    }
    if (!(pq > 0.0))
    {
      break;
    }
    const double alpha = rr / pq;
    double       next = 0.0;
    for (std::size_t i = 0; i < n; ++i)
    {
      AddScaled(x[i], p[i], alpha);
      AddScaled(r[i], q[i], -alpha);
      next += Dot(r[i], r[i]);
    }
    const double beta = next / rr;
    rr = next;
    for (std::size_t i = 0; i < n; ++i)
    {
      p[i] = { r[i][0] + beta * p[i][0], r[i][1] + beta * p[i][1], r[i][2] + beta * p[i][2] };
    }
  }
  for (std::size_t i = 0; i < n; ++i)
  {
    if (Finite(x[i]))
    {
      m_Rest[i] = x[i];
    }
  }
}

void
SMSMDynamicsEngine::ComputeFrames(MultiThreaderBase * threader)
{
  const std::size_t n = m_Positions.size();
  const auto        current = CentroidAndRadius(m_Positions, m_Mass, m_TotalMass);
  const V3 &        c = current.first;
  if (m_Parameters.sizeInvariant && m_RestRadius > 0.0)
  {
    m_SizeFactor = current.second / m_RestRadius;
    if (!(m_SizeFactor > 1e-6) || !std::isfinite(m_SizeFactor))
    {
      m_SizeFactor = 1.0;
    }
    // The prior on scale: the springs follow only the share 1 - lambda of the change of size (in log scale), so
    // they pull gently towards the sample's size, and never beyond the bounded change.
    const double bound = 1.0 + std::max(0.0, m_Parameters.maximumScaleChange);
    const double follow = 1.0 - std::clamp(m_Parameters.scalePrior, 0.0, 1.0);
    m_SizeFactor = std::clamp(std::pow(m_SizeFactor, follow), 1.0 / bound, bound);
  }
  else
  {
    m_SizeFactor = 1.0;
  }
  const bool modelTorsion = m_Parameters.frame != TorsionFrame::World && m_Parameters.torsionWeight != 0.0;
  if (!modelTorsion)
  {
    m_ModelRotation = M3{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    if (!m_HasContourSensors || m_Features == nullptr)
    {
      return;
    }
  }
  M3 H{};
  for (std::size_t i = 0; i < n; ++i)
  {
    const V3     y = Sub(m_Positions[i], c);
    const V3     x = Sub(m_Rest[i], m_RestCentroid);
    const double m = m_Mass[i];
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int q = 0; q < 3; ++q)
      {
        H[3 * r + q] += m * y[r] * x[q];
      }
    }
  }
  m_NormalRotation = SMSMNearestRotation(H);
  if (!modelTorsion)
  {
    return;
  }
  m_ModelRotation = m_NormalRotation;
  if (m_Parameters.frame != TorsionFrame::Mass)
  {
    return;
  }
  Parallel(threader, n, [this](std::size_t i) {
    double mass = 0.0;
    V3     ci{ 0, 0, 0 };
    for (std::size_t k = m_RingStart[i]; k < m_RingStart[i + 1]; ++k)
    {
      const std::uint32_t j = m_RingList[k];
      mass += m_Mass[j];
      AddScaled(ci, m_Positions[j], m_Mass[j]);
    }
    ci = { ci[0] / mass, ci[1] / mass, ci[2] / mass };
    M3 Hi{};
    for (std::size_t k = m_RingStart[i]; k < m_RingStart[i + 1]; ++k)
    {
      const std::uint32_t j = m_RingList[k];
      const V3            y = Sub(m_Positions[j], ci);
      const V3            x = Sub(m_Rest[j], m_RingRestCentroid[i]);
      for (unsigned int r = 0; r < 3; ++r)
      {
        for (unsigned int q = 0; q < 3; ++q)
        {
          Hi[3 * r + q] += m_Mass[j] * y[r] * x[q];
        }
      }
    }
    for (unsigned int e = 0; e < 9; ++e)
    {
      Hi[e] += m_RingRegularisation[i] * m_ModelRotation[e];
    }
    m_MassCovariance[i] = Hi;
  });
  Parallel(threader, m_Springs.size(), [this](std::size_t s) {
    const M3 & Ha = m_MassCovariance[m_Springs[s].a];
    const M3 & Hb = m_MassCovariance[m_Springs[s].b];
    M3         H2;
    for (unsigned int e = 0; e < 9; ++e)
    {
      H2[e] = Ha[e] + Hb[e];
    }
    m_SpringRotation[s] = SMSMNearestRotation(H2);
  });
}

void
SMSMDynamicsEngine::ComputeSpring(std::size_t si)
{
  const Parameters & P = m_Parameters;
  const SpringData & spring = m_Springs[si];
  const M3 &         R = P.frame == TorsionFrame::Mass ? m_SpringRotation[si] : m_ModelRotation;
  const V3           t = Mul(R, spring.restDirection);
  const V3           r = Sub(m_Positions[spring.b], m_Positions[spring.a]);
  const double       l = Norm(r);
  const V3           u = l > 1e-12 ? V3{ r[0] / l, r[1] / l, r[2] / l } : t;
  const double       L = m_SizeFactor * spring.restLength;
  const double       ks = P.springWeight * spring.stiffness;
  // Spring force on the first end: ks (l - L) u; torsion force on the second end w_t theta L p (so
  // -w_t theta L p on the first).
  V3 f{ 0, 0, 0 };
  AddScaled(f, u, ks * (l - L));
  double torsionEnergy = 0.0;
  if (P.torsionWeight != 0.0)
  {
    const double cosine = std::clamp(Dot(u, t), -1.0, 1.0);
    const double theta = std::acos(cosine);
    V3           p{ t[0] - cosine * u[0], t[1] - cosine * u[1], t[2] - cosine * u[2] };
    const double pn = Norm(p);
    if (pn > 1e-12)
    {
      AddScaled(f, p, -P.torsionWeight * theta * L / pn);
    }
    torsionEnergy = 0.5 * P.torsionWeight * theta * theta * L * L;
  }
  m_SpringForce[si] = f;
  m_SpringEnergy[si] = { 0.5 * ks * (l - L) * (l - L), torsionEnergy };
}

void
SMSMDynamicsEngine::ComputeMass(std::size_t i)
{
  MassResult & result = m_Results[i];
  result = MassResult{};
  result.finite = 1;
  const V3 & x = m_Positions[i];
  if (m_Fixed[i])
  {
    m_NewPositions[i] = x;
    m_NewVelocities[i] = V3{ 0, 0, 0 };
    return;
  }
  const Parameters & P = m_Parameters;
  V3                 f{ 0, 0, 0 };
  // Springs and torsion, in ascending spring order; each spring's energy is counted at its first end.
  for (std::size_t k = m_SpringStart[i]; k < m_SpringStart[i + 1]; ++k)
  {
    const std::uint32_t si = m_SpringList[k];
    if (m_Springs[si].a == i)
    {
      AddScaled(f, m_SpringForce[si], 1.0);
      result.energy[0] += m_SpringEnergy[si][0];
      result.energy[1] += m_SpringEnergy[si][1];
    }
    else
    {
      AddScaled(f, m_SpringForce[si], -1.0);
    }
  }
  // Sensors.
  const double w = m_SensorWeight[i];
  if (m_Features != nullptr && w != 0.0)
  {
    if (m_Kind[i] == 0)
    {
      double       sumPhi = 0.0;
      V3           acc{ 0, 0, 0 };
      const double inv2s2 = 0.5 / (m_Tolerance[i] * m_Tolerance[i]);
      // Sampled in the feature block's index space: the offsets were mapped there once.
      const V3 q0 = m_Features->ToContinuousIndex(x);
      for (std::size_t k = 0; k < m_IntensityOffsets.size(); ++k)
      {
        const V3 & oq = m_IntensityIndexOffsets[k];
        double     value;
        if (m_Features->SampleIntensityAtIndex(V3{ q0[0] + oq[0], q0[1] + oq[1], q0[2] + oq[2] }, value))
        {
          const double d = value - m_Target[i];
          const double e = d * d * inv2s2;
          if (e < 40.0) // beyond, phi < 5e-18: nothing to add
          {
            const double phi = std::exp(-e);
            sumPhi += phi;
            AddScaled(acc, m_IntensityOffsets[k], phi);
          }
        }
      }
      if (sumPhi > 1e-3)
      {
        const V3 delta{ acc[0] / sumPhi, acc[1] / sumPhi, acc[2] / sumPhi };
        AddScaled(f, delta, w);
        result.energy[2] = 0.5 * w * Dot(delta, delta);
        result.intensityActive = 1;
      }
    }
    else if (m_HasProfile[i] && P.profileStep > 0.0 && P.profileLevel < m_ProfileLevels)
    {
      V3           n = Mul(m_NormalRotation, m_RestNormal[i]);
      const double nn = Norm(n);
      double       offset = 0.0;
      double       confidence = 0.0;
      if (nn > 0.0 && this->SearchProfile(i, V3{ n[0] / nn, n[1] / nn, n[2] / nn }, offset, confidence))
      {
        // The edge found is a point in the image; it is blended with the one of the previous step, so that a
        // mass between two candidate positions settles instead of jumping between them.
        V3 target{ x[0] + offset * n[0] / nn, x[1] + offset * n[1] / nn, x[2] + offset * n[2] / nn };
        if (m_ProfileTargetValid[i])
        {
          for (unsigned int a = 0; a < 3; ++a)
          {
            target[a] = 0.5 * (target[a] + m_ProfileTarget[i][a]);
          }
        }
        m_ProfileTarget[i] = target;
        m_ProfileTargetValid[i] = 1;
        const V3 pull = Sub(target, x);
        AddScaled(f, pull, w * confidence);
        result.energy[3] = 0.5 * w * confidence * Dot(pull, pull);
        result.contourActive = 1;
        result.confidence = static_cast<float>(confidence);
      }
      else
      {
        m_ProfileTargetValid[i] = 0;
      }
    }
    else if (!m_ContourSteps.empty())
    {
      V3           n = Mul(m_NormalRotation, m_RestNormal[i]);
      const double nn = Norm(n);
      if (nn > 0.0)
      {
        n = { n[0] / nn, n[1] / nn, n[2] / nn };
        const double      Ls = std::max(P.contourSearchDistance, 1e-12);
        const std::size_t K = m_ContourSteps.size();
        double            best = P.contourThreshold;
        std::size_t       bestK = K;
        double            scores[801];
        const V3          q0 = m_Features->ToContinuousIndex(x);
        const V3          dq = m_Features->OffsetToIndex(n);
        for (std::size_t k = 0; k < K; ++k)
        {
          const double sk = m_ContourSteps[k];
          V3           g;
          scores[k] = -1.0;
          if (!m_Features->SampleGradientAtIndex(V3{ q0[0] + sk * dq[0], q0[1] + sk * dq[1], q0[2] + sk * dq[2] }, g))
          {
            continue;
          }
          const double gm = Norm(g);
          double       score = 0.0;
          if (gm > 0.0)
          {
            const double align = -m_Polarity[i] * Dot(g, n) / gm;
            if (align > 0.0)
            {
              score =
                gm * AlignmentPower(align, P.contourExponent) / (1.0 + P.contourDistancePenalty * std::abs(sk) / Ls);
            }
          }
          scores[k] = score;
          if (score > best)
          {
            best = score;
            bestK = k;
          }
        }
        if (bestK < K)
        {
          double target = m_ContourSteps[bestK];
          if (bestK > 0 && bestK + 1 < K && scores[bestK - 1] >= 0.0 && scores[bestK + 1] >= 0.0)
          {
            const double denominator = scores[bestK - 1] - 2.0 * scores[bestK] + scores[bestK + 1];
            if (denominator < 0.0)
            {
              const double delta = std::clamp(0.5 * (scores[bestK - 1] - scores[bestK + 1]) / denominator, -0.5, 0.5);
              target += delta * (m_ContourSteps[1] - m_ContourSteps[0]);
            }
          }
          // Ramp the response in between the threshold and twice the threshold.
          const double threshold = P.contourThreshold;
          const double ramp = threshold > 0.0 ? std::min(1.0, (scores[bestK] - threshold) / threshold) : 1.0;
          // The smoothed edge lies sigma^2 H inside the true one on a convex part: aim beyond it.
          target += m_EdgeShift[i] * m_SizeFactor;
          AddScaled(f, n, w * ramp * target);
          result.energy[3] = 0.5 * w * ramp * target * target;
          result.contourActive = 1;
          result.confidence = static_cast<float>(std::clamp(ramp, 0.0, 1.0));
        }
      }
    }
  }
  // Semi-implicit Euler with implicit damping and the step cap; M is the (scaled) inertia.
  const V3 &   v = m_Velocities[i];
  const double dt = P.timeStep;
  const double M = m_Inertia[i];
  const double damping = 1.0 / (1.0 + P.damping * dt);
  V3 vn{ (v[0] + dt * f[0] / M) * damping, (v[1] + dt * f[1] / M) * damping, (v[2] + dt * f[2] / M) * damping };
  V3 dx{ dt * vn[0], dt * vn[1], dt * vn[2] };
  const double step = Norm(dx);
  if (!std::isfinite(step) || !Finite(f))
  {
    result.finite = 0;
    m_NewPositions[i] = x;
    m_NewVelocities[i] = V3{ 0, 0, 0 };
    return;
  }
  if (step > P.maximumStepLength)
  {
    const double scale = P.maximumStepLength / step;
    dx = { dx[0] * scale, dx[1] * scale, dx[2] * scale };
    vn = { dx[0] / dt, dx[1] / dt, dx[2] / dt };
    result.clamped = 1;
  }
  m_NewPositions[i] = { x[0] + dx[0], x[1] + dx[1], x[2] + dx[2] };
  m_NewVelocities[i] = vn;
  result.displacement = std::min(step, P.maximumStepLength);
  // How far the mass is from the equilibrium of its own forces (net force over the stiffness acting on
  // it, mm): guards against declaring convergence while masses still move slowly (heavy damping, a huge
  // time step) or are still accelerating from rest.
  result.drift = m_Stiffness[i] > 0.0 ? Norm(f) / m_Stiffness[i] : 0.0;
}

bool
SMSMDynamicsEngine::SearchProfile(std::size_t i, const V3 & n, double & offset, double & confidence) const
{
  const Parameters & P = m_Parameters;
  const int          m = static_cast<int>(m_ProfileHalfLength);
  const int          J = static_cast<int>(std::min(P.profileSearchSteps, 128u));
  const int          width = 2 * m + 1;
  if (J < 2 || m < 1 || m > 32)
  {
    return false;
  }
  const float * profile =
    m_Profiles.data() + (i * m_ProfileLevels + P.profileLevel) * (static_cast<std::size_t>(width) + 1);
  const double learnedStrength = profile[width];
  // The learned profile's mean and spread, for the correlation.
  double mean = 0.0;
  for (int k = 0; k < width; ++k)
  {
    mean += profile[k];
  }
  mean /= width;
  double spread = 0.0;
  for (int k = 0; k < width; ++k)
  {
    spread += (profile[k] - mean) * (profile[k] - mean);
  }
  if (!(spread > 0.0) || !(learnedStrength > 0.0))
  {
    return false;
  }
  // Candidates are spaced by half the profile step, delta = h / 2. Candidate j (offset j delta) compares the
  // derivatives d_q = I(j delta + (q + 1/2) h) - I(j delta + (q - 1/2) h), q = -m .. m, with the profile. All
  // those intensities lie on the lattice p delta + h / 2, p = -J - 2m - 2 .. J + 2m: sample p is at index
  // p + J + 2m + 2.
  constexpr int maximumSamples = 2 * 128 + 4 * 32 + 3;
  const int     first = -J - 2 * m - 2;
  const int     samples = 2 * J + 4 * m + 3;
  const double  h = P.profileStep;
  const double  delta = 0.5 * h;
  const V3      q0 = m_Features->ToContinuousIndex(m_Positions[i]);
  const V3      dq = m_Features->OffsetToIndex(n);
  double        intensity[maximumSamples];
  bool          seen[maximumSamples];
  for (int k = 0; k < samples; ++k)
  {
    const double t = (first + k) * delta + 0.5 * h;
    seen[k] =
      m_Features->SampleIntensityAtIndex(V3{ q0[0] + t * dq[0], q0[1] + t * dq[1], q0[2] + t * dq[2] }, intensity[k]);
  }
  double score[2 * 128 + 1];
  double correlation[2 * 128 + 1];
  double strength[2 * 128 + 1];
  int    best = -1;
  for (int j = -J; j <= J; ++j)
  {
    const int c = j + J;
    score[c] = -2.0;
    double d[2 * 32 + 1];
    bool   inside = true;
    double windowMean = 0.0;
    double absolute = 0.0;
    for (int k = 0; k < width && inside; ++k)
    {
      const int q = k - m;
      const int upper = j + 2 * q - first;
      const int lower = upper - 2;
      inside = seen[upper] && seen[lower];
      d[k] = inside ? intensity[upper] - intensity[lower] : 0.0;
      windowMean += d[k];
      absolute += std::abs(d[k]);
    }
    if (!inside)
    {
      continue;
    }
    windowMean /= width;
    double cross = 0.0;
    double windowSpread = 0.0;
    for (int k = 0; k < width; ++k)
    {
      cross += (d[k] - windowMean) * (profile[k] - mean);
      windowSpread += (d[k] - windowMean) * (d[k] - windowMean);
    }
    const double r = windowSpread > 0.0 ? cross / std::sqrt(windowSpread * spread) : 0.0;
    correlation[c] = r;
    strength[c] = absolute;
    score[c] = r - 0.1 * std::abs(j) / J;
    if (r >= P.profileMinimumCorrelation && (best < 0 || score[c] > score[best]))
    {
      best = c;
    }
  }
  if (best <= 0 || best >= 2 * J)
  {
    return false; // no match, or the best one at the end of the range: the edge may lie beyond it
  }
  double target = best - J;
  if (score[best - 1] > -2.0 && score[best + 1] > -2.0)
  {
    const double denominator = score[best - 1] - 2.0 * score[best] + score[best + 1];
    if (denominator < 0.0)
    {
      target += std::clamp(0.5 * (score[best - 1] - score[best + 1]) / denominator, -0.5, 0.5);
    }
  }
  // Ambiguity: the best other candidate outside the best one's window (another edge that matches about as well)
  // takes the confidence down, to nothing when it scores as high.
  double rival = -2.0;
  for (int c = 0; c <= 2 * J; ++c)
  {
    if (std::abs(c - best) > 2 * m && score[c] > -2.0 && correlation[c] >= P.profileMinimumCorrelation)
    {
      rival = std::max(rival, score[c]);
    }
  }
  const double distinct = rival > -2.0 ? std::clamp((score[best] - rival) / 0.2, 0.0, 1.0) : 1.0;
  const double minimum = std::clamp(P.profileMinimumCorrelation, -1.0, 0.999);
  const double match = (correlation[best] - minimum) / (1.0 - minimum);
  // Edge strength relative to the learned one: a window with less than a quarter of it (a flat profile, where the
  // image shows no boundary) pulls nothing, and the pull ramps in up to half of it.
  const double relative = strength[best] / (std::max(P.profileGain, 1e-12) * learnedStrength);
  const double edge = std::clamp((relative - 0.25) / 0.25, 0.0, 1.0);
  offset = target * delta;
  confidence = std::clamp(match, 0.0, 1.0) * edge * distinct;
  return confidence > 0.0;
}

std::vector<double>
SMSMDynamicsEngine::GetContourConfidences() const
{
  std::vector<double> confidences(m_Results.size(), 0.0);
  for (std::size_t i = 0; i < m_Results.size(); ++i)
  {
    confidences[i] = m_Results[i].confidence;
  }
  return confidences;
}

SMSMDynamicsEngine::StepResult
SMSMDynamicsEngine::Step(MultiThreaderBase * threader)
{
  this->ComputeFrames(threader);
  const std::size_t n = m_Positions.size();
  Parallel(threader, m_Springs.size(), [this](std::size_t s) { this->ComputeSpring(s); });
  Parallel(threader, n, [this](std::size_t i) { this->ComputeMass(i); });
  StepResult result;
  for (std::size_t i = 0; i < n; ++i)
  {
    const MassResult & r = m_Results[i];
    if (!r.finite)
    {
      itkGenericExceptionMacro("The adaptation produced a non-finite force or position at mass "
                               << i
                               << "; the model stays at its last finite state. Check the model (Validate()) "
                                  "and the image for non-finite values.");
    }
    result.maximumDisplacement = std::max(result.maximumDisplacement, r.displacement);
    result.convergenceMeasure = std::max(result.convergenceMeasure, std::max(r.displacement, r.drift));
    result.clampedMasses += r.clamped;
    result.activeContourSensors += r.contourActive;
    result.activeIntensitySensors += r.intensityActive;
    result.springEnergy += r.energy[0];
    result.torsionEnergy += r.energy[1];
    result.intensityEnergy += r.energy[2];
    result.contourEnergy += r.energy[3];
    result.kineticEnergy += 0.5 * m_Mass[i] * Dot(m_NewVelocities[i], m_NewVelocities[i]);
  }
  std::swap(m_Positions, m_NewPositions);
  std::swap(m_Velocities, m_NewVelocities);
  this->BoundSize();
  return result;
}

void
SMSMDynamicsEngine::BoundSize()
{
  // Size-invariant mode: the model's size (mass-weighted RMS radius about its centroid) stays within
  // [1 / (1 + b), 1 + b] of the rest size; a step that leaves that range is scaled back about the centroid.
  if (!m_Parameters.sizeInvariant || !(m_RestRadius > 0.0) || !(m_TotalMass > 0.0))
  {
    return;
  }
  const std::size_t n = m_Positions.size();
  const auto        current = CentroidAndRadius(m_Positions, m_Mass, m_TotalMass);
  const V3 &        c = current.first;
  const double      size = current.second / m_RestRadius;
  const double      bound = 1.0 + std::max(0.0, m_Parameters.maximumScaleChange);
  const double      allowed = std::clamp(size, 1.0 / bound, bound);
  if (!(size > 0.0) || !std::isfinite(size) || allowed == size)
  {
    return;
  }
  const double scale = allowed / size;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!m_Fixed[i])
    {
      const V3 d = Sub(m_Positions[i], c);
      m_Positions[i] = { c[0] + scale * d[0], c[1] + scale * d[1], c[2] + scale * d[2] };
    }
  }
}

} // end namespace itk
