// navee's codec against an independent serializer: Foxglove's @foxglove/rosmsg2-serialization (npm).
//
// tests/ros/data/foxglove_golden.json was made once, from the cases of tests/ros/cdr_cases.hpp, by running
// the live test below with NAVEE_FOXGLOVE_WRITE_GOLDEN set (tests/ros/data/README.md):
//   npm install --prefix /tmp/npm-foxglove @foxglove/rosmsg2-serialization @foxglove/rosmsg
//   NAVEE_FOXGLOVE_WRITE_GOLDEN=$PWD/tests/ros/data/foxglove_golden.json
//     build-ros/tests/navee_test_ros --gtest_filter='FoxgloveLive.*'   (one command line)
// which writes each case's type, definition (navee's ros2msg text) and JSON value to a file, has
// tests/ros/foxglove_cdr.mjs serialize it with Foxglove's MessageWriter, and stores the value and hex bytes.
//
// Foxglove does not pad the message to a multiple of 4 bytes (rmw_cyclonedds and navee do), so navee's bytes
// must equal Foxglove's followed by zeros up to the next multiple of 4, and nothing else may differ.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <set>

#include "ros/cdr_cases.hpp"
#include "support/run_command.hpp"
#include "support/temp_dir.hpp"

namespace {

using navee::ros::test::all_cases;
using navee::ros::test::CdrCase;
using navee::ros::test::from_hex;
using navee::ros::test::to_hex;

std::filesystem::path golden_path() {
  return std::filesystem::path(NAVEE_SOURCE_DIR) / "tests" / "ros" / "data" / "foxglove_golden.json";
}

std::vector<uint8_t> padded_to_4(std::vector<uint8_t> bytes) {
  bytes.resize((bytes.size() + 3) / 4 * 4, 0);
  return bytes;
}

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    ADD_FAILURE() << "cannot read " << path;
    return nlohmann::json::object();
  }
  return nlohmann::json::parse(in);
}

// Checks one Foxglove result against its case: same value, navee's bytes = Foxglove's padded to 4, and
// navee decodes Foxglove's bytes back to the value.
void expect_agrees(const CdrCase& c, const nlohmann::json& result) {
  SCOPED_TRACE(c.name);
  EXPECT_EQ(result.at("type"), c.ros_type);
  EXPECT_EQ(result.at("autoware"), c.options.autoware.str());
  EXPECT_EQ(result.at("value"), c.json()) << "the golden file's value is not this case's value: regenerate it";
  const std::vector<uint8_t> foxglove = from_hex(result.at("hex").get<std::string>());
  const std::vector<uint8_t> navee = c.encode();
  EXPECT_EQ(to_hex(navee), to_hex(padded_to_4(foxglove)));
  EXPECT_LE(navee.size() - foxglove.size(), 3U);
  const auto [json, again] = c.decode(foxglove);
  EXPECT_EQ(json, c.json());
  EXPECT_EQ(again, navee);
}

TEST(FoxgloveGolden, NaveeWritesAndReadsFoxglovesBytes) {
  const nlohmann::json golden = read_json(golden_path());
  ASSERT_TRUE(golden.contains("cases"));
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& entry : golden.at("cases")) by_name[entry.at("name").get<std::string>()] = entry;
  std::set<std::string> types;
  for (const CdrCase& c : all_cases()) {
    const auto it = by_name.find(c.name);
    if (it == by_name.end()) {
      ADD_FAILURE() << c.name << " is not in " << golden_path() << ": regenerate it (tests/ros/data/README.md)";
      continue;
    }
    expect_agrees(c, it->second);
    by_name.erase(it);
    types.insert(c.ros_type);
  }
  for (const auto& [name, entry] : by_name) ADD_FAILURE() << "golden case " << name << " has no C++ case";
  EXPECT_EQ(types.size(), std::tuple_size_v<navee::ros::MessageTypes>) << "every message type has a golden case";
}

// The cases as foxglove_cdr.mjs reads them.
nlohmann::json cases_json(bool with_navee_bytes) {
  nlohmann::json cases = nlohmann::json::array();
  for (const CdrCase& c : all_cases()) {
    nlohmann::json entry = {{"name", c.name},
                            {"type", c.ros_type},
                            {"autoware", c.options.autoware.str()},
                            {"definition", c.definition},
                            {"value", c.json()}};
    if (with_navee_bytes) entry["decode_hex"] = to_hex(c.encode());
    cases.push_back(entry);
  }
  return cases;
}

TEST(FoxgloveLive, ScriptAgreesWithNavee) {
  const auto node = navee::test::run_program("/bin/sh", {"-c", "command -v node"}, navee::test::Stderr::Drop);
  if (node.exit_code != 0 || node.out.empty()) {
    GTEST_SKIP() << "node is not on PATH: the live comparison with @foxglove/rosmsg2-serialization is skipped "
                    "(the committed golden file is still checked by FoxgloveGolden)";
  }
  const char* npm_env = std::getenv("NAVEE_NPM_DIR");
  const std::filesystem::path npm_dir = npm_env != nullptr && *npm_env != '\0' ? npm_env : "/tmp/npm-foxglove";
  if (!std::filesystem::exists(npm_dir / "node_modules" / "@foxglove" / "rosmsg2-serialization") ||
      !std::filesystem::exists(npm_dir / "node_modules" / "@foxglove" / "rosmsg")) {
    GTEST_SKIP() << npm_dir.string() << " has no @foxglove/rosmsg2-serialization and @foxglove/rosmsg: run "
                 << "'npm install --prefix " << npm_dir.string()
                 << " @foxglove/rosmsg2-serialization @foxglove/rosmsg' (or set NAVEE_NPM_DIR) to compare live";
  }
  navee::test::TempDir dir;
  const std::filesystem::path cases_path = dir.path() / "cases.json";
  std::ofstream(cases_path) << cases_json(true).dump(1);
  const std::string script = (std::filesystem::path(NAVEE_SOURCE_DIR) / "tests" / "ros" / "foxglove_cdr.mjs").string();
  const std::string command = "NAVEE_NPM_DIR=" + navee::test::shell_quote(npm_dir.string()) + " node " +
                              navee::test::shell_quote(script) + " " + navee::test::shell_quote(cases_path.string());
  const auto run = navee::test::run_program("/bin/sh", {"-c", command}, navee::test::Stderr::Drop);
  if (run.exit_code != 0) {
    const auto again = navee::test::run_program("/bin/sh", {"-c", command});
    FAIL() << "foxglove_cdr.mjs failed (exit " << run.exit_code << "):\n" << again.out.substr(0, 4000);
  }
  nlohmann::json output = nlohmann::json::parse(run.out);
  const auto cases = all_cases();
  ASSERT_EQ(output.at("cases").size(), cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    const nlohmann::json& result = output.at("cases")[i];
    ASSERT_EQ(result.at("name"), cases[i].name);
    expect_agrees(cases[i], result);
    // Foxglove's MessageReader reads navee's bytes back to the same value.
    EXPECT_EQ(result.at("decoded"), cases[i].json()) << cases[i].name;
  }
  if (const char* out = std::getenv("NAVEE_FOXGLOVE_WRITE_GOLDEN"); out != nullptr && *out != '\0') {
    for (auto& result : output.at("cases")) result.erase("decoded");
    std::ofstream(out) << output.dump(1) << "\n";
    std::cout << "wrote " << out << "\n";
  }
}

}  // namespace
