#include "lmi/sdpa_io.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace hinfdob::lmi {
namespace {

const std::string kSdplib = std::string(HINFDOB_SDPLIB_DIR);
const char* kProblems[] = {"control1", "control2", "hinf1", "hinf2", "hinf4", "hinf9", "truss1", "theta1"};

TEST(SdpaIo, ParsesSdplibAndRoundTrips) {
  ASSERT_TRUE(std::filesystem::exists(kSdplib)) << "the SDPLIB subset is part of the repository: " << kSdplib;
  for (const char* name : kProblems) {
    const SdpProblem p = ReadSdpaFile(kSdplib + "/" + name + ".dat-s");
    const SdpProblem q = ParseSdpa(FormatSdpa(p, "round trip"), "mem");
    ASSERT_EQ(p.num_vars(), q.num_vars()) << name;
    EXPECT_EQ(p.block_sizes, q.block_sizes) << name;
    EXPECT_EQ(p.c, q.c) << name;
    for (size_t i = 0; i < p.F.size(); ++i) {
      ASSERT_EQ(p.F[i].size(), q.F[i].size()) << name << " F" << i;
      for (size_t k = 0; k < p.F[i].size(); ++k) EXPECT_EQ(p.F[i][k].value, q.F[i][k].value);
    }
  }
  const SdpProblem c1 = ReadSdpaFile(kSdplib + "/control1.dat-s");
  EXPECT_EQ(c1.num_vars(), 21);
  EXPECT_EQ(c1.block_sizes, (std::vector<int>{10, 5}));
  const SdpProblem t1 = ReadSdpaFile(kSdplib + "/truss1.dat-s");
  EXPECT_EQ(t1.block_sizes.back(), 1);
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseSdpa(text, "bad.dat-s");
  } catch (const SdpaFormatError& e) {
    return e.what();
  }
  return "";
}

TEST(SdpaIo, MalformedFilesNameTheLine) {
  const std::string head = "\"comment\n2\n2\n2 -2\n1.0 2.0\n";
  struct Case {
    std::string text, prefix, fragment;
  };
  const std::vector<Case> cases = {
      {head + "0 1 1 1 1.0\n1 1 1 2\n", "bad.dat-s:7:", "expected 5 fields"},
      {head + "3 1 1 1 1.0\n", "bad.dat-s:6:", "matno 3 outside"},
      {head + "1 3 1 1 1.0\n", "bad.dat-s:6:", "blkno 3 outside"},
      {head + "1 1 0 1 1.0\n", "bad.dat-s:6:", "outside block 1"},
      {head + "1 1 1 3 1.0\n", "bad.dat-s:6:", "outside block 1"},
      {head + "1 2 1 2 1.0\n", "bad.dat-s:6:", "off-diagonal entry in diagonal block"},
      {head + "1 1 1 2 1.0\n1 1 2 1 2.0\n", "bad.dat-s:7:", "duplicate entry"},
      {head + "1 1 1 1 abc\n", "bad.dat-s:6:", "not a finite number"},
      {head + "1 1 1 1 inf\n", "bad.dat-s:6:", "not a finite number"},
      {"\"c\n2\n2\n2 -1\n1.0\n", "bad.dat-s:5:", "unexpected end of file"},
      {"2\n2\n2 0\n1 1\n", "bad.dat-s:3:", "nonzero integers"},
      {"x\n", "bad.dat-s:1:", "positive integer"},
      {"2\n2\n2 -1\n1 2 3\n", "bad.dat-s:4:", "more than 2 values"},
  };
  for (const auto& c : cases) {
    const std::string e = ErrorOf(c.text);
    EXPECT_EQ(e.rfind(c.prefix, 0), 0u) << e;
    EXPECT_NE(e.find(c.fragment), std::string::npos) << e;
  }
  // punctuation and annotations as SDPA writes them are accepted
  EXPECT_EQ(ErrorOf("2 =mdim\n2 =nblocks\n{2, -1}\n(1.0, 2.0)\n1 1 1 1 1.0\n"), "");
}

}  // namespace
}  // namespace hinfdob::lmi
