/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/

// Quadric-error-metric edge collapse on a compact halfedge structure: triangle t owns the halfedges 4t, 4t+1, 4t+2
// (halfedge 4t+i starts at corner i), so next/prev are bit operations and only the opposite halfedge is stored.
// All arrays are allocated once; a collapse allocates nothing (the heap has its capacity reserved and grows only
// in rare cases).

#include "itkSMSMQuadricSimplification.h"
#include "detail/itkSMSMVectorMath.h"

#include "itkMacro.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace itk
{

namespace
{
using namespace SMSMVectorMath;
using HalfedgeIndex = std::uint32_t;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
/** A new triangle is degenerate when its doubled area is below kDegenerate times its squared longest edge. */
constexpr double kDegenerate = 1e-6;
/** An old triangle whose doubled area is below kOldDegenerate times its squared longest edge has no normal to
 * keep. */
constexpr double kOldDegenerate = 1e-12;
/** Two new neighbouring triangles fold onto each other when the angle between their normals exceeds 179 degrees
 * (the dihedral test of CGAL's edge_collapse): cos^2(1 degree). */
const double kFoldCosSquared = std::cos(3.14159265358979323846 / 180.0) * std::cos(3.14159265358979323846 / 180.0);
/** The optimal placement is used when det(A) > kSingular * trace(A)^3 (at most 1/27 for a positive semidefinite
 * A) and it lies within kMaximumPlacementDistance edge lengths of the edge's midpoint. */
constexpr double kSingular = 1e-10;
constexpr double kMaximumPlacementDistance = 2.0;


// Triangle t owns the halfedges 4t, 4t+1, 4t+2 (4t+3 is unused: next, prev and the triangle are bit operations).
inline HalfedgeIndex
Next(HalfedgeIndex h)
{
  return ((h & 3U) == 2U) ? h - 2 : h + 1;
}

inline HalfedgeIndex
Prev(HalfedgeIndex h)
{
  return ((h & 3U) == 0U) ? h + 2 : h - 1;
}

inline std::size_t
FaceOf(HalfedgeIndex h)
{
  return h >> 2;
}

/** A symmetric quadric Q(x) = x^T A x + 2 b^T x + c. */
struct Quadric
{
  double a00{ 0.0 }, a01{ 0.0 }, a02{ 0.0 }, a11{ 0.0 }, a12{ 0.0 }, a22{ 0.0 };
  double b0{ 0.0 }, b1{ 0.0 }, b2{ 0.0 };
  double c{ 0.0 };

  void
  AddPlane(const Vec3 & n, double d, double w)
  {
    a00 += w * n[0] * n[0];
    a01 += w * n[0] * n[1];
    a02 += w * n[0] * n[2];
    a11 += w * n[1] * n[1];
    a12 += w * n[1] * n[2];
    a22 += w * n[2] * n[2];
    b0 += w * n[0] * d;
    b1 += w * n[1] * d;
    b2 += w * n[2] * d;
    c += w * d * d;
  }
  void
  Add(const Quadric & q)
  {
    a00 += q.a00;
    a01 += q.a01;
    a02 += q.a02;
    a11 += q.a11;
    a12 += q.a12;
    a22 += q.a22;
    b0 += q.b0;
    b1 += q.b1;
    b2 += q.b2;
    c += q.c;
  }
  Vec3
  Apply(const Vec3 & x) const
  {
    return { a00 * x[0] + a01 * x[1] + a02 * x[2],
             a01 * x[0] + a11 * x[1] + a12 * x[2],
             a02 * x[0] + a12 * x[1] + a22 * x[2] };
  }
  double
  Evaluate(const Vec3 & x) const
  {
    const Vec3 ax = this->Apply(x);
    return Dot(x, ax) + 2.0 * (b0 * x[0] + b1 * x[1] + b2 * x[2]) + c;
  }
};

struct HeapEntry
{
  double        cost;
  HalfedgeIndex edge;
};

/** Heap order: the smallest cost first, ties by the smaller edge index. */
inline bool
Before(const HeapEntry & x, const HeapEntry & y)
{
  return x.cost < y.cost || (x.cost == y.cost && x.edge < y.edge);
}

class QuadricSimplifier
{
public:
  QuadricSimplifier(const SMSMTriangleMesh & mesh, const SMSMQuadricSimplificationParameters & parameters)
      : m_Input(mesh)
      , m_Parameters(parameters)
  {}

  /** Simplifies to each of `targets` (descending) in turn and returns the mesh at each. */
  std::vector<SMSMTriangleMesh>
  Run(const std::vector<std::size_t> &  targets,
      const std::function<void()> &     tick,
      SMSMQuadricSimplificationReport & report);

private:
  void
  Initialize();
  void
  Evaluate(HalfedgeIndex e);
  void
  HeapSet(HalfedgeIndex e);
  void
  HeapRemove(HalfedgeIndex e);
  void
  SiftUp(std::size_t i);
  void
  SiftDown(std::size_t i);
  bool
  TryCollapse(HalfedgeIndex h);
  bool
  GeometryValid(HalfedgeIndex h, HalfedgeIndex g, const Vec3 & x) const;
  void
  Collapse(HalfedgeIndex h);
  void
  UpdateAround(std::uint32_t a);
  SMSMTriangleMesh
  Output() const;

  std::uint32_t
  Target(HalfedgeIndex h) const
  {
    return m_Corner[Next(h)];
  }
  HalfedgeIndex
  Primary(HalfedgeIndex h) const
  {
    return std::min(h, m_Opposite[h]);
  }

  const SMSMTriangleMesh &                  m_Input;
  const SMSMQuadricSimplificationParameters m_Parameters;
  double                                    m_CosMaximumNormalChange{ 0.0 };
  Vec3                                      m_Centre{ { 0.0, 0.0, 0.0 } };

  // Per vertex.
  std::vector<Vec3>          m_Position; // relative to m_Centre
  std::vector<Quadric>       m_Quadric;
  std::vector<HalfedgeIndex> m_Out;
  std::vector<std::uint32_t> m_Valence;
  std::vector<std::uint8_t>  m_Locked;
  std::vector<std::uint8_t>  m_Moved;
  /** Set when an edge of the vertex was refused; cleared when its refused edges are queued again. */
  std::vector<std::uint8_t>  m_HasParkedEdge;
  std::vector<std::uint32_t> m_Mark;
  std::uint32_t              m_MarkValue{ 0 };

  // Per halfedge (edge data is kept at the edge's primary halfedge, the smaller of the two indices).
  std::vector<std::uint32_t> m_Corner; // start vertex
  std::vector<HalfedgeIndex> m_Opposite;
  std::vector<double>        m_Cost;
  std::vector<Vec3>          m_Placement;
  std::vector<std::uint32_t> m_HeapPosition; // kNone: not in the heap
  std::vector<std::uint8_t>  m_Parked;

  // Per triangle.
  std::vector<std::uint8_t> m_FaceAlive;

  /** Binary min-heap of the collapsible edges (one entry per edge, updated in place). */
  std::vector<HeapEntry> m_Heap;
  std::size_t            m_Faces{ 0 };
  std::size_t            m_Fallbacks{ 0 };
  std::size_t            m_LockedCount{ 0 };
};

void
QuadricSimplifier::Initialize()
{
  const std::size_t np = m_Input.points.size();
  const std::size_t nt = m_Input.triangles.size();
  if (nt >= static_cast<std::size_t>(kNone) / 4)
  {
    itkGenericExceptionMacro("Quadric simplification: the mesh has " << nt << " triangles, too many (at most "
                                                                     << kNone / 4 - 1 << ").");
  }
  if (np >= static_cast<std::size_t>(kNone))
  {
    itkGenericExceptionMacro("Quadric simplification: the mesh has " << np << " points, too many.");
  }
  // Check the input; centre of the bounding box of the used points (the quadrics are built around it).
  std::vector<std::uint8_t> used(np, 0);
  for (std::size_t t = 0; t < nt; ++t)
  {
    const auto & tri = m_Input.triangles[t];
    for (std::uint32_t v : tri)
    {
      if (v >= np)
      {
        itkGenericExceptionMacro("Quadric simplification: triangle " << t << " references point " << v
                                                                     << ", but the mesh has " << np << " points.");
      }
      used[v] = 1;
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2])
    {
      itkGenericExceptionMacro("Quadric simplification: triangle " << t << " repeats a point (" << tri[0] << ", "
                                                                   << tri[1] << ", " << tri[2]
                                                                   << "); remove degenerate triangles first.");
    }
  }
  Vec3 lo{
    { std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max() }
  };
  Vec3 hi{
    { -std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(), -std::numeric_limits<double>::max() }
  };
  for (std::size_t v = 0; v < np; ++v)
  {
    if (!used[v])
    {
      continue;
    }
    const Vec3 & p = m_Input.points[v];
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (!std::isfinite(p[d]))
      {
        itkGenericExceptionMacro("Quadric simplification: point " << v << " has a non-finite coordinate.");
      }
      lo[d] = std::min(lo[d], p[d]);
      hi[d] = std::max(hi[d], p[d]);
    }
  }
  if (nt > 0)
  {
    m_Centre = { 0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2]) };
  }
  m_Position.resize(np);
  for (std::size_t v = 0; v < np; ++v)
  {
    m_Position[v] = Sub(m_Input.points[v], m_Centre);
  }

  // Halfedges and their opposites: for a -> b, the unique b -> a among b's outgoing halfedges, provided a -> b is
  // itself unique; otherwise (boundary, non-manifold or inconsistently oriented edge) none.
  const std::size_t nh = 4 * nt;
  m_Corner.assign(nh, kNone);
  for (std::size_t t = 0; t < nt; ++t)
  {
    for (unsigned int k = 0; k < 3; ++k)
    {
      m_Corner[4 * t + k] = m_Input.triangles[t][k];
    }
  }
  std::vector<std::uint32_t> offsets(np + 1, 0);
  for (std::uint32_t v : m_Corner)
  {
    if (v != kNone)
    {
      ++offsets[v + 1];
    }
  }
  for (std::size_t v = 0; v < np; ++v)
  {
    offsets[v + 1] += offsets[v];
  }
  std::vector<HalfedgeIndex> outgoing(3 * nt);
  {
    std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (std::size_t h = 0; h < nh; ++h)
    {
      if (m_Corner[h] != kNone)
      {
        outgoing[fill[m_Corner[h]]++] = static_cast<HalfedgeIndex>(h);
      }
    }
  }
  m_Opposite.assign(nh, kNone);
  for (std::size_t hh = 0; hh < nh; ++hh)
  {
    const auto h = static_cast<HalfedgeIndex>(hh);
    if ((h & 3U) == 3U)
    {
      continue;
    }
    const std::uint32_t a = m_Corner[h];
    const std::uint32_t b = this->Target(h);
    unsigned int        same = 0;
    for (std::uint32_t i = offsets[a]; i < offsets[a + 1]; ++i)
    {
      same += this->Target(outgoing[i]) == b ? 1U : 0U;
    }
    unsigned int  reverse = 0;
    HalfedgeIndex found = kNone;
    for (std::uint32_t i = offsets[b]; i < offsets[b + 1]; ++i)
    {
      if (this->Target(outgoing[i]) == a)
      {
        ++reverse;
        found = outgoing[i];
      }
    }
    if (same == 1 && reverse == 1)
    {
      m_Opposite[h] = found;
    }
  }

  // Vertices: an interior manifold vertex has one closed fan of all its triangles; all others are locked.
  m_Out.assign(np, kNone);
  m_Valence.assign(np, 0);
  m_Locked.assign(np, 0);
  m_Moved.assign(np, 0);
  m_HasParkedEdge.assign(np, 0);
  m_Mark.assign(np, 0);
  for (std::size_t v = 0; v < np; ++v)
  {
    const std::uint32_t corners = offsets[v + 1] - offsets[v];
    if (corners == 0)
    {
      continue;
    }
    m_Out[v] = outgoing[offsets[v]];
    m_Valence[v] = corners;
    std::uint32_t steps = 0;
    HalfedgeIndex e = m_Out[v];
    bool          closed = false;
    while (steps <= corners)
    {
      ++steps;
      const HalfedgeIndex o = m_Opposite[Prev(e)];
      if (o == kNone)
      {
        break;
      }
      e = o;
      if (e == m_Out[v])
      {
        closed = true;
        break;
      }
    }
    const bool kept = v < m_Parameters.keptVertices.size() && m_Parameters.keptVertices[v] != 0;
    if (!closed || steps != corners || kept)
    {
      m_Locked[v] = 1;
      ++m_LockedCount;
    }
  }

  // Plane quadrics of the faces.
  m_Quadric.assign(np, Quadric());
  for (std::size_t t = 0; t < nt; ++t)
  {
    const auto & tri = m_Input.triangles[t];
    const Vec3 & p0 = m_Position[tri[0]];
    const Vec3   n = Cross(Sub(m_Position[tri[1]], p0), Sub(m_Position[tri[2]], p0));
    const double length = std::sqrt(Dot(n, n));
    if (!(length > 0.0))
    {
      continue;
    }
    const Vec3   unit{ { n[0] / length, n[1] / length, n[2] / length } };
    const double d = -Dot(unit, p0);
    const double w = m_Parameters.areaWeightedQuadrics ? 0.5 * length : 1.0;
    for (std::uint32_t v : tri)
    {
      m_Quadric[v].AddPlane(unit, d, w);
    }
  }

  m_FaceAlive.assign(nt, 1);
  m_Faces = nt;
  m_Cost.assign(nh, 0.0);
  m_Placement.assign(nh, Vec3{ { 0.0, 0.0, 0.0 } });
  m_HeapPosition.assign(nh, kNone);
  m_Parked.assign(nh, 0);
  m_Heap.clear();
  m_Heap.reserve(3 * nt / 2 + 1);
  for (std::size_t hh = 0; hh < nh; ++hh)
  {
    const auto h = static_cast<HalfedgeIndex>(hh);
    if ((h & 3U) == 3U || m_Opposite[h] == kNone || m_Opposite[h] < h || m_Locked[m_Corner[h]] ||
        m_Locked[this->Target(h)])
    {
      continue;
    }
    this->Evaluate(h);
    m_HeapPosition[h] = static_cast<std::uint32_t>(m_Heap.size());
    m_Heap.push_back({ m_Cost[h], h });
  }
  for (std::size_t i = m_Heap.size() / 2; i-- > 0;)
  {
    this->SiftDown(i);
  }
}

void
QuadricSimplifier::Evaluate(HalfedgeIndex e)
{
  const Vec3 & p0 = m_Position[m_Corner[e]];
  const Vec3 & p1 = m_Position[this->Target(e)];
  Quadric      q = m_Quadric[m_Corner[e]];
  q.Add(m_Quadric[this->Target(e)]);
  const Vec3   d = Sub(p1, p0);
  const double length2 = Dot(d, d);
  const Vec3   mid{ { 0.5 * (p0[0] + p1[0]), 0.5 * (p0[1] + p1[1]), 0.5 * (p0[2] + p1[2]) } };

  // Optimal placement: A x = -b by the adjugate (A is symmetric positive semidefinite).
  const double c00 = q.a11 * q.a22 - q.a12 * q.a12;
  const double c01 = q.a02 * q.a12 - q.a01 * q.a22;
  const double c02 = q.a01 * q.a12 - q.a02 * q.a11;
  const double c11 = q.a00 * q.a22 - q.a02 * q.a02;
  const double c12 = q.a01 * q.a02 - q.a00 * q.a12;
  const double c22 = q.a00 * q.a11 - q.a01 * q.a01;
  const double det = q.a00 * c00 + q.a01 * c01 + q.a02 * c02;
  const double trace = q.a00 + q.a11 + q.a22;
  Vec3         x{};
  bool         placed = false;
  if (det > kSingular * trace * trace * trace)
  {
    x = { -(c00 * q.b0 + c01 * q.b1 + c02 * q.b2) / det,
          -(c01 * q.b0 + c11 * q.b1 + c12 * q.b2) / det,
          -(c02 * q.b0 + c12 * q.b1 + c22 * q.b2) / det };
    const Vec3 offset = Sub(x, mid);
    placed = std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]) &&
             Dot(offset, offset) <= kMaximumPlacementDistance * kMaximumPlacementDistance * length2;
  }
  if (!placed)
  {
    // Minimum of Q(p0 + t d) on t in [0, 1]: Q(p0) + 2 t d^T (A p0 + b) + t^2 d^T A d.
    ++m_Fallbacks;
    const Vec3   ad = q.Apply(d);
    const double aa = Dot(d, ad);
    const Vec3   ap0 = q.Apply(p0);
    const double bb = d[0] * (ap0[0] + q.b0) + d[1] * (ap0[1] + q.b1) + d[2] * (ap0[2] + q.b2);
    double       t = 0.5;
    // Q is constant along the edge when d^T A d vanishes (then so does the linear term, Q being bounded below).
    if (aa > 1e-12 * trace * length2)
    {
      t = std::min(1.0, std::max(0.0, -bb / aa));
    }
    if (t == 0.5)
    {
      x = mid;
    }
    else
    {
      x = { p0[0] + t * d[0], p0[1] + t * d[1], p0[2] + t * d[2] };
    }
  }
  double cost = q.Evaluate(x);
  if (!(cost >= 0.0))
  {
    cost = 0.0; // rounding below the minimum (or NaN from an overflow, treated as free)
  }
  if (!std::isfinite(cost))
  {
    cost = std::numeric_limits<double>::max();
  }
  m_Cost[e] = cost;
  m_Placement[e] = x;
}

void
QuadricSimplifier::SiftUp(std::size_t i)
{
  const HeapEntry x = m_Heap[i];
  while (i > 0)
  {
    const std::size_t parent = (i - 1) / 2;
    if (!Before(x, m_Heap[parent]))
    {
      break;
    }
    m_Heap[i] = m_Heap[parent];
    m_HeapPosition[m_Heap[i].edge] = static_cast<std::uint32_t>(i);
    i = parent;
  }
  m_Heap[i] = x;
  m_HeapPosition[x.edge] = static_cast<std::uint32_t>(i);
}

void
QuadricSimplifier::SiftDown(std::size_t i)
{
  const HeapEntry   x = m_Heap[i];
  const std::size_t n = m_Heap.size();
  while (true)
  {
    std::size_t child = 2 * i + 1;
    if (child >= n)
    {
      break;
    }
    if (child + 1 < n && Before(m_Heap[child + 1], m_Heap[child]))
    {
      ++child;
    }
    if (!Before(m_Heap[child], x))
    {
      break;
    }
    m_Heap[i] = m_Heap[child];
    m_HeapPosition[m_Heap[i].edge] = static_cast<std::uint32_t>(i);
    i = child;
  }
  m_Heap[i] = x;
  m_HeapPosition[x.edge] = static_cast<std::uint32_t>(i);
}

void
QuadricSimplifier::HeapSet(HalfedgeIndex e)
{
  m_Parked[e] = 0;
  const std::uint32_t i = m_HeapPosition[e];
  if (i == kNone)
  {
    m_Heap.push_back({ m_Cost[e], e });
    this->SiftUp(m_Heap.size() - 1);
    return;
  }
  const double old = m_Heap[i].cost;
  m_Heap[i].cost = m_Cost[e];
  if (m_Cost[e] < old)
  {
    this->SiftUp(i);
  }
  else
  {
    this->SiftDown(i);
  }
}

void
QuadricSimplifier::HeapRemove(HalfedgeIndex e)
{
  const std::uint32_t i = m_HeapPosition[e];
  if (i == kNone)
  {
    return;
  }
  m_HeapPosition[e] = kNone;
  const HeapEntry last = m_Heap.back();
  m_Heap.pop_back();
  if (i < m_Heap.size())
  {
    m_Heap[i] = last;
    if (Before(last, HeapEntry{ m_Cost[e], e }))
    {
      this->SiftUp(i);
    }
    else
    {
      this->SiftDown(i);
    }
  }
}

bool
QuadricSimplifier::GeometryValid(HalfedgeIndex h, HalfedgeIndex g, const Vec3 & x) const
{
  const HalfedgeIndex stopA = Next(g); // a -> d, in the triangle b a d
  const HalfedgeIndex stopB = Next(h); // b -> c, in the triangle a b c
  const double        cosMax = m_CosMaximumNormalChange;
  const double        minimumQuality = m_Parameters.minimumTriangleQuality;
  Vec3                first{};
  Vec3                previous{};
  bool                hasPrevious = false;
  double              worstNew = 1.0;
  double              worstOld = 1.0;
  // Quality 4 sqrt(3) area / (sum of squared edge lengths) from a doubled-area vector and the squared lengths.
  auto quality = [](double n2, double sumOfSquares) {
    return sumOfSquares > 0.0 ? 2.0 * std::sqrt(3.0 * n2) / sumOfSquares : 0.0;
  };
  auto notFolded = [](const Vec3 & n1, const Vec3 & n2) {
    const double d = Dot(n1, n2);
    return d > 0.0 || d * d <= kFoldCosSquared * Dot(n1, n1) * Dot(n2, n2);
  };
  // e: a halfedge leaving the collapsing vertex in a surviving triangle (v, u, w).
  auto visit = [&](HalfedgeIndex e) {
    const Vec3 & pv = m_Position[m_Corner[e]];
    const Vec3 & pu = m_Position[m_Corner[Next(e)]];
    const Vec3 & pw = m_Position[m_Corner[Prev(e)]];
    const Vec3   xu = Sub(pu, x);
    const Vec3   xw = Sub(pw, x);
    const Vec3   uw = Sub(pw, pu);
    const Vec3   nn = Cross(xu, xw);
    const double nn2 = Dot(nn, nn);
    const double longest = std::max({ Dot(xu, xu), Dot(xw, xw), Dot(uw, uw) });
    if (!(nn2 > kDegenerate * kDegenerate * longest * longest))
    {
      return false;
    }
    const Vec3   vu = Sub(pu, pv);
    const Vec3   vw = Sub(pw, pv);
    const Vec3   no = Cross(vu, vw);
    const double no2 = Dot(no, no);
    const double longestOld = std::max({ Dot(vu, vu), Dot(vw, vw), Dot(uw, uw) });
    if (minimumQuality > 0.0)
    {
      worstNew = std::min(worstNew, quality(nn2, Dot(xu, xu) + Dot(xw, xw) + Dot(uw, uw)));
      worstOld = std::min(worstOld, quality(no2, Dot(vu, vu) + Dot(vw, vw) + Dot(uw, uw)));
    }
    if (no2 > kOldDegenerate * kOldDegenerate * longestOld * longestOld)
    {
      const double dot = Dot(no, nn);
      if (cosMax == 0.0 ? !(dot > 0.0) : !(dot > cosMax * std::sqrt(no2 * nn2)))
      {
        return false;
      }
    }
    // The triangle across the link edge u -> w keeps its shape; the new one must not fold onto it.
    const HalfedgeIndex o = m_Opposite[Next(e)];
    if (o != kNone)
    {
      const HalfedgeIndex base = o & ~HalfedgeIndex{ 3 };
      const Vec3 &        q0 = m_Position[m_Corner[base]];
      const Vec3          nf = Cross(Sub(m_Position[m_Corner[base + 1]], q0), Sub(m_Position[m_Corner[base + 2]], q0));
      if (!notFolded(nn, nf))
      {
        return false;
      }
    }
    if (hasPrevious)
    {
      if (!notFolded(previous, nn))
      {
        return false;
      }
    }
    else
    {
      first = nn;
      hasPrevious = true;
    }
    previous = nn;
    return true;
  };
  // The new fan in order: a's triangles from the one after a b c to the one before b a d, then b's triangles
  // from the one after b a d to the one before a b c.
  for (HalfedgeIndex e = m_Opposite[Prev(h)]; e != stopA; e = m_Opposite[Prev(e)])
  {
    if (!visit(e))
    {
      return false;
    }
  }
  for (HalfedgeIndex e = m_Opposite[Prev(g)]; e != stopB; e = m_Opposite[Prev(e)])
  {
    if (!visit(e))
    {
      return false;
    }
  }
  if (hasPrevious && !notFolded(previous, first))
  {
    return false;
  }
  if (minimumQuality > 0.0 && worstNew < minimumQuality)
  {
    // Refused unless the star already had a triangle as poor (the two triangles that vanish included).
    for (HalfedgeIndex k : { h, g })
    {
      const Vec3 & p0 = m_Position[m_Corner[k]];
      const Vec3   e1 = Sub(m_Position[m_Corner[Next(k)]], p0);
      const Vec3   e2 = Sub(m_Position[m_Corner[Prev(k)]], p0);
      const Vec3   n = Cross(e1, e2);
      const Vec3   e3 = Sub(e2, e1);
      worstOld = std::min(worstOld, quality(Dot(n, n), Dot(e1, e1) + Dot(e2, e2) + Dot(e3, e3)));
    }
    return worstNew >= worstOld;
  }
  return true;
}

bool
QuadricSimplifier::TryCollapse(HalfedgeIndex h)
{
  const HalfedgeIndex g = m_Opposite[h];
  const std::uint32_t a = m_Corner[h];
  const std::uint32_t b = m_Corner[g];
  if (m_Locked[a] || m_Locked[b])
  {
    return false;
  }
  // The error bound: the root mean square distance of the placement to the planes merged into it (unit-weight
  // quadrics sum one per plane on their trace).
  if (m_Parameters.maximumError > 0.0)
  {
    const Quadric & qa = m_Quadric[a];
    const Quadric & qb = m_Quadric[b];
    const double    planes = qa.a00 + qa.a11 + qa.a22 + qb.a00 + qb.a11 + qb.a22;
    if (!(planes > 0.0) || m_Cost[h] > m_Parameters.maximumError * m_Parameters.maximumError * planes)
    {
      return false;
    }
  }
  const std::uint32_t c = m_Corner[Prev(h)];
  const std::uint32_t d = m_Corner[Prev(g)];
  // No vertex may end with fewer than three neighbours (this also refuses the edges of a tetrahedron).
  if (c == d || m_Valence[c] <= 3 || m_Valence[d] <= 3 || m_Valence[a] + m_Valence[b] < 7)
  {
    return false;
  }
  // Link condition: the common neighbours of a and b are c and d only.
  if (++m_MarkValue == 0)
  {
    std::fill(m_Mark.begin(), m_Mark.end(), 0U);
    m_MarkValue = 1;
  }
  const HalfedgeIndex startA = m_Out[a];
  HalfedgeIndex       e = startA;
  do
  {
    m_Mark[this->Target(e)] = m_MarkValue;
    e = m_Opposite[Prev(e)];
  } while (e != startA);
  e = g;
  do
  {
    const std::uint32_t w = this->Target(e);
    if (w != a && w != c && w != d && m_Mark[w] == m_MarkValue)
    {
      return false;
    }
    e = m_Opposite[Prev(e)];
  } while (e != g);
  return this->GeometryValid(h, g, m_Placement[h]);
}

void
QuadricSimplifier::Collapse(HalfedgeIndex h)
{
  const HalfedgeIndex g = m_Opposite[h];
  const std::uint32_t a = m_Corner[h];
  const std::uint32_t b = m_Corner[g];
  const HalfedgeIndex hn = Next(h);
  const HalfedgeIndex hp = Prev(h);
  const HalfedgeIndex gn = Next(g);
  const HalfedgeIndex gp = Prev(g);
  const std::uint32_t c = m_Corner[hp];
  const std::uint32_t d = m_Corner[gp];
  const HalfedgeIndex on = m_Opposite[hn];  // c -> b
  const HalfedgeIndex op = m_Opposite[hp];  // a -> c
  const HalfedgeIndex gon = m_Opposite[gn]; // d -> a
  const HalfedgeIndex gop = m_Opposite[gp]; // b -> d

  // The edges b-c and c-a become one, and so do a-d and d-b: their entries leave the heap (the merged edges are
  // inserted again below).
  this->HeapRemove(std::min(hn, on));
  this->HeapRemove(std::min(hp, op));
  this->HeapRemove(std::min(gn, gon));
  this->HeapRemove(std::min(gp, gop));
  // b's corners become a's (the rotation uses only the opposites, which are still intact).
  HalfedgeIndex e = g;
  do
  {
    m_Corner[e] = a;
    e = m_Opposite[Prev(e)];
  } while (e != g);
  m_Opposite[on] = op;
  m_Opposite[op] = on;
  m_Opposite[gon] = gop;
  m_Opposite[gop] = gon;
  m_FaceAlive[FaceOf(h)] = 0;
  m_FaceAlive[FaceOf(g)] = 0;
  m_Faces -= 2;

  m_Position[a] = m_Placement[h];
  m_Moved[a] = 1;
  m_Quadric[a].Add(m_Quadric[b]);
  m_Valence[a] = m_Valence[a] + m_Valence[b] - 4;
  --m_Valence[c];
  --m_Valence[d];
  m_Valence[b] = 0;
  m_Out[a] = op;
  m_Out[b] = kNone;
  m_Out[c] = on;
  m_Out[d] = gon;
  this->UpdateAround(a);
}

void
QuadricSimplifier::UpdateAround(std::uint32_t a)
{
  // The edges of a changed cost; the refused edges around its neighbours may have become valid.
  m_HasParkedEdge[a] = 0;
  const HalfedgeIndex start = m_Out[a];
  HalfedgeIndex       e = start;
  do
  {
    const HalfedgeIndex p = this->Primary(e);
    if (!m_Locked[this->Target(e)])
    {
      this->Evaluate(p);
      this->HeapSet(p);
    }
    e = m_Opposite[Prev(e)];
  } while (e != start);
  e = start;
  do
  {
    const std::uint32_t u = this->Target(e);
    if (m_HasParkedEdge[u] && !m_Locked[u])
    {
      m_HasParkedEdge[u] = 0;
      const HalfedgeIndex startU = m_Out[u];
      HalfedgeIndex       f = startU;
      do
      {
        const HalfedgeIndex p = this->Primary(f);
        if (m_Parked[p] && !m_Locked[this->Target(f)])
        {
          this->HeapSet(p);
        }
        f = m_Opposite[Prev(f)];
      } while (f != startU);
    }
    e = m_Opposite[Prev(e)];
  } while (e != start);
}

SMSMTriangleMesh
QuadricSimplifier::Output() const
{
  SMSMTriangleMesh           out;
  const std::size_t          np = m_Input.points.size();
  std::vector<std::uint32_t> index(np, kNone);
  for (std::size_t t = 0; t < m_FaceAlive.size(); ++t)
  {
    if (m_FaceAlive[t])
    {
      for (unsigned int k = 0; k < 3; ++k)
      {
        index[m_Corner[4 * t + k]] = 0;
      }
    }
  }
  std::uint32_t count = 0;
  for (std::size_t v = 0; v < np; ++v)
  {
    if (index[v] == 0)
    {
      index[v] = count++;
    }
  }
  out.points.reserve(count);
  for (std::size_t v = 0; v < np; ++v)
  {
    if (index[v] != kNone)
    {
      const Vec3 & p = m_Position[v];
      out.points.push_back(m_Moved[v] ? Vec3{ { p[0] + m_Centre[0], p[1] + m_Centre[1], p[2] + m_Centre[2] } }
                                      : m_Input.points[v]);
    }
  }
  out.triangles.reserve(m_Faces);
  for (std::size_t t = 0; t < m_FaceAlive.size(); ++t)
  {
    if (m_FaceAlive[t])
    {
      out.triangles.push_back({ index[m_Corner[4 * t]], index[m_Corner[4 * t + 1]], index[m_Corner[4 * t + 2]] });
    }
  }
  return out;
}

std::vector<SMSMTriangleMesh>
QuadricSimplifier::Run(const std::vector<std::size_t> &  targets,
                       const std::function<void()> &     tick,
                       SMSMQuadricSimplificationReport & report)
{
  const double angle = m_Parameters.maximumNormalChange;
  if (!(angle > 0.0) || !(angle < 180.0))
  {
    itkGenericExceptionMacro("Quadric simplification: the maximum normal change is "
                             << angle << " degrees; it must be in (0, 180) (90: no normal may flip).");
  }
  m_CosMaximumNormalChange = angle == 90.0 ? 0.0 : std::cos(angle * 3.14159265358979323846 / 180.0);
  report = SMSMQuadricSimplificationReport();
  report.inputFaces = m_Input.triangles.size();
  this->Initialize();
  report.lockedVertices = m_LockedCount;
  std::vector<SMSMTriangleMesh> meshes;
  meshes.reserve(targets.size());
  for (const std::size_t target : targets)
  {
    while (m_Faces > target && !m_Heap.empty())
    {
      const HalfedgeIndex h = m_Heap.front().edge;
      this->HeapRemove(h);
      if (!this->TryCollapse(h))
      {
        ++report.rejectedCollapses;
        m_Parked[h] = 1;
        m_HasParkedEdge[m_Corner[h]] = 1;
        m_HasParkedEdge[this->Target(h)] = 1;
        continue;
      }
      this->Collapse(h);
      ++report.collapses;
      if (tick && (report.collapses & 1023U) == 0)
      {
        tick();
      }
    }
    report.outputFaces = m_Faces;
    report.targetReached = m_Faces <= target;
    meshes.push_back(this->Output());
  }
  report.fallbackPlacements = m_Fallbacks;
  return meshes;
}

} // namespace

SMSMTriangleMesh
SMSMSimplifyQuadric(const SMSMTriangleMesh &                    mesh,
                    const SMSMQuadricSimplificationParameters & parameters,
                    const std::function<void()> &               tick,
                    SMSMQuadricSimplificationReport *           report)
{
  SMSMQuadricSimplificationReport local;
  QuadricSimplifier               simplifier(mesh, parameters);
  return std::move(simplifier.Run({ parameters.targetFaces }, tick, report != nullptr ? *report : local).front());
}

std::vector<SMSMTriangleMesh>
SMSMSimplifyQuadricToTargets(const SMSMTriangleMesh &                    mesh,
                             const SMSMQuadricSimplificationParameters & parameters,
                             const std::vector<std::size_t> &            targets,
                             const std::function<void()> &               tick)
{
  if (!std::is_sorted(targets.rbegin(), targets.rend()))
  {
    itkGenericExceptionMacro("Quadric simplification: the targets must be given largest first.");
  }
  SMSMQuadricSimplificationReport report;
  QuadricSimplifier               simplifier(mesh, parameters);
  return simplifier.Run(targets, tick, report);
}

SMSMTriangleMesh
SMSMSimplifyQuadric(const SMSMTriangleMesh &          mesh,
                    std::size_t                       targetFaces,
                    const std::function<void()> &     tick,
                    SMSMQuadricSimplificationReport * report)
{
  SMSMQuadricSimplificationParameters parameters;
  parameters.targetFaces = targetFaces;
  return SMSMSimplifyQuadric(mesh, parameters, tick, report);
}

} // end namespace itk
