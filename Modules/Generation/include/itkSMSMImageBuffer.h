/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMImageBuffer_h
#define itkSMSMImageBuffer_h

#include "itkImage.h"
#include "itkImportImageContainer.h"

#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

namespace itk
{

/** Asks the operating system to back [data, data + bytes) with huge pages where it can (Linux transparent huge
 * pages in "madvise" mode); does nothing elsewhere or for small buffers. Call it before the buffer is first
 * written: a fresh large buffer then costs a few hundred page faults instead of one per 4 KiB page (on virtual
 * machines each such fault is expensive). Only a hint: the memory and its contents are unchanged.
 *
 * \ingroup StableMassSpringModels */
void
SMSMAdviseHugePages(void * data, std::size_t bytes);

/** Zero-filled memory of `bytes` bytes that is zero without being written: large blocks are fresh pages of the
 * operating system (memory-mapped, aligned to and advised for huge pages), which cost nothing until first
 * touched; small blocks come from calloc. Release with SMSMFreeZeroedBytes() and the same size. Throws
 * itk::MemoryAllocationError when the memory is not available.
 *
 * \ingroup StableMassSpringModels */
void *
SMSMAllocateZeroedBytes(std::size_t bytes);

/** Releases memory of SMSMAllocateZeroedBytes(bytes) (null is ignored).
 * \ingroup StableMassSpringModels */
void
SMSMFreeZeroedBytes(void * data, std::size_t bytes) noexcept;

/** \class SMSMZeroedImageContainer
 * \brief An image pixel container whose memory comes from SMSMAllocateZeroedBytes(): a new buffer is all zero,
 * and the parts of it that are never written are never touched (no page faults, no resident memory).
 *
 * For trivially constructible pixels (scalars). It releases its own memory with SMSMFreeZeroedBytes(); a
 * pointer handed in by SetImportPointer() is released as by ImportImageContainer.
 *
 * \ingroup StableMassSpringModels */
template <typename TElementIdentifier, typename TElement>
class ITK_TEMPLATE_EXPORT SMSMZeroedImageContainer : public ImportImageContainer<TElementIdentifier, TElement>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(SMSMZeroedImageContainer);
  static_assert(std::is_trivially_default_constructible<TElement>::value &&
                  std::is_trivially_destructible<TElement>::value,
                "SMSMZeroedImageContainer holds trivial pixels only");

  using Self = SMSMZeroedImageContainer;
  using Superclass = ImportImageContainer<TElementIdentifier, TElement>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  using ElementIdentifier = TElementIdentifier;

  itkNewMacro(Self);
  itkTypeMacro(SMSMZeroedImageContainer, ImportImageContainer);

protected:
  SMSMZeroedImageContainer() = default;
  ~SMSMZeroedImageContainer() override
  {
    // The base destructor would call its own DeallocateManagedMemory (virtual calls do not reach this class
    // there), so the memory is released here.
    this->DeallocateManagedMemory();
  }

  TElement *
  AllocateElements(ElementIdentifier size, bool) const override
  {
    // Zero either way, so "use the default constructor" (which zeroes scalars) needs nothing more.
    const std::size_t bytes = static_cast<std::size_t>(size) * sizeof(TElement);
    auto *            data = static_cast<TElement *>(SMSMAllocateZeroedBytes(bytes));
    m_Blocks.emplace_back(data, bytes);
    return data;
  }

  void
  DeallocateManagedMemory() override
  {
    TElement * data = this->GetImportPointer();
    for (auto block = m_Blocks.begin(); data != nullptr && block != m_Blocks.end(); ++block)
    {
      if (block->first == data)
      {
        if (this->GetContainerManageMemory())
        {
          SMSMFreeZeroedBytes(data, block->second);
        }
        m_Blocks.erase(block);
        this->SetImportPointer(nullptr);
        this->SetCapacity(0);
        this->SetSize(0);
        return;
      }
    }
    Superclass::DeallocateManagedMemory();
  }

  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "Blocks: " << m_Blocks.size() << std::endl;
  }

private:
  // The blocks this container allocated and has not released (one, and two while Reserve or Squeeze moves the
  // pixels to a new block); AllocateElements is const in ITK's interface, hence mutable.
  mutable std::vector<std::pair<TElement *, std::size_t>> m_Blocks;
};

/** Allocates the buffer of `image` for its buffered region, all zero, with an SMSMZeroedImageContainer: the
 * pixels a filter does not write stay zero without being touched (a label image that is mostly background costs
 * page faults and memory only where it is written).
 *
 * \ingroup StableMassSpringModels */
template <typename TImage>
void
SMSMAllocateZeroed(TImage * image)
{
  using ContainerType = SMSMZeroedImageContainer<SizeValueType, typename TImage::PixelType>;
  auto container = ContainerType::New();
  container->Reserve(image->GetBufferedRegion().GetNumberOfPixels(), false);
  image->SetPixelContainer(container);
}

/** Allocates the buffer of `image` for its buffered region, uninitialised (every pixel must then be written),
 * with SMSMAdviseHugePages(). The image owns the buffer (released with delete[], as ITK's own allocation).
 *
 * \ingroup StableMassSpringModels */
template <typename TImage>
void
SMSMAllocateUninitialised(TImage * image)
{
  using PixelType = typename TImage::PixelType;
  const SizeValueType n = image->GetBufferedRegion().GetNumberOfPixels();
  auto                container = TImage::PixelContainer::New();
  PixelType *         data = new PixelType[n];
  SMSMAdviseHugePages(data, n * sizeof(PixelType));
  container->SetImportPointer(data, n, true);
  image->SetPixelContainer(container);
}

/** Asks the processor to fetch the cache line of `address` (a hint; nothing happens on compilers without one).
 * \ingroup StableMassSpringModels */
inline void
SMSMPrefetch(const void * address)
{
#if defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(address);
#else
  (void)address;
#endif
}

/** True when line[begin, end) holds value. Branch-free, so the compiler vectorises it: most lines of a large
 * image miss a small region, and this test lets a scan skip them quickly.
 * \ingroup StableMassSpringModels */
template <typename T, typename TIndex>
inline bool
SMSMLineHolds(const T * line, TIndex begin, TIndex end, T value)
{
  // An integer accumulator: GCC does not vectorise an OR into a bool.
  unsigned char any = 0;
  for (TIndex i = begin; i < end; ++i)
  {
    any |= static_cast<unsigned char>(line[i] == value);
  }
  return any != 0;
}

/** The first position i in [begin, end) where (line[i] == value) is Equal, or end when there is none. Blocks of
 * 32 values are tested branch-free (vectorised) and only the block that holds the position is searched one by
 * one, so long runs cost little.
 * \ingroup StableMassSpringModels */
template <bool Equal, typename T, typename TIndex>
inline TIndex
SMSMFindInLine(const T * line, TIndex begin, TIndex end, T value)
{
  constexpr TIndex block = 32;
  TIndex           i = begin;
  for (; end - i >= block; i += block)
  {
    unsigned char any = 0;
    for (TIndex k = 0; k < block; ++k)
    {
      any |= static_cast<unsigned char>((line[i + k] == value) == Equal);
    }
    if (any != 0)
    {
      break;
    }
  }
  for (; i < end; ++i)
  {
    if ((line[i] == value) == Equal)
    {
      return i;
    }
  }
  return end;
}

/** The last position i in [begin, end) where (line[i] == value) is Equal, or end when there is none (see
 * SMSMFindInLine()).
 * \ingroup StableMassSpringModels */
template <bool Equal, typename T, typename TIndex>
inline TIndex
SMSMFindLastInLine(const T * line, TIndex begin, TIndex end, T value)
{
  constexpr TIndex block = 32;
  TIndex           i = end; // positions [begin, i) are left
  for (; i - begin >= block; i -= block)
  {
    unsigned char any = 0;
    for (TIndex k = 0; k < block; ++k)
    {
      any |= static_cast<unsigned char>((line[i - block + k] == value) == Equal);
    }
    if (any != 0)
    {
      break;
    }
  }
  for (; i > begin; --i)
  {
    if ((line[i - 1] == value) == Equal)
    {
      return i - 1;
    }
  }
  return end;
}

} // end namespace itk

#endif
