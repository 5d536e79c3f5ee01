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

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdlib>
#include <type_traits>

namespace itk
{

/** \class SMSMZeroedImageContainer
 * \brief An image pixel container whose memory comes from calloc: a new buffer is all zero, and the operating
 * system backs the parts of a large one that are never written with no memory.
 *
 * For trivial pixels (scalars). The container frees what it allocated; do not hand it memory to own with
 * SetImportPointer(pointer, size, true) (memory it does not own is fine).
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
  // The base destructor calls its own DeallocateManagedMemory (virtual calls do not reach this class there).
  ~SMSMZeroedImageContainer() override { this->DeallocateManagedMemory(); }

  TElement *
  AllocateElements(ElementIdentifier size, bool) const override
  {
    void * data = std::calloc(std::max<std::size_t>(static_cast<std::size_t>(size), 1), sizeof(TElement));
    if (data == nullptr)
    {
      throw MemoryAllocationError(__FILE__,
                                  __LINE__,
                                  "SMSMZeroedImageContainer: cannot allocate the image memory; free memory or use a "
                                  "smaller image.",
                                  ITK_LOCATION);
    }
    return static_cast<TElement *>(data);
  }

  void
  DeallocateManagedMemory() override
  {
    if (this->GetContainerManageMemory())
    {
      std::free(this->GetImportPointer());
    }
    this->SetImportPointer(nullptr);
    this->SetCapacity(0);
    this->SetSize(0);
  }
};

/** Allocates the buffer of `image` for its buffered region, all zero, with an SMSMZeroedImageContainer: a label
 * image that is mostly background costs memory only where it is written.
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

/** The part of `search` inside `buffered`, as positions relative to the start of `buffered`: [lower[d], upper[d])
 * along axis d. An empty `search` means all of `buffered`; a `search` outside it gives empty ranges.
 * \ingroup StableMassSpringModels */
inline void
SMSMSearchBox(const ImageRegion<3> &       buffered,
              const ImageRegion<3> &       search,
              std::array<std::size_t, 3> & lower,
              std::array<std::size_t, 3> & upper)
{
  ImageRegion<3> box = search;
  if (search.GetNumberOfPixels() == 0)
  {
    box = buffered;
  }
  else if (!box.Crop(buffered))
  {
    box = ImageRegion<3>(buffered.GetIndex(), ImageRegion<3>::SizeType{ { 0, 0, 0 } });
  }
  for (unsigned int d = 0; d < 3; ++d)
  {
    lower[d] = static_cast<std::size_t>(box.GetIndex(d) - buffered.GetIndex(d));
    upper[d] = lower[d] + box.GetSize(d);
  }
}

/** True when line[begin, end) holds value.
 * \ingroup StableMassSpringModels */
template <typename T, typename TIndex>
inline bool
SMSMLineHolds(const T * line, TIndex begin, TIndex end, T value)
{
  return std::find(line + begin, line + end, value) != line + end;
}

/** The first position i in [begin, end) where (line[i] == value) is Equal, or end when there is none.
 * \ingroup StableMassSpringModels */
template <bool Equal, typename T, typename TIndex>
inline TIndex
SMSMFindInLine(const T * line, TIndex begin, TIndex end, T value)
{
  for (TIndex i = begin; i < end; ++i)
  {
    if ((line[i] == value) == Equal)
    {
      return i;
    }
  }
  return end;
}

/** The last position i in [begin, end) where (line[i] == value) is Equal, or end when there is none.
 * \ingroup StableMassSpringModels */
template <bool Equal, typename T, typename TIndex>
inline TIndex
SMSMFindLastInLine(const T * line, TIndex begin, TIndex end, T value)
{
  for (TIndex i = end; i > begin; --i)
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
