/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMImageBuffer.h"

#include "itkMacro.h"

#include <cstdint>
#include <cstdlib>
#include <sstream>

#if defined(__linux__)
#  include <sys/mman.h>
#  include <unistd.h>
#endif

namespace itk
{

namespace
{
constexpr std::uintptr_t hugePage = std::uintptr_t{ 1 } << 21;
// Blocks from this size on are mapped pages of their own; smaller ones come from calloc.
constexpr std::size_t mappedFrom = std::size_t{ 1 } << 20;

[[noreturn]] void
ThrowAllocationError(std::size_t bytes)
{
  std::ostringstream message;
  message << "SMSMAllocateZeroedBytes: cannot allocate " << bytes << " bytes ("
          << static_cast<double>(bytes) / 1048576.0 << " MiB) of image memory; free memory or use a smaller image.";
  MemoryAllocationError error(__FILE__, __LINE__, message.str().c_str(), ITK_LOCATION);
  throw error;
}
} // namespace

void
SMSMAdviseHugePages(void * data, std::size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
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

void *
SMSMAllocateZeroedBytes(std::size_t bytes)
{
  const std::size_t size = bytes > 0 ? bytes : 1;
#if defined(__linux__)
  if (size >= mappedFrom)
  {
    // Map one huge page more than needed, then unmap the slack before the first huge page boundary and after
    // the block: the block starts on a huge page boundary and is exactly [block, block + size) rounded up to
    // whole pages, so SMSMFreeZeroedBytes() can unmap it with the size alone.
    const std::size_t pageSize = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
    const std::size_t length = (size + pageSize - 1) / pageSize * pageSize;
    void * mapped = mmap(nullptr, length + hugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (mapped == MAP_FAILED)
    {
      ThrowAllocationError(size);
    }
    const auto start = reinterpret_cast<std::uintptr_t>(mapped);
    const auto block = (start + hugePage - 1) & ~(hugePage - 1);
    if (block > start)
    {
      (void)munmap(mapped, block - start);
    }
    const std::uintptr_t tail = start + length + hugePage - (block + length);
    if (tail > 0)
    {
      (void)munmap(reinterpret_cast<void *>(block + length), tail);
    }
    SMSMAdviseHugePages(reinterpret_cast<void *>(block), length);
    return reinterpret_cast<void *>(block);
  }
#endif
  void * data = std::calloc(size, 1);
  if (data == nullptr)
  {
    ThrowAllocationError(size);
  }
  return data;
}

void
SMSMFreeZeroedBytes(void * data, std::size_t bytes) noexcept
{
  if (data == nullptr)
  {
    return;
  }
  const std::size_t size = bytes > 0 ? bytes : 1;
#if defined(__linux__)
  if (size >= mappedFrom)
  {
    (void)munmap(data, size);
    return;
  }
#endif
  std::free(data);
}

} // end namespace itk
