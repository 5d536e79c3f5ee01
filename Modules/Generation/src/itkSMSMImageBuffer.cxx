/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMImageBuffer.h"

#include <cstdint>

#if defined(__linux__)
#  include <sys/mman.h>
#endif

namespace itk
{

void
SMSMAdviseHugePages(void * data, std::size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t hugePage = std::uintptr_t{ 1 } << 21;
  if (data == nullptr || bytes < 4 * hugePage)
  {
    return;
  }
  // The whole huge pages inside the buffer.
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + hugePage - 1) & ~(hugePage - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(hugePage - 1);
  if (end > begin)
  {
    // A hint: failure (no transparent huge pages) changes nothing.
    (void)madvise(reinterpret_cast<void *>(begin), end - begin, MADV_HUGEPAGE);
  }
#else
  (void)data;
  (void)bytes;
#endif
}

} // end namespace itk
