// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/dataset/tof_csv.hpp"

#include <string>

#include <gtest/gtest.h>

namespace tofpilot::dataset {
namespace {

std::string frame_text(long ts, int distance = 500, int nb = 1, int status = 5) {
  std::string s = std::to_string(ts) + ",0,0\n";
  for (int z = 0; z < 64; ++z) {
    s += std::to_string(distance) + "," + std::to_string(nb) + "," + std::to_string(status) + "\n";
  }
  return s;
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_tof_csv(text, "rec.csv");
  } catch (const TofCsvError& e) {
    return e.what();
  }
  return "";
}

TEST(TofCsvTest, ParsesFramesInFileOrder) {
  std::string text = frame_text(52305, 24, 0, 255) + frame_text(52372, 1500, 1, 9);
  const auto frames = parse_tof_csv(text, "rec.csv");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].timestamp_ms, 52305);
  EXPECT_EQ(frames[0].header_line, 1u);
  EXPECT_EQ(frames[0].frame.status[63], 255);
  EXPECT_EQ(frames[1].header_line, 66u);
  EXPECT_EQ(frames[1].frame.distance_mm[0], 1500);
  EXPECT_EQ(frames[1].frame.status[0], 9);
  EXPECT_EQ(frames[1].frame.resolution, onboard::Resolution::k8x8);
}

TEST(TofCsvTest, AcceptsCrlfAndTrailingBlankLines) {
  std::string text = frame_text(1);
  std::string crlf;
  for (const char c : text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  EXPECT_EQ(parse_tof_csv(crlf + "\r\n\n", "rec.csv").size(), 1u);
}

TEST(TofCsvTest, TruncatedFrameNamesTheFrameAndLine) {
  std::string text = frame_text(1) + frame_text(2);
  text.resize(text.size() - 3 * 8);  // drop the last lines
  const std::string e = error_of(text);
  EXPECT_NE(e.find("rec.csv:"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated frame"), std::string::npos) << e;
  EXPECT_NE(e.find("line 66"), std::string::npos) << e;
}

TEST(TofCsvTest, NonNumericFieldIsRejectedWithItsLine) {
  std::string text = frame_text(1);
  text.replace(text.find("500,1,5"), 7, "5x0,1,5");
  EXPECT_EQ(error_of(text), "rec.csv:2: field 1 is not an integer: '5x0'");
}

TEST(TofCsvTest, WrongFieldCountIsRejected) {
  std::string text = frame_text(1);
  text.replace(text.find("500,1,5"), 7, "500,1");
  EXPECT_NE(error_of(text).find("rec.csv:2: expected 3 comma-separated fields, found 2"),
            std::string::npos);
  text = frame_text(1);
  text.replace(text.find("500,1,5"), 7, "500,1,5,7");
  EXPECT_NE(error_of(text).find("found more"), std::string::npos);
}

TEST(TofCsvTest, DistanceOutsideInt16IsRejected) {
  std::string text = frame_text(1);
  const std::size_t third_zone_line = text.find("500,1,5\n500,1,5\n") + 16;
  text.replace(third_zone_line, 7, "32768,1,5");
  EXPECT_EQ(error_of(text), "rec.csv:4: distance 32768 mm of zone 2 is outside int16");
  text = frame_text(1);
  text.replace(text.find("500,1,5"), 7, "-32769,1,5");
  EXPECT_NE(error_of(text).find("outside int16"), std::string::npos);
}

TEST(TofCsvTest, StatusAndTargetCountMustBeBytes) {
  std::string text = frame_text(1);
  text.replace(text.find("500,1,5"), 7, "500,1,256");
  EXPECT_NE(error_of(text).find("status 256 of zone 0 is outside 0..255"), std::string::npos);
  text = frame_text(1);
  text.replace(text.find("500,1,5"), 7, "500,-1,5");
  EXPECT_NE(error_of(text).find("nb_target -1"), std::string::npos);
}

TEST(TofCsvTest, MisalignedBlocksAreCaughtAtTheNextHeader) {
  // One zone line too many in the first frame: line 66 is a zone line, not a header.
  std::string text = frame_text(1);
  text += "500,1,5\n" + frame_text(2);
  const std::string e = error_of(text);
  EXPECT_NE(e.find("rec.csv:66: expected a frame header"), std::string::npos) << e;
}

TEST(TofCsvTest, EmptyInputAndBlankLinesInsideAreErrors) {
  EXPECT_NE(error_of("").find("no frames"), std::string::npos);
  std::string text = frame_text(1);
  text.insert(text.find('\n') + 1, "\n");
  EXPECT_NE(error_of(text).find("rec.csv:2: empty line"), std::string::npos);
}

TEST(TofCsvTest, UnreadableFileNamesThePath) {
  try {
    (void)read_tof_csv("/nonexistent/state_ToF.csv");
    FAIL() << "expected an error";
  } catch (const TofCsvError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/state_ToF.csv: cannot open"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace tofpilot::dataset
