#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "pointguard/app/record/csv_reader.h"
#include "pointguard/app/record/csv_writer.h"
#include "pointguard/app/record/log_row.h"
#include "pointguard/app/record/summary.h"
#include "pointguard/app/record/video_writer.h"
#include "support/allocation_counter.h"
#include "support/scratch_dir.h"

namespace pointguard::app {
namespace {

std::string FileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::uint64_t Bits(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

TEST(LogRow, DoublesRoundTripBitForBit) {
  std::mt19937_64 random(20240917);
  std::uniform_int_distribution<std::uint64_t> any_bits;
  char text[32];
  for (int i = 0; i < 100'000; ++i) {
    double value = 0;
    const std::uint64_t bits = any_bits(random);
    std::memcpy(&value, &bits, sizeof value);
    if (std::isnan(value)) continue;
    const std::size_t size = FormatExactDouble(value, text);
    const auto parsed = ParseExactDouble(std::string_view(text, size));
    ASSERT_TRUE(parsed.has_value()) << std::string_view(text, size);
    ASSERT_EQ(Bits(*parsed), bits) << "not round-trip exact: " << std::string_view(text, size);
  }
  for (const double special : {0.0, -0.0, 0.1, 1e-310, std::numeric_limits<double>::max(),
                               std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity()}) {
    const std::size_t size = FormatExactDouble(special, text);
    EXPECT_EQ(Bits(*ParseExactDouble(std::string_view(text, size))), Bits(special));
  }
  EXPECT_EQ(std::string_view(text, FormatExactDouble(0.1, text)), "0.1") << "shortest form";
  EXPECT_TRUE(std::isnan(*ParseExactDouble(std::string_view(
      text, FormatExactDouble(std::numeric_limits<double>::quiet_NaN(), text)))));
}

TEST(LogSchema, RejectsDuplicateEmptyAndSpecialNames) {
  EXPECT_THROW(LogSchema({"t_ns", "d_m", "t_ns"}), std::invalid_argument);
  EXPECT_THROW(LogSchema({"t_ns", ""}), std::invalid_argument);
  EXPECT_THROW(LogSchema({"a,b"}), std::invalid_argument);
  const LogSchema schema({"t_ns", "d_m"});
  EXPECT_EQ(schema.Index("d_m"), 1u);
  EXPECT_FALSE(schema.Find("zone").has_value());
  EXPECT_THROW(schema.Index("zone"), std::out_of_range);
}

TEST(CsvLogWriter, WritesHeaderAndRowsThatReadBackByName) {
  pointguard::testing::ScratchDir dir;
  const std::string path = dir.File("log.csv");
  {
    CsvLogWriter log(path, LogSchema({"t_ns", "tick", "d_m", "closest_a", "note"}));
    for (int tick = 0; tick < 3; ++tick) {
      LogRow* row = log.BeginRow();
      ASSERT_NE(row, nullptr);
      row->Set(0, std::int64_t{5'000'000} * tick);
      row->Set(1, tick);
      row->Set(2, 0.1 * tick);
      row->Set(3, "forearm_r");
      if (tick == 1) row->Set(4, "says \"hi\", twice");  // quoted, doubled quotes
      log.CommitRow();
    }
    EXPECT_EQ(log.rows_committed(), 3);
  }  // the destructor flushes
  EXPECT_EQ(FileText(path),
            "t_ns,tick,d_m,closest_a,note\n"
            "0,0,0,forearm_r,\n"
            "5000000,1,0.1,forearm_r,\"says \"\"hi\"\", twice\"\n"
            "10000000,2,0.2,forearm_r,\n");
  const LogTable table = ReadCsvLog(path);
  ASSERT_EQ(table.rows(), 3u);
  EXPECT_EQ(table.Int64s("t_ns")[2], 10'000'000);
  EXPECT_EQ(table.Doubles("d_m")[1], 0.1);
  EXPECT_EQ(table.Texts("note")[1], "says \"hi\", twice");
  EXPECT_TRUE(std::isnan(ParseCsvLog("x\n\n", "e.csv").Doubles("x")[0]))
      << "an empty cell reads as NaN";
  EXPECT_THROW(table.Doubles("closest_a"), std::runtime_error) << "text is not a number";
  EXPECT_THROW(table.Index("zone"), std::runtime_error);
}

TEST(CsvLogWriter, TooLongTextIsCutAndCounted) {
  pointguard::testing::ScratchDir dir;
  CsvLogWriter log(dir.File("log.csv"), LogSchema({"name"}));
  log.BeginRow()->Set(0, std::string(LogRow::kMaxText + 5, 'x'));
  log.CommitRow();
  log.Close();
  EXPECT_EQ(log.rows_truncated(), 1);
  EXPECT_EQ(ReadCsvLog(dir.File("log.csv")).Texts("name")[0], std::string(LogRow::kMaxText, 'x'));
}

TEST(CsvLogWriter, UnwritablePathNamesTheFile) {
  try {
    CsvLogWriter log("/nonexistent-dir/log.csv", LogSchema({"t_ns"}));
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/log.csv"), std::string::npos) << e.what();
  }
}

TEST(ThreadedCsvLogWriter, WritesTheSameBytesAsTheSynchronousWriter) {
  pointguard::testing::ScratchDir dir;
  const LogSchema schema({"t_ns", "tick", "d_m", "closest_a"});
  const auto fill = [](LogRow* row, int tick) {
    row->Set(0, std::int64_t{5'000'000} * tick);
    row->Set(1, tick);
    row->Set(2, std::sin(0.01 * tick) / 3.0);
    row->Set(3, tick % 7 == 0 ? "chest" : "forearm_l");
  };
  constexpr int kRows = 20'000;  // more than the queue holds: rows recycle many times
  {
    CsvLogWriter sync(dir.File("sync.csv"), schema);
    for (int tick = 0; tick < kRows; ++tick) {
      fill(sync.BeginRow(), tick);
      sync.CommitRow();
    }
  }
  ThreadedCsvLogWriter threaded(dir.File("threaded.csv"), schema, 1024);
  std::int64_t allocations = 0;
  int written = 0;
  for (int tick = 0; tick < kRows; ++tick) {
    const std::int64_t before = ::pointguard::testing::ThreadAllocations();
    LogRow* row = threaded.BeginRow();
    if (row == nullptr) {  // queue full: give the writer time (a control thread would drop)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      --tick;
      continue;
    }
    fill(row, tick);
    threaded.CommitRow();
    allocations += ::pointguard::testing::ThreadAllocations() - before;
    ++written;
  }
  threaded.Close();
  EXPECT_EQ(allocations, 0) << "BeginRow/CommitRow must not allocate";
  EXPECT_EQ(threaded.rows_committed(), kRows);
  EXPECT_EQ(FileText(dir.File("threaded.csv")), FileText(dir.File("sync.csv")));
  EXPECT_EQ(written, kRows);
}

TEST(ThreadedCsvLogWriter, AFullQueueDropsAndCountsInsteadOfBlocking) {
  pointguard::testing::ScratchDir dir;
  ThreadedCsvLogWriter log(dir.File("log.csv"), LogSchema({"tick"}), 4);
  int accepted = 0;
  // Faster than any writer thread drains: at most the capacity plus what it drained.
  for (int tick = 0; tick < 100'000; ++tick) {
    if (LogRow* row = log.BeginRow()) {
      row->Set(0, tick);
      log.CommitRow();
      ++accepted;
    }
  }
  log.Close();
  EXPECT_EQ(log.rows_committed(), accepted);
  EXPECT_EQ(log.rows_committed() + log.rows_dropped(), 100'000);
  EXPECT_EQ(static_cast<int>(ReadCsvLog(dir.File("log.csv")).rows()), accepted)
      << "every accepted row reaches the file";
}

TEST(CsvReader, ReportsRaggedRowsWithTheirLine) {
  try {
    ParseCsvLog("a,b\n1,2\n3\n", "bad.csv");
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "bad.csv: line 3: 1 fields, the header has 2");
  }
  EXPECT_THROW(ParseCsvLog("", "empty.csv"), std::runtime_error);
  EXPECT_THROW(ParseCsvLog("a,a\n", "dup.csv"), std::runtime_error);
  EXPECT_THROW(ParseCsvLog("a\n\"open\n", "quote.csv"), std::runtime_error);
  EXPECT_THROW(ReadCsvLog("/nonexistent/log.csv"), std::runtime_error);
  const LogTable crlf = ParseCsvLog("a,b\r\n1,\"x\ny\"\r\n2,z", "crlf.csv");
  ASSERT_EQ(crlf.rows(), 2u);
  EXPECT_EQ(crlf.Cell(0, 1), "x\ny");
  EXPECT_EQ(crlf.Cell(1, 1), "z") << "a last line without a newline is a row";
  try {
    ParseCsvLog("t_ns\n12\nabc\n", "ints.csv").Int64s("t_ns");
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "ints.csv: line 3, column 't_ns': 'abc' is not an integer");
  }
}

TEST(Summary, JsonFileRoundTripsAndCarriesRuntimeBlocks) {
  pointguard::testing::ScratchDir dir;
  LoopStats stats;
  stats.ticks = 10;
  stats.deadline_misses = 1;
  for (int i = 1; i <= 10; ++i) stats.lateness.Add(i * 10'000);
  RealtimeReport report;
  report.fifo_requested = true;
  report.fifo_detail = "Operation not permitted";
  nlohmann::json summary;
  summary["loop"] = LoopStatsJson(stats);
  summary["realtime"] = RealtimeJson(report);
  summary["params"] = {{"d_a", 0.04}, {"d_b", 0.01}};
  WriteJsonFile(dir.File("summary.json"), summary);
  EXPECT_FALSE(std::filesystem::exists(dir.File("summary.json.tmp")));
  const nlohmann::json back = ReadJsonFile(dir.File("summary.json"));
  EXPECT_EQ(back, summary);
  EXPECT_EQ(back["loop"]["lateness_us"]["median"], 51.0) << "upper edge of the 1 us bin of 50 us";
  EXPECT_EQ(back["loop"]["lateness_us"]["max"], 100.0);
  EXPECT_DOUBLE_EQ(back["loop"]["miss_fraction"].get<double>(), 0.1);
  EXPECT_EQ(back["realtime"]["sched_fifo"]["granted"], false);
  EXPECT_EQ(back["params"]["d_a"].get<double>(), 0.04) << "doubles survive JSON exactly";

  std::ofstream(dir.File("broken.json")) << "{\"a\": ";
  EXPECT_THROW(ReadJsonFile(dir.File("broken.json")), std::runtime_error);
  EXPECT_THROW(ReadJsonFile(dir.File("missing.json")), std::runtime_error);
}

TEST(Mp4Writer, AShortVideoReadsBackWithEveryFrame) {
  pointguard::testing::ScratchDir dir;
  const std::string path = dir.File("stereo.mp4");
  constexpr int kFrames = 25;
  {
    Mp4Writer video(path, 10.0, cv::Size(320, 120));
    for (int i = 0; i < kFrames; ++i) {
      cv::Mat frame(120, 320, CV_8UC3, cv::Scalar(30, 30, 30));
      cv::circle(frame, cv::Point(20 + 10 * i, 60), 12, cv::Scalar(0, 200, 255), cv::FILLED);
      video.Write(frame);
    }
    cv::Mat grey_and_small(60, 100, CV_8UC1, cv::Scalar(128));
    video.Write(grey_and_small);  // converted and letterboxed, not rejected
    EXPECT_EQ(video.frames(), kFrames + 1);
    EXPECT_TRUE(video.codec() == "avc1" || video.codec() == "mp4v") << video.codec();
  }  // the destructor finalises the file
  cv::VideoCapture capture(path, cv::CAP_FFMPEG);
  ASSERT_TRUE(capture.isOpened()) << path << " must be a playable MP4";
  int frames = 0;
  cv::Mat frame;
  cv::Mat tenth;
  while (capture.read(frame)) {
    EXPECT_EQ(frame.size(), cv::Size(320, 120));
    if (frames == 10) tenth = frame.clone();
    ++frames;
  }
  EXPECT_EQ(frames, kFrames + 1);
  ASSERT_FALSE(tenth.empty());
  const cv::Vec3b ball = tenth.at<cv::Vec3b>(60, 120);  // the disc of frame 10 is at x = 120
  EXPECT_GT(ball[2], 200) << "the decoded frame shows what was written (orange disc)";
  EXPECT_LT(ball[0], 60);
}

TEST(Mp4Writer, InvalidSizeOrPathIsAnErrorNamingTheFile) {
  EXPECT_THROW(Mp4Writer("x.mp4", 10.0, cv::Size(0, 10)), std::runtime_error);
  try {
    Mp4Writer video("/nonexistent-dir/x.mp4", 10.0, cv::Size(64, 64));
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.mp4"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pointguard::app
