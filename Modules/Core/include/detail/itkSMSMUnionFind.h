/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMUnionFind_h
#define itkSMSMUnionFind_h

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <vector>

namespace itk
{

/** \brief Disjoint sets of the indices 0 to n - 1 (union-find with path halving).
 *
 * The smaller index of two joined sets becomes the root, so every set's root is its smallest index, whatever
 * the order of the unions.
 *
 * \ingroup StableMassSpringModels */
class SMSMUnionFind
{
public:
  explicit SMSMUnionFind(std::size_t n)
      : m_Parent(n)
  {
    std::iota(m_Parent.begin(), m_Parent.end(), std::size_t{ 0 });
  }

  /** The root (smallest index) of the set of i. */
  std::size_t
  Find(std::size_t i)
  {
    while (m_Parent[i] != i)
    {
      m_Parent[i] = m_Parent[m_Parent[i]];
      i = m_Parent[i];
    }
    return i;
  }

  /** Joins the sets of a and b; returns true when they were different sets. */
  bool
  Unite(std::size_t a, std::size_t b)
  {
    a = Find(a);
    b = Find(b);
    if (a == b)
    {
      return false;
    }
    m_Parent[std::max(a, b)] = std::min(a, b);
    return true;
  }

private:
  std::vector<std::size_t> m_Parent;
};

} // end namespace itk

#endif
