/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Model-file memory bombs (issue 29, item 3): files whose compression headers declare far more than their data
// holds, and a placement image that zlib inflates 1000:1, each parsed in a child process whose address space is
// limited (RLIMIT_AS) to 256 MB above what it uses before parsing. The parser must refuse each with an
// itk::ExceptionObject, not run out of memory.
#include "itkSMSMTestModels.h"
#include "itkSMSMTestUtilities.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include "gtest/gtest.h"

#include <cstdint>
#include <cstring>
#include <iostream>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>
#include <zlib.h>

namespace
{
using ModelType = itk::StableMassSpringModel;

std::string
Base64(const std::vector<unsigned char> & bytes)
{
  static const char digits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string       out;
  for (std::size_t i = 0; i < bytes.size(); i += 3)
  {
    const std::uint32_t a = bytes[i];
    const std::uint32_t b = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const std::uint32_t c = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t v = (a << 16) | (b << 8) | c;
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? digits[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? digits[v & 63] : '=';
  }
  return out;
}

/** VTK's inline binary encoding: base64 of the header words (blocks, block size, last block size, compressed sizes),
 * then base64 of the blocks. `words` is the header as declared (it may lie); `packed` the compressed blocks. */
std::string
Encode(const std::vector<std::uint64_t> & words, const std::vector<unsigned char> & packed, std::size_t wordBytes)
{
  std::vector<unsigned char> header;
  for (const std::uint64_t w : words)
  {
    for (std::size_t b = 0; b < wordBytes; ++b)
    {
      header.push_back(static_cast<unsigned char>(w >> (8 * b)));
    }
  }
  return Base64(header) + Base64(packed);
}

/** `count` bytes of zeros as zlib blocks of 32768 bytes (each compresses to a few dozen bytes). */
std::string
ZeroArray(std::uint64_t count, std::size_t wordBytes)
{
  const std::size_t          blockSize = 32768;
  std::vector<unsigned char> zeros(blockSize, 0);
  uLongf                     packedSize = compressBound(blockSize);
  std::vector<unsigned char> block(packedSize);
  compress2(block.data(), &packedSize, zeros.data(), blockSize, 9);
  block.resize(packedSize);
  const std::uint64_t        blocks = (count + blockSize - 1) / blockSize;
  std::vector<std::uint64_t> words = { blocks, blockSize, count % blockSize };
  std::vector<unsigned char> packed;
  for (std::uint64_t b = 0; b < blocks; ++b)
  {
    words.push_back(packedSize);
    packed.insert(packed.end(), block.begin(), block.end());
  }
  EXPECT_EQ(count % blockSize, 0u); // every block full: the same compressed block serves for all
  return Encode(words, packed, wordBytes);
}

/** Replaces the data of the array `name` (and its NumberOfTuples when `tuples` is not empty). */
void
ReplaceArray(std::string & text, const std::string & name, const std::string & data, const std::string & tuples = "")
{
  const std::size_t at = text.find("Name=\"" + name + "\"");
  ASSERT_NE(at, std::string::npos) << name;
  const std::size_t open = text.rfind('<', at);
  const std::size_t close = text.find('>', at);
  const std::size_t end = text.find("</", close);
  if (!tuples.empty())
  {
    const std::size_t t = text.find("NumberOfTuples=\"", open);
    ASSERT_LT(t, close);
    const std::size_t value = t + std::string("NumberOfTuples=\"").size();
    text.replace(value, text.find('"', value) - value, tuples);
    ReplaceArray(text, name, data);
    return;
  }
  text.replace(close + 1, end - close - 1, "\n" + data + "\n");
}

/** Parses `text` in a child process limited to 256 MB of address space more than it uses at the start. Returns
 * 0 when the parser threw an itk::ExceptionObject whose message holds `phrase`, 1 for another message, 2 when it
 * ran out of memory, 3 when it accepted the file, and 4 + signal when the child died. */
int
ParseUnderMemoryLimit(const std::string & text, const std::string & phrase, std::string & message)
{
  int fds[2];
  if (::pipe(fds) != 0)
  {
    return -1;
  }
  const pid_t child = ::fork();
  if (child == 0)
  {
    ::close(fds[0]);
    long          pages = 0;
    std::ifstream statm("/proc/self/statm");
    statm >> pages;
    const rlim_t  limit = static_cast<rlim_t>(pages) * static_cast<rlim_t>(::sysconf(_SC_PAGESIZE)) + (256u << 20);
    struct rlimit memory = { limit, limit };
    ::setrlimit(RLIMIT_AS, &memory);
    int code = 3;
    try
    {
      itk::ParseStableMassSpringModel(text, "bomb.vtp");
    }
    catch (const itk::ExceptionObject & e)
    {
      const std::string what = e.GetDescription();
      (void)!::write(fds[1], what.data(), what.size());
      code = what.find(phrase) != std::string::npos ? 0 : 1;
    }
    catch (const std::bad_alloc &)
    {
      code = 2;
    }
    ::_exit(code);
  }
  ::close(fds[1]);
  char    buffer[4096];
  ssize_t n = 0;
  while ((n = ::read(fds[0], buffer, sizeof(buffer))) > 0)
  {
    message.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 4 + WTERMSIG(status);
}

/** The text of a small valid model file with a placement image, as the writer writes it. */
std::string
ModelText(const itk::SMSMTest::TemporaryFolder & folder, std::size_t & wordBytes)
{
  auto                      model = itk::SMSMTest::MakeOctahedronModel(10.0, itk::SMSMTest::Point3(0.0, 0.0, 0.0));
  ModelType::PlacementImage placement;
  placement.size = { { 5, 4, 3 } };
  placement.spacing.Fill(2.5);
  placement.direction.SetIdentity();
  for (std::size_t i = 0; i < placement.GetNumberOfVoxels(); ++i)
  {
    placement.intensities.push_back(static_cast<float>(i));
    placement.mask.push_back(i % 2);
  }
  model->SetPlacementImage(placement);
  const std::string file = folder.File("model.vtp");
  itk::WriteStableMassSpringModel(model, file);
  std::ifstream      in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  wordBytes = text.str().find("header_type=\"UInt64\"") != std::string::npos ? 8 : 4;
  return text.str();
}
} // namespace

TEST(SMSMModelFileBomb, ValidModelParsesUnderTheMemoryLimit)
{
  itk::SMSMTest::TemporaryFolder folder;
  std::size_t                    wordBytes = 4;
  const std::string              text = ModelText(folder, wordBytes);
  std::string                    message;
  EXPECT_EQ(ParseUnderMemoryLimit(text, "", message), 3) << message;
}

TEST(SMSMModelFileBomb, PlacementImageThatInflates1000To1IsRefused)
{
  itk::SMSMTest::TemporaryFolder folder;
  std::size_t                    wordBytes = 4;
  const std::string              valid = ModelText(folder, wordBytes);
  // 1024 x 1024 x N voxels (within 2-1024 per axis) of zeros: a few hundred kB of file for 64M voxels.
  for (const unsigned int depth : { 64u, 16u })
  {
    SCOPED_TRACE(depth);
    std::string         text = valid;
    const std::uint64_t voxels = 1024ull * 1024ull * depth;
    // The geometry: size, origin, spacing, direction, intensity offset and scale, source flag (21 doubles).
    std::vector<double> geometry = {
      1024, 1024, static_cast<double>(depth), 0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0
    };
    std::vector<unsigned char> raw(geometry.size() * 8);
    std::memcpy(raw.data(), geometry.data(), raw.size());
    uLongf                     packedSize = compressBound(raw.size());
    std::vector<unsigned char> packed(packedSize);
    compress2(packed.data(), &packedSize, raw.data(), raw.size(), 9);
    packed.resize(packedSize);
    ReplaceArray(text, "SMSMPlacementGeometry", Encode({ 1, raw.size(), raw.size(), packedSize }, packed, wordBytes));
    ReplaceArray(text, "SMSMPlacementImage", ZeroArray(2 * voxels, wordBytes), std::to_string(voxels));
    ReplaceArray(text, "SMSMPlacementMask", ZeroArray(voxels, wordBytes), std::to_string(voxels));
    std::cout << "placement bomb of " << voxels << " voxels: " << text.size() << " bytes of file" << std::endl;
    std::string message;
    EXPECT_EQ(ParseUnderMemoryLimit(text, "placement image can need", message), 0) << message;
    std::cout << message << std::endl;
  }
}

TEST(SMSMModelFileBomb, CompressionHeadersThatDeclareMoreThanTheDataAreRefused)
{
  itk::SMSMTest::TemporaryFolder folder;
  std::size_t                    wordBytes = 4;
  const std::string              valid = ModelText(folder, wordBytes);
  std::mt19937                   random(7);
  std::vector<unsigned char>     noise(600000);
  for (unsigned char & c : noise)
  {
    c = static_cast<unsigned char>(random());
  }
  struct Variant
  {
    std::string                name;
    std::string                array;
    std::vector<std::uint64_t> words;
    std::vector<unsigned char> packed;
  };
  const std::uint64_t        hugeBlock = 600ull << 20; // about 1000 times the file
  std::vector<unsigned char> few(noise.begin(), noise.begin() + 2000);
  std::vector<std::uint64_t> manyBlocks = { 1000, 1u << 20, 1u << 20 };
  for (int b = 0; b < 1000; ++b)
  {
    manyBlocks.push_back(2);
  }
  const std::vector<Variant> variants = {
    // One string block declared ~1000 times the file, with real (random, not zlib) data behind it.
    { "string-block-1000x", "SMSMGroupNames", { 1, hugeBlock, hugeBlock, noise.size() }, noise },
    { "string-parameters-1000x", "SMSMGroupParameters", { 1, hugeBlock, hugeBlock, noise.size() }, noise },
    // 1000 blocks of 1 MiB, each from 2 bytes.
    { "string-many-blocks", "SMSMGroupNames", manyBlocks, few },
    // A numeric array whose one block declares its size from 6 compressed bytes.
    { "numeric-block-from-nothing", "Mass", { 1, 7 * 8, 7 * 8, 6 }, { few.begin(), few.begin() + 6 } },
  };
  for (const Variant & v : variants)
  {
    SCOPED_TRACE(v.name);
    std::string text = valid;
    ReplaceArray(text, v.array, Encode(v.words, v.packed, wordBytes));
    std::string message;
    EXPECT_EQ(ParseUnderMemoryLimit(text, v.array, message), 0) << message;
    std::cout << v.name << " (" << text.size() << " bytes): " << message << std::endl;
  }
}
