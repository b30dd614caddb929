// The trace reader: data lines and their numbers, and the bounds that make /dev/zero, a binary
// file or an unreadable stream an error naming TRACE:LINE rather than a hang or a silent end
// (issue 11: `filter --trace /dev/zero` exited 0).
#include "trace_reader.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <streambuf>

#include "beliefguard/model/diagnostic.hpp"

namespace beliefguard::cli {
namespace {

std::string error_of(std::istream& in, const std::string& name) {
  TraceReader reader(in, name);
  try {
    while (reader.next()) {
    }
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return {};
}

TEST(TraceReader, DataLinesKeepTheirNumbers) {
  std::istringstream in(
      "# ACTION OBSERVATION\nlisten hear-left\n\n0 1\n  # indented\n  a\tb  \nlast x");
  TraceReader reader(in, "t.trace");
  std::vector<TraceLine> lines;
  while (std::optional<TraceLine> line = reader.next()) lines.push_back(*line);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].line, 2);
  EXPECT_EQ(lines[0].fields, (std::vector<std::string>{"listen", "hear-left"}));
  EXPECT_EQ(lines[1].line, 4);
  EXPECT_EQ(lines[2].line, 6);
  EXPECT_EQ(lines[2].fields, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(lines[3].line, 7);  // the last line needs no newline
}

TEST(TraceReader, DevZeroIsRefusedAtItsFirstByte) {
  std::ifstream zero("/dev/zero", std::ios::binary);
  ASSERT_TRUE(zero.good());
  EXPECT_EQ(error_of(zero, "/dev/zero"),
            "/dev/zero:1:1: error: control character 0x00: a trace is text");
}

TEST(TraceReader, ALineLongerThanTheBoundIsRefused) {
  std::istringstream in("listen hear-left\n" + std::string(TraceReader::kMaxLineBytes + 1, 'x'));
  EXPECT_EQ(error_of(in, "t.trace"),
            "t.trace:2: error: line longer than 65536 bytes (a trace line is a joint action and a "
            "joint observation)");
}

// A stream whose reads fail (an I/O error, a directory) is an error, not the end of the trace.
class FailingBuffer : public std::streambuf {
 protected:
  int_type underflow() override { throw std::ios_base::failure("read error"); }
};

TEST(TraceReader, AReadErrorIsNotTheEndOfTheTrace) {
  FailingBuffer buffer;
  std::istream in(&buffer);
  EXPECT_EQ(error_of(in, "t.trace"), "t.trace:1: error: cannot read the trace");
}

TEST(TraceReader, ADirectoryCannotBeRead) {
  std::ifstream dir("/", std::ios::binary);
  if (!dir) GTEST_SKIP() << "this libstdc++ does not open a directory";
  EXPECT_EQ(error_of(dir, "/"), "/:1: error: cannot read the trace");
}

}  // namespace
}  // namespace beliefguard::cli
