#include "engine/core/text.h"

#include <gtest/gtest.h>

namespace shafts {
namespace {

TEST(Text, OneLineJoinsLinesWithTheirIndentation) {
  EXPECT_EQ(one_line("graph errors:\n  a\n  b\n"), "graph errors: a; b");
  EXPECT_EQ(one_line("first line \r\n\tsecond"), "first line; second");
  EXPECT_EQ(one_line("  padded\t\tout  "), "padded out");
  EXPECT_EQ(one_line("\n\nonly\n\n"), "only");
  EXPECT_EQ(one_line(""), "");
}

TEST(Text, OneLineWritesOtherControlBytesInHex) {
  EXPECT_EQ(one_line(std::string("nul\0here", 8)), "nul\\x00here");
  EXPECT_EQ(one_line("esc\x1b[31m del\x7f"), "esc\\x1b[31m del\\x7f");
  EXPECT_EQ(escape_controls("a\nb\tc"), "a\\x0ab\\x09c");
}

TEST(Text, UrlDecodeReadsUrisAsTinygltfDoes) {
  EXPECT_EQ(url_decode("ter+rain.bin"), "ter rain.bin");
  EXPECT_EQ(url_decode("cumu%20lus.raw"), "cumu lus.raw");
  EXPECT_EQ(url_decode("a%2Bb%2fc"), "a+b/c");
  EXPECT_EQ(url_decode("%zz"), std::string(1, '\0'));
  EXPECT_EQ(url_decode("end%2"), "end%2");  // too short to be an escape
  EXPECT_EQ(url_decode("plain.bin"), "plain.bin");
}

}  // namespace
}  // namespace shafts
