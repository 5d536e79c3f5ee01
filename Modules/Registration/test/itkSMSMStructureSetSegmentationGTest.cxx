/*=========================================================================
 *
 *  StableMassSpringModels: tests of the joint segmentation of several structures
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "detail/itkSMSMStructureClaims.h"
#include "itkSMSMStructureSet.h"
#include "itkSMSMStructureSetPhantom.h"
#include "itkSMSMStructureSetSegmentation.h"

#include "itkImageRegionConstIterator.h"
#include "itkImageRegionIterator.h"

#include "gtest/gtest.h"

#include <map>

namespace
{
using ModelType = itk::StableMassSpringModel;
using MaskType = itk::Image<unsigned char, 3>;

const ModelType &
TheSet()
{
  static const ModelType::Pointer set = []() {
    const double noShift[3] = { 0.0, 0.0, 0.0 };
    const auto   sample = itk::SMSMTest::MakeStructureSetPhantom(noShift, 1.0, 4.0);
    auto         generator = itk::SMSMStructureGeneratorType::New();
    generator->SetSegmentation(sample.labels);
    generator->SetIntensityImage(sample.image);
    return itk::SMSMGenerateStructureSet(generator, { 11, 12, 13 });
  }();
  return *set;
}

/** Dice of label `label` of a label map against the truth. */
template <typename TLabels>
double
Dice(const TLabels * labels, const itk::Image<float, 3> * truth, int label)
{
  double                                              both = 0.0, a = 0.0, b = 0.0;
  itk::ImageRegionConstIterator<TLabels>              it(labels, labels->GetLargestPossibleRegion());
  itk::ImageRegionConstIterator<itk::Image<float, 3>> t(truth, truth->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it, ++t)
  {
    const bool x = static_cast<int>(it.Get()) == label;
    const bool y = static_cast<int>(t.Get()) == label;
    both += x && y;
    a += x;
    b += y;
  }
  return a + b > 0.0 ? 2.0 * both / (a + b) : 0.0;
}

itk::SMSMStructureFilterType::Pointer
PlacedFilter(const itk::Image<float, 3> * image)
{
  auto filter = itk::SMSMStructureFilterType::New();
  filter->SetImage(image);
  filter->AutomaticPlacementOn();
  filter->SetGlobalWarningDisplay(false);
  return filter;
}
} // namespace

TEST(SMSMStructureSetSegmentation, OneLabelPerVoxelAndEachStructureAgainstTheExactTruth)
{
  const ModelType & set = TheSet();
  const double      shift[3] = { 2.5, -1.5, 1.0 };
  const auto        target = itk::SMSMTest::MakeStructureSetPhantom(shift, 1.06, 4.0, 2);
  auto              filter = PlacedFilter(target.image);
  const auto        result = itk::SMSMSegmentStructureSet(set, filter);

  ASSERT_TRUE(result.labels);
  EXPECT_TRUE(result.automaticPlacement);
  ASSERT_EQ(result.structures.size(), 3u);
  // The sample's label values and nothing else; each structure's Dice against the exact truth.
  std::map<int, std::size_t> present;
  for (itk::ImageRegionConstIterator<itk::SMSMLabelMapType> it(result.labels,
                                                               result.labels->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    ++present[it.Get()];
  }
  EXPECT_EQ(present.size(), 4u);
  for (const int label : { 11, 12, 13 })
  {
    EXPECT_GT(present[label], 0u) << label;
    EXPECT_GT(Dice(result.labels.GetPointer(), target.labels.GetPointer(), label), 0.88) << label;
  }
  for (const auto & s : result.structures)
  {
    EXPECT_EQ(s.voxels, present[s.label]);
    EXPECT_GT(s.quality.score, 0.5) << s.label;
    EXPECT_GT(s.iterations, 0u);
  }
  // The deformed set keeps the structures and the contacts, with every structure's masses moved.
  EXPECT_EQ(result.deformed->GetStructureLabels(), set.GetStructureLabels());
  EXPECT_EQ(result.deformed->GetContacts().size(), set.GetContacts().size());
  EXPECT_EQ(result.deformed->GetMassQuality().size(), set.GetNumberOfMasses());
  EXPECT_NO_THROW(result.deformed->Validate());
}

TEST(SMSMStructureSetSegmentation, NeighboursSegmentedOneByOneOverlapTogetherTheyDoNot)
{
  const ModelType & set = TheSet();
  const double      shift[3] = { -3.0, -1.5, 1.0 };
  const auto        target = itk::SMSMTest::MakeStructureSetPhantom(shift, 1.06, 4.0, 2);
  auto              filter = PlacedFilter(target.image);
  const auto        joint = itk::SMSMSegmentStructureSet(set, filter);

  // One by one, from the same start: the structures' masks overlap where their surfaces cross.
  const auto transform = joint.placement.transform;
  ASSERT_TRUE(transform);
  std::vector<MaskType::Pointer> masks;
  for (const int label : set.GetStructureLabels())
  {
    auto alone = itk::SMSMStructureFilterType::New();
    alone->SetImage(target.image);
    alone->SetInitialTransform(transform);
    alone->SetModel(itk::SMSMExtractStructure(set, label));
    alone->SetGlobalWarningDisplay(false);
    alone->Update();
    MaskType::Pointer mask = alone->GetSegmentation();
    mask->DisconnectPipeline();
    masks.push_back(mask);
  }
  std::size_t       overlap = 0;
  const std::size_t n = masks[0]->GetLargestPossibleRegion().GetNumberOfPixels();
  for (std::size_t i = 0; i < n; ++i)
  {
    const int claims = (masks[0]->GetBufferPointer()[i] != 0) + (masks[1]->GetBufferPointer()[i] != 0) +
                       (masks[2]->GetBufferPointer()[i] != 0);
    overlap += claims > 1 ? claims - 1 : 0; // a voxel of three claims is contested twice
  }
  // The same adaptations: the joint run met exactly those voxels and gave each to one structure.
  EXPECT_GT(overlap, 0u);
  EXPECT_EQ(joint.contestedVoxels, overlap);
  // Giving each contested voxel to the structure it lies deeper in (or fits better) loses nothing against the truth.
  for (std::size_t s = 0; s < 3; ++s)
  {
    const int label = set.GetStructureLabels()[s];
    EXPECT_GE(Dice(joint.labels.GetPointer(), target.labels.GetPointer(), label) + 0.002,
              Dice(masks[s].GetPointer(), target.labels.GetPointer(), 1))
      << label;
  }
}

TEST(SMSMStructureSetSegmentation, ContactsKeepMeetingUnlessTheImageShowsAGap)
{
  const ModelType & set = TheSet();
  const double      noShift[3] = { 0.0, 0.0, 0.0 };
  // The rest shapes voxelised on the sample's own image (no adaptation): their facets leave a seam between the
  // structures where they met, which the contacts close.
  auto sample = itk::SMSMTest::MakeStructureSetPhantom(noShift, 1.0, 4.0);
  auto filter = PlacedFilter(sample.image);
  filter->AutomaticPlacementOff();
  filter->SetMaximumNumberOfIterations(0);
  const auto seamless = itk::SMSMSegmentStructureSet(set, filter);
  EXPECT_GT(seamless.contactVoxels, 4u);
  // The same image, but a slab of background (20) 2 mm wide where 11 meets 12: the image shows a gap there, and no
  // contact fills it; between 12 and 13, which still touch in the image, the contacts give the same voxels.
  auto gap = itk::SMSMTest::MakeStructureSetPhantom(noShift, 1.0, 4.0);
  for (itk::ImageRegionIterator<itk::Image<float, 3>> it(gap.image, gap.image->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    const double x = it.GetIndex()[0] - 27.5;
    if (x >= -6.0 && x < -4.0 && gap.labels->GetPixel(it.GetIndex()) != 0)
    {
      it.Set(20.0f);
    }
  }
  auto gapFilter = PlacedFilter(gap.image);
  gapFilter->AutomaticPlacementOff();
  gapFilter->SetMaximumNumberOfIterations(0);
  const auto separated = itk::SMSMSegmentStructureSet(set, gapFilter);
  EXPECT_LT(separated.contactVoxels, seamless.contactVoxels);
  std::size_t                                          filledInGap = 0;
  std::size_t                                          gapVoxels = 0;
  std::size_t                                          differentElsewhere = 0;
  itk::ImageRegionConstIterator<itk::SMSMLabelMapType> a(seamless.labels, seamless.labels->GetLargestPossibleRegion());
  itk::ImageRegionConstIterator<itk::SMSMLabelMapType> b(separated.labels,
                                                         separated.labels->GetLargestPossibleRegion());
  for (; !a.IsAtEnd(); ++a, ++b)
  {
    const double x = a.GetIndex()[0] - 27.5;
    const bool   inSlab = x >= -6.0 && x < -4.0 && gap.labels->GetPixel(a.GetIndex()) != 0;
    if (inSlab && a.Get() != b.Get())
    {
      ++gapVoxels;
      filledInGap += b.Get() != 0 ? 1 : 0;
    }
    differentElsewhere += !inSlab && x > 0.0 && a.Get() != b.Get() ? 1 : 0;
  }
  // The slab's seam voxels that the contacts filled without the gap stay empty with it.
  EXPECT_GT(gapVoxels, 0u);
  EXPECT_EQ(filledInGap, 0u);
  EXPECT_EQ(differentElsewhere, 0u);
}

TEST(SMSMStructureSetSegmentation, RefusesAModelOfOneStructure)
{
  const double noShift[3] = { 0.0, 0.0, 0.0 };
  const auto   target = itk::SMSMTest::MakeStructureSetPhantom(noShift, 1.0, 0.0);
  auto         filter = PlacedFilter(target.image);
  const auto   single = itk::SMSMExtractStructure(TheSet(), 12);
  EXPECT_THROW(itk::SMSMSegmentStructureSet(*single, filter), itk::ExceptionObject);
  EXPECT_THROW(itk::SMSMSegmentStructureSet(TheSet(), nullptr), itk::ExceptionObject);
}

namespace
{
/** A 16^3 label image of 0.5 mm voxels with slabs along x: structure A on [xa0, xa1], B on [xb0, xb1] (inclusive), as
 * masks; intensities 100 + (y mod 3) in A, 200 + (y mod 3) in B, 0 elsewhere. */
struct TwoSlabs
{
  MaskType::Pointer             a;
  MaskType::Pointer             b;
  itk::Image<float, 3>::Pointer image;
};
TwoSlabs
MakeTwoSlabs(int xa0, int xa1, int xb0, int xb1)
{
  TwoSlabs                       t;
  itk::Image<float, 3>::SizeType size{ { 16, 16, 16 } };
  const double                   spacing[3] = { 0.5, 0.5, 0.5 };
  t.a = MaskType::New();
  t.b = MaskType::New();
  t.image = itk::Image<float, 3>::New();
  for (auto * image : { static_cast<itk::ImageBase<3> *>(t.a),
                        static_cast<itk::ImageBase<3> *>(t.b),
                        static_cast<itk::ImageBase<3> *>(t.image) })
  {
    image->SetRegions(size);
    image->SetSpacing(spacing);
  }
  t.a->Allocate(true);
  t.b->Allocate(true);
  t.image->Allocate(true);
  for (itk::ImageRegionIterator<MaskType> it(t.a, t.a->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    const auto index = it.GetIndex();
    const bool inner = index[1] >= 2 && index[1] <= 13 && index[2] >= 2 && index[2] <= 13;
    const bool inA = inner && index[0] >= xa0 && index[0] <= xa1;
    const bool inB = inner && index[0] >= xb0 && index[0] <= xb1;
    it.Set(inA ? 1 : 0);
    t.b->SetPixel(index, inB ? 1 : 0);
    t.image->SetPixel(index, inA ? 100.0f + index[1] % 3 : (inB ? 200.0f + index[1] % 3 : 0.0f));
  }
  return t;
}
} // namespace

TEST(SMSMStructureClaims, ABorderVoxelLiesOneVoxelDeep)
{
  const auto                      slabs = MakeTwoSlabs(4, 9, 12, 14);
  const itk::SMSMStructureClaim   claim(slabs.a, slabs.a->GetLargestPossibleRegion(), slabs.image);
  itk::Image<float, 3>::PointType x;
  const auto                      at = [&](int i, int j, int k) {
    slabs.a->TransformIndexToPhysicalPoint(itk::Image<float, 3>::IndexType{ { i, j, k } }, x);
    return claim.Depth(x);
  };
  EXPECT_DOUBLE_EQ(at(4, 8, 8), 0.5); // on the border: one voxel from the outside
  EXPECT_DOUBLE_EQ(at(6, 8, 8), 1.5);
  EXPECT_DOUBLE_EQ(at(2, 8, 8), 0.0); // outside
  EXPECT_NEAR(claim.GetMedian(), 101.0, 1e-9);
  EXPECT_GT(claim.GetSigma(), 0.0);
}

TEST(SMSMStructureClaims, TheDeeperWinsAndAtEqualDepthTheBetterIntensityFit)
{
  // A on x = 4..8 and B on x = 8..12: the plane x = 8 is in both, on the border of each (equal depth).
  auto                                  slabs = MakeTwoSlabs(4, 8, 8, 12);
  const itk::Image<float, 3>::IndexType lens{ { 8, 8, 8 } };
  itk::Image<float, 3>::PointType       x;
  slabs.a->TransformIndexToPhysicalPoint(lens, x);
  const auto claimsWith = [&](float value) {
    slabs.image->SetPixel(lens, value);
    return std::make_pair(itk::SMSMStructureClaim(slabs.a, slabs.a->GetLargestPossibleRegion(), slabs.image),
                          itk::SMSMStructureClaim(slabs.b, slabs.b->GetLargestPossibleRegion(), slabs.image));
  };
  {
    const auto [a, b] = claimsWith(201.0f); // looks like B
    EXPECT_DOUBLE_EQ(a.Depth(x), b.Depth(x));
    EXPECT_TRUE(itk::SMSMStructureClaim::Wins(b, a, x, 201.0));
    EXPECT_FALSE(itk::SMSMStructureClaim::Wins(a, b, x, 201.0)); // whichever claimed it first
  }
  {
    const auto [a, b] = claimsWith(100.0f); // looks like A
    EXPECT_TRUE(itk::SMSMStructureClaim::Wins(a, b, x, 100.0));
    EXPECT_FALSE(itk::SMSMStructureClaim::Wins(b, a, x, 100.0));
  }
  // A on x = 4..10 and B on 8..12: at x = 8, A is two voxels deeper than B, and A wins even where the voxel looks
  // like B.
  auto deep = MakeTwoSlabs(4, 10, 8, 12);
  deep.image->SetPixel(lens, 201.0f);
  const itk::SMSMStructureClaim a(deep.a, deep.a->GetLargestPossibleRegion(), deep.image);
  const itk::SMSMStructureClaim b(deep.b, deep.b->GetLargestPossibleRegion(), deep.image);
  EXPECT_GT(a.Depth(x), b.Depth(x) + 0.9);
  EXPECT_TRUE(itk::SMSMStructureClaim::Wins(a, b, x, 201.0));
  EXPECT_FALSE(itk::SMSMStructureClaim::Wins(b, a, x, 201.0));
}
