/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "detail/itkSMSMTriangleMesh.h"
#include "detail/itkSMSMVectorMath.h"

#include "itkMacro.h"
#include "detail/itkSMSMUnionFind.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace itk
{

namespace
{
using namespace SMSMVectorMath;
using Tri = std::array<std::uint32_t, 3>;


std::uint64_t
DirectedKey(std::uint32_t a, std::uint32_t b)
{
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

std::uint64_t
UndirectedKey(std::uint32_t a, std::uint32_t b)
{
  return a < b ? DirectedKey(a, b) : DirectedKey(b, a);
}
} // namespace

SMSMTriangleMeshCheck
SMSMCheckTriangleMeshTopology(const SMSMTriangleMesh & mesh)
{
  SMSMTriangleMeshCheck check;
  const std::size_t     np = mesh.points.size();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
  {
    for (std::uint32_t v : mesh.triangles[t])
    {
      if (v >= np)
      {
        itkGenericExceptionMacro("Triangle " << t << " references point " << v << ", but the mesh has " << np
                                             << " points.");
      }
    }
  }
  if (mesh.triangles.empty())
  {
    return check;
  }
  // Directed and undirected edges, sorted (deterministic, no hashing).
  std::vector<std::uint64_t> directed;
  directed.reserve(3 * mesh.triangles.size());
  std::vector<std::uint8_t> used(np, 0);
  SMSMUnionFind             sets(np);
  for (const Tri & t : mesh.triangles)
  {
    const Vec3   e1 = Sub(mesh.points[t[1]], mesh.points[t[0]]);
    const Vec3   e2 = Sub(mesh.points[t[2]], mesh.points[t[0]]);
    const Vec3   n = Cross(e1, e2);
    const double scale = std::max(Dot(e1, e1), Dot(e2, e2));
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || !(Norm(n) > 1e-12 * scale))
    {
      ++check.degenerateTriangles;
    }
    check.area += 0.5 * Norm(n);
    for (unsigned int k = 0; k < 3; ++k)
    {
      directed.push_back(DirectedKey(t[k], t[(k + 1) % 3]));
      used[t[k]] = 1;
      sets.Unite(t[k], t[(k + 1) % 3]);
    }
  }
  std::sort(directed.begin(), directed.end());
  bool oriented = true;
  for (std::size_t i = 1; i < directed.size(); ++i)
  {
    if (directed[i] == directed[i - 1])
    {
      oriented = false;
    }
  }
  std::vector<std::uint64_t> undirected(directed.size());
  std::transform(directed.begin(), directed.end(), undirected.begin(), [](std::uint64_t k) {
    return UndirectedKey(static_cast<std::uint32_t>(k >> 32), static_cast<std::uint32_t>(k & 0xffffffffU));
  });
  std::sort(undirected.begin(), undirected.end());
  double lengthSum = 0.0;
  check.minimumEdgeLength = std::numeric_limits<double>::max();
  std::vector<std::size_t> componentEdges(np, 0);
  for (std::size_t i = 0; i < undirected.size();)
  {
    std::size_t j = i;
    while (j < undirected.size() && undirected[j] == undirected[i])
    {
      ++j;
    }
    const std::size_t   count = j - i;
    const std::uint32_t a = static_cast<std::uint32_t>(undirected[i] >> 32);
    const std::uint32_t b = static_cast<std::uint32_t>(undirected[i] & 0xffffffffU);
    if (count == 1)
    {
      ++check.boundaryEdges;
    }
    else if (count > 2)
    {
      ++check.nonManifoldEdges;
    }
    const double length = Norm(Sub(mesh.points[a], mesh.points[b]));
    lengthSum += length;
    check.minimumEdgeLength = std::min(check.minimumEdgeLength, length);
    check.maximumEdgeLength = std::max(check.maximumEdgeLength, length);
    ++check.edges;
    ++componentEdges[sets.Find(a)];
    i = j;
  }
  check.meanEdgeLength = check.edges > 0 ? lengthSum / static_cast<double>(check.edges) : 0.0;

  // Vertex fans: the triangles around a vertex must form one fan (walk the opposite edges).
  {
    std::vector<std::size_t> offsets(np + 1, 0);
    for (const Tri & t : mesh.triangles)
    {
      for (std::uint32_t v : t)
      {
        ++offsets[v + 1];
      }
    }
    std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
    std::vector<std::pair<std::uint32_t, std::uint32_t>> links(offsets[np]);
    std::vector<std::size_t>                             fill(offsets.begin(), offsets.end() - 1);
    for (const Tri & t : mesh.triangles)
    {
      links[fill[t[0]]++] = { t[1], t[2] };
      links[fill[t[1]]++] = { t[2], t[0] };
      links[fill[t[2]]++] = { t[0], t[1] };
    }
    for (std::size_t v = 0; v < np; ++v)
    {
      const std::size_t begin = offsets[v];
      const std::size_t end = offsets[v + 1];
      if (begin == end)
      {
        ++check.isolatedPoints;
        continue;
      }
      auto first = links.begin() + static_cast<std::ptrdiff_t>(begin);
      auto last = links.begin() + static_cast<std::ptrdiff_t>(end);
      std::sort(first, last);
      // Start at a link vertex that is nobody's successor (open fan), else anywhere (closed fan).
      std::uint32_t start = first->first;
      for (auto it = first; it != last; ++it)
      {
        bool isSuccessor = false;
        for (auto jt = first; jt != last; ++jt)
        {
          isSuccessor = isSuccessor || jt->second == it->first;
        }
        if (!isSuccessor)
        {
          start = it->first;
          break;
        }
      }
      std::size_t       steps = 0;
      std::uint32_t     x = start;
      const std::size_t ring = end - begin;
      while (steps <= ring)
      {
        auto it = std::lower_bound(first, last, std::make_pair(x, std::uint32_t{ 0 }));
        if (it == last || it->first != x)
        {
          break;
        }
        x = it->second;
        ++steps;
        if (x == start)
        {
          break;
        }
      }
      if (steps != ring)
      {
        ++check.nonManifoldVertices;
      }
    }
  }

  // Components, ordered by their smallest point index (the union-find root).
  std::vector<std::int64_t> componentIndex(np, -1);
  std::vector<std::size_t>  componentVertices;
  for (std::size_t v = 0; v < np; ++v)
  {
    if (!used[v])
    {
      continue;
    }
    const std::uint32_t root = sets.Find(static_cast<std::uint32_t>(v));
    if (componentIndex[root] < 0)
    {
      componentIndex[root] = static_cast<std::int64_t>(check.components++);
      componentVertices.push_back(0);
      check.componentEulerCharacteristics.push_back(0);
      check.componentVolumes.push_back(0.0);
    }
    ++componentVertices[static_cast<std::size_t>(componentIndex[root])];
  }
  std::vector<std::size_t> componentFaces(check.components, 0);
  for (const Tri & t : mesh.triangles)
  {
    const auto c = static_cast<std::size_t>(componentIndex[sets.Find(t[0])]);
    ++componentFaces[c];
    check.componentVolumes[c] += Dot(mesh.points[t[0]], Cross(mesh.points[t[1]], mesh.points[t[2]])) / 6.0;
  }
  for (std::size_t v = 0; v < np; ++v)
  {
    if (used[v] && sets.Find(static_cast<std::uint32_t>(v)) == v)
    {
      const auto c = static_cast<std::size_t>(componentIndex[v]);
      check.componentEulerCharacteristics[c] = static_cast<long>(componentVertices[c]) -
                                               static_cast<long>(componentEdges[v]) +
                                               static_cast<long>(componentFaces[c]);
    }
  }
  check.volume = std::accumulate(check.componentVolumes.begin(), check.componentVolumes.end(), 0.0);
  check.closed = check.boundaryEdges == 0 && check.nonManifoldEdges == 0;
  check.manifold = check.nonManifoldEdges == 0 && check.nonManifoldVertices == 0;
  check.consistentlyOriented = oriented && check.manifold;
  return check;
}

} // end namespace itk
