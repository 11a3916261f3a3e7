// docs/can-tool.md's example outputs carry figures of the board and of the tool (parameter count,
// configuration blob length, field count, chunks of a transfer): each is compared here with the
// figure the codec defines, so that the doc cannot drift from the program it describes.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/can/can_params.hpp"
#include "firmware/can/config_blob.hpp"
#include "host_tools/can/tool/commands.hpp"

namespace comanip::can_tool {
namespace {

std::string doc() {
  std::ifstream f(CAN_TOOL_DOC);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Every match of `pattern` in the doc: the numbers of group 1..n, as written.
std::vector<std::vector<long>> numbers(const std::string& text, const std::string& pattern) {
  std::vector<std::vector<long>> all;
  const std::regex re(pattern);
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
    std::vector<long> row;
    for (std::size_t g = 1; g < it->size(); ++g) row.push_back(std::stol((*it)[g].str()));
    all.push_back(row);
  }
  return all;
}

TEST(CanToolDocs, StatusExampleGivesTheBoardsCounts) {
  const std::string text = doc();
  ASSERT_FALSE(text.empty()) << CAN_TOOL_DOC;
  const auto rows = numbers(text, R"((\d+) joints, (\d+) parameters .*configuration blob (\d+) bytes)");
  ASSERT_EQ(rows.size(), 1u) << "the status example of docs/can-tool.md";
  EXPECT_EQ(rows[0][0], kJoints);
  EXPECT_EQ(rows[0][1], can::param_count<kJoints>());
  EXPECT_EQ(rows[0][2], static_cast<long>(can::kConfigBlobLength));
}

TEST(CanToolDocs, LoadConfigExamplesGiveTheBlobsFigures) {
  const std::string text = doc();
  const auto check = numbers(text, R"((\d+) fields, valid alone .*; blob (\d+) bytes)");
  ASSERT_EQ(check.size(), 1u) << "the load-config --check example";
  EXPECT_EQ(check[0][0], can::config_field_count());
  EXPECT_EQ(check[0][1], static_cast<long>(can::kConfigBlobLength));
  // A transfer in 6-byte chunks: ceil(length / 6) of them; the example's one lost chunk is one
  // resend, so one more frame sent than chunks.
  const auto load = numbers(text, R"(configuration of (\d+) bytes loaded \((\d+) chunks, (\d+) sent, (\d+) resends\))");
  ASSERT_EQ(load.size(), 1u) << "the load-config example";
  EXPECT_EQ(load[0][0], static_cast<long>(can::kConfigBlobLength));
  EXPECT_EQ(load[0][1], (load[0][0] + 5) / 6);
  EXPECT_EQ(load[0][2], load[0][1] + load[0][3]);
}

TEST(CanToolDocs, MonitorsDefaultRateIsTheOneDocumented) {
  const auto rows = numbers(doc(), R"(telemetry was off; telemetry_rate = (\d+) Hz while this monitor runs)");
  ASSERT_EQ(rows.size(), 1u) << "the monitor example";
  EXPECT_EQ(rows[0][0], static_cast<long>(kMonitorRate_Hz));
}

}  // namespace
}  // namespace comanip::can_tool
