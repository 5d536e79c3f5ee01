/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMImageBuffer_h
#define itkSMSMImageBuffer_h

#include "itkImage.h"

#include <cstddef>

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

/** Allocates the buffer of `image` for its buffered region, uninitialised (every pixel must then be written),
 * with SMSMAdviseHugePages(). The image owns the buffer (released with delete[], as ITK's own allocation).
 *
 * \ingroup StableMassSpringModels */
/** True when line[begin, end) holds value. Branch-free, so the compiler vectorises it: most lines of a large
 * image miss a small region, and this test lets a scan skip them quickly.
 * \ingroup StableMassSpringModels */
template <typename T, typename TIndex>
inline bool
SMSMLineHolds(const T * line, TIndex begin, TIndex end, T value)
{
  bool any = false;
  for (TIndex i = begin; i < end; ++i)
  {
    any |= (line[i] == value);
  }
  return any;
}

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

} // end namespace itk

#endif
