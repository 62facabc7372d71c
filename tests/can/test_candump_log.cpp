// candump -l format: lines written by hand in can-utils' format (as candump 2020.11 prints
// them) are parsed, and our records format back to the identical text.
#include <gtest/gtest.h>
#include <plantar/can/candump_log.hpp>

namespace plantar::can {
namespace {

LogRecord parse_ok(std::string_view line) {
  std::string error;
  auto record = parse_log_line(line, error);
  EXPECT_TRUE(record.has_value()) << line << ": " << error;
  return record.value_or(LogRecord{});
}

TEST(CandumpLog, ClassicFrame) {
  const LogRecord r = parse_ok("(1436509052.249713) vcan0 123#11223344AABBCCDD");
  EXPECT_EQ(r.interface_name, "vcan0");
  EXPECT_EQ(r.frame.timestamp_ns, 1436509052249713000LL);
  EXPECT_EQ(r.frame.frame.id, 0x123U);
  EXPECT_FALSE(r.frame.frame.fd);
  ASSERT_EQ(r.frame.frame.length, 8);
  EXPECT_EQ(r.frame.frame.data[0], 0x11);
  EXPECT_EQ(r.frame.frame.data[7], 0xDD);
  EXPECT_EQ(format_log_line(r), "(1436509052.249713) vcan0 123#11223344AABBCCDD");
}

TEST(CandumpLog, FdFrameWithFlags) {
  // kernel 6.x marks FD frames with FDF (4); with BRS (1) candump prints flags digit 5.
  const LogRecord r = parse_ok("(0000000001.000001) can1 7FF##5000102030405060708090A0B");
  EXPECT_TRUE(r.frame.frame.fd);
  EXPECT_TRUE(r.frame.frame.bit_rate_switch);
  EXPECT_EQ(r.frame.fd_flags, 5);
  EXPECT_EQ(r.frame.frame.length, 12);
  EXPECT_EQ(r.frame.frame.data[11], 0x0B);
  EXPECT_EQ(format_log_line(r), "(0000000001.000001) can1 7FF##5000102030405060708090A0B");
}

TEST(CandumpLog, EmptyFdAndClassicFrames) {
  EXPECT_EQ(format_log_line(parse_ok("(1.000000) vcan0 100##0")),
            "(0000000001.000000) vcan0 100##0");
  EXPECT_EQ(parse_ok("(1.000000) vcan0 100#").frame.frame.length, 0);
}

TEST(CandumpLog, ErrorFrameKeepsItsClassBits) {
  const LogRecord r = parse_ok("(1600000000.000000) can0 20000044#0010000000000000");
  EXPECT_TRUE(r.frame.is_error_frame());
  EXPECT_EQ(r.frame.frame.id, 0x20000044U);  // bus-off + controller problem
  EXPECT_EQ(r.frame.frame.data[1], 0x10);
  EXPECT_EQ(format_log_line(r), "(1600000000.000000) can0 20000044#0010000000000000");
}

TEST(CandumpLog, ExtendedAndRemoteFrames) {
  const LogRecord ext = parse_ok("(1.5) vcan0 1ABCDEF0#DEAD");
  EXPECT_TRUE(ext.frame.is_extended());
  EXPECT_EQ(ext.frame.frame.id & kEffMask, 0x1ABCDEF0U);
  EXPECT_EQ(ext.frame.timestamp_ns, 1'500'000'000);
  EXPECT_EQ(format_log_line(ext), "(0000000001.500000) vcan0 1ABCDEF0#DEAD");
  const LogRecord rtr = parse_ok("(2.000000) vcan0 321#R4");
  EXPECT_TRUE(rtr.frame.is_remote());
  EXPECT_EQ(rtr.frame.frame.length, 4);
  EXPECT_EQ(format_log_line(rtr), "(0000000002.000000) vcan0 321#R4");
}

TEST(CandumpLog, DotSeparatedBytesAreAccepted) {
  EXPECT_EQ(parse_ok("(1.000000) vcan0 123#11.22.33").frame.frame.length, 3);
}

TEST(CandumpLog, GarbledLinesAreNamedAndTheRestIsRead) {
  const std::string text =
      "(1.000000) vcan0 123#11\n"
      "(1.000001) vcan0 12#11\n"  // 2-digit id
      "garbage\n"
      "(1.000002) vcan0 123#1122334455667788AA\n"    // 9 bytes classic
      "(1.000003) vcan0 123##51122334455667788AA\n"  // 9 bytes: not an FD length
      "(1.000004) vcan0 123#1G\n"
      "(1.000005) vcan0 800#11\n"  // standard id > 0x7FF
      "(x.000006) vcan0 123#11\n"
      "(1.000007) vcan0\n"
      "(1.000008) vcan0 123##\n"
      "(1.000009) vcan0 456#22\n";
  const LogReadResult result = read_log_text(text);
  ASSERT_EQ(result.records.size(), 2U);
  EXPECT_EQ(result.records[1].frame.frame.id, 0x456U);
  ASSERT_EQ(result.errors.size(), 9U);
  for (std::size_t i = 0; i < result.errors.size(); ++i) {
    EXPECT_EQ(result.errors[i].line_number, i + 2);
    EXPECT_NE(result.errors[i].message.find("line " + std::to_string(i + 2) + ":"),
              std::string::npos)
        << result.errors[i].message;
  }
}

TEST(CandumpLog, WriterAndReaderAgreeThroughAFile) {
  const std::string path = ::testing::TempDir() + "plantar_candump_test.log";
  LogWriter writer;
  ASSERT_TRUE(writer.open(path));
  TimedFrame classic;
  classic.frame.id = 0x105;
  classic.frame.length = 2;
  classic.frame.data[0] = 0xAB;
  classic.timestamp_ns = 42'000'123'000;
  TimedFrame fd;
  fd.frame.id = 0x141;
  fd.frame.fd = true;
  fd.frame.length = 48;
  fd.fd_flags = kFdFlagBrs | kFdFlagFdf;
  fd.frame.data[47] = 0x7E;
  ASSERT_TRUE(writer.write(classic, "vcan0"));
  ASSERT_TRUE(writer.write(fd, "vcan1"));
  writer.close();
  const LogReadResult back = read_log_file(path);
  ASSERT_TRUE(back.errors.empty());
  ASSERT_EQ(back.records.size(), 2U);
  EXPECT_EQ(back.records[0].frame.timestamp_ns, 42'000'123'000);
  EXPECT_EQ(back.records[0].frame.frame.data[0], 0xAB);
  EXPECT_EQ(back.records[1].interface_name, "vcan1");
  EXPECT_EQ(back.records[1].frame.frame.length, 48);
  EXPECT_EQ(back.records[1].frame.frame.data[47], 0x7E);
  EXPECT_EQ(read_log_file("/nonexistent/x.log").errors.size(), 1U);
}

}  // namespace
}  // namespace plantar::can
