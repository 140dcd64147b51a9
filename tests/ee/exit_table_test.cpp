// Exit tables: YAML round trip, every validation the loader makes (with source, line and key), entries
// made from selections, and the model check the runtime makes.

#include "support/error_text.hpp"

#include <navee/core/error.hpp>
#include <navee/ee/exit_table.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

namespace navee {
namespace {

using test::error_of;

const std::string kModelSha = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";
const std::string kMmprojSha = "fedcba9876543210fedcba9876543210fedcba9876543210fedcba9876543210";

ExitTable sample_table() {
  ExitTable t;
  t.model = {"models/llava-7b.gguf", kModelSha, "models/mmproj.gguf", kMmprojSha, "llama", "llava 1.6", 32};
  t.tasks = {{"vehicle", 14, "paper", 0, 0, 0, 0, 0.91, 0.9, 0.89, 301.2, 612.5},
             {"traffic_light_state", 20, "risk", 0.02, 0.1, 0, 0, 0.8700000000000001, 1.0 / 3.0, 0.88, 350, 612.5},
             {"pedestrian", 16, "fraction", 0, 0, 0.5, 0, 0.7, 0.71, 0.75, 1e-3, 612.5},
             {"yes", 32, "confidence", 0, 0, 0, 0.9, 0, 0.5, 0.5, 0, 0}};  // an id YAML would read as a bool
  t.contexts = {{"traffic_light_zone", {"traffic_light_state", "pedestrian"}}, {"open_road", {"vehicle"}}, {"idle", {}}};
  return t;
}

TEST(ExitTable, YamlRoundTripIsExact) {
  const ExitTable t = sample_table();
  const std::string yaml = exit_table_to_yaml(t);
  const ExitTable back = exit_table_from_yaml(yaml, "table.yaml");
  EXPECT_TRUE(back == t) << yaml;
  EXPECT_EQ(exit_table_to_yaml(back), yaml);
  EXPECT_NE(yaml.find("schema_version: 1"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("exit_layer: 14"), std::string::npos) << yaml;
}

TEST(ExitTable, SaveAndLoadFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("navee_exit_table_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "exits.yaml";
  save_exit_table(path, sample_table());
  EXPECT_TRUE(load_exit_table(path) == sample_table());
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);

  ExitTable bad = sample_table();
  bad.tasks[0].exit_layer = 40;  // what the runtime would refuse is not written
  EXPECT_NE(error_of([&] { save_exit_table(dir / "bad.yaml", bad); }).find("exit_layer: 40 is outside 1..32"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.yaml"));
  EXPECT_NE(error_of([&] { load_exit_table(dir / "missing.yaml"); }).find("missing.yaml: cannot open"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(ExitTable, HandWrittenTableWithOptionalKeysLeftOut) {
  const std::string yaml = R"(schema_version: 1
model: {path: m.gguf, sha256: )" + kModelSha + R"(, architecture: llama, n_layers: 32}
tasks:
  - {task: vehicle, exit_layer: 14, policy: paper}
  - {task: pedestrian, exit_layer: 20, policy: tolerance, epsilon: 0.02}
contexts:
  open_road: [vehicle]
)";
  const ExitTable t = exit_table_from_yaml(yaml, "hand.yaml");
  EXPECT_EQ(t.model.mmproj_sha256, "");
  EXPECT_EQ(t.entry("vehicle").exit_layer, 14);
  EXPECT_EQ(t.entry("pedestrian").epsilon, 0.02);
  EXPECT_EQ(t.entry("pedestrian").test_accuracy, 0.0);
  EXPECT_EQ(t.contexts.at("open_road"), (std::vector<std::string>{"vehicle"}));
  EXPECT_NE(error_of([&] { (void)t.entry("cyclist"); }).find("no task 'cyclist' (known: vehicle, pedestrian)"),
            std::string::npos);
}

// A valid table, one line per fact, so that each case below edits one line and the error's line is known.
std::string valid_yaml() {
  return "schema_version: 1\n"                                                  // 1
         "model:\n"                                                             // 2
         "  path: m.gguf\n"                                                     // 3
         "  sha256: " + kModelSha + "\n"                                        // 4
         "  architecture: llama\n"                                              // 5
         "  n_layers: 32\n"                                                     // 6
         "tasks:\n"                                                             // 7
         "  - {task: vehicle, exit_layer: 14, policy: paper}\n"                 // 8
         "  - {task: pedestrian, exit_layer: 20, policy: risk, delta: 0.1}\n"   // 9
         "contexts:\n"                                                          // 10
         "  open_road: [vehicle, pedestrian]\n";                                // 11
}

std::string replace_line(const std::string& text, int line, const std::string& replacement) {
  std::string out;
  size_t start = 0;
  for (int i = 1; start < text.size(); ++i) {
    const size_t end = text.find('\n', start);
    out += (i == line ? replacement : text.substr(start, end - start)) + "\n";
    start = end + 1;
  }
  return out;
}

TEST(ExitTable, EveryValidationNamesSourceLineAndKey) {
  ASSERT_EQ(exit_table_from_yaml(valid_yaml(), "ok.yaml").tasks.size(), 2u);
  struct Case {
    int line;
    std::string replacement, expected;
  };
  const std::vector<Case> cases = {
      {1, "schema_version: 2", "bad.yaml:1: schema_version: 2 is not supported"},
      {1, "schema_version: one", "bad.yaml:1: schema_version: expected an integer, found 'one'"},
      {1, "", "bad.yaml:2: top level: missing key 'schema_version'"},
      {4, "  sha256: abc", "bad.yaml:4: model.sha256: 'abc' is not a sha256"},
      {4, "  sha: " + kModelSha, "bad.yaml:4: model: unknown key 'sha'"},
      {5, "", "bad.yaml:3: model: missing key 'architecture'"},
      {6, "  n_layers: 0", "bad.yaml:6: model.n_layers: 0 is outside 1.."},
      {7, "task:", "unknown key 'task'"},
      {8, "  - {task: vehicle, exit_layer: 33, policy: paper}", "bad.yaml:8: exit_layer: 33 is outside 1..32"},
      {8, "  - {task: vehicle, exit_layer: 0, policy: paper}", "bad.yaml:8: exit_layer: 0 is outside 1..32"},
      {8, "  - {task: vehicle, exit_layer: 1.5, policy: paper}", "bad.yaml:8: exit_layer: expected an integer, found '1.5'"},
      {8, "  - {task: vehicle, exit_layer: 14}", "bad.yaml:8: tasks[]: missing key 'policy'"},
      {8, "  - {task: vehicle, exit_layer: 14, policy: greedy}", "bad.yaml:8: policy: unknown policy 'greedy'"},
      {8, "  - {task: vehicle, exit_layer: 14, policy: paper, speed: 3}", "bad.yaml:8: tasks[]: unknown key 'speed'"},
      {8, "  - {task: vehicle, exit_layer: 14, policy: paper, test_accuracy: 1.2}", "bad.yaml:8: test_accuracy: 1.2 is outside 0..1"},
      {8, "  - {task: vehicle, exit_layer: 14, policy: paper, expected_latency_ms: -4}", "bad.yaml:8: expected_latency_ms: -4 is outside"},
      {8, "  - {task: vehicle, exit_layer: 14, policy: paper, epsilon: .nan}", "bad.yaml:8: epsilon: expected a number, found '.nan'"},
      {8, "  - {task: vehicle, exit_layer: 14, policy: paper, exit_layer: 3}", "bad.yaml:8: tasks[]: key 'exit_layer' given twice"},
      {9, "  - {task: vehicle, exit_layer: 20, policy: risk}", "bad.yaml:9: task: task 'vehicle' listed twice"},
      {11, "  open_road: [vehicle, cyclist]", "bad.yaml:11: contexts.open_road: task 'cyclist' is not in the table's tasks"},
      {11, "  open_road: [vehicle, vehicle]", "bad.yaml:11: contexts.open_road: task 'vehicle' listed twice"},
      {11, "  open_road: vehicle", "bad.yaml:11: contexts.open_road: expected a list of task ids"},
      {11, "  - open_road", "bad.yaml:11: contexts: expected a mapping"},
      {3, "  path: [m.gguf", "bad.yaml:"},  // not YAML at all
  };
  for (const Case& c : cases) {
    const std::string e = error_of([&] { exit_table_from_yaml(replace_line(valid_yaml(), c.line, c.replacement), "bad.yaml"); });
    EXPECT_NE(e.find(c.expected), std::string::npos) << "line " << c.line << " -> '" << c.replacement << "': " << e;
  }
}

TEST(ExitTable, DuplicateContextAndNonMappingTopLevel) {
  const std::string twice = valid_yaml() + "  open_road: [vehicle]\n";
  EXPECT_NE(error_of([&] { exit_table_from_yaml(twice, "d.yaml"); }).find("d.yaml:12: contexts.open_road: context listed twice"),
            std::string::npos);
  EXPECT_NE(error_of([] { exit_table_from_yaml("- 1\n- 2\n", "list.yaml"); }).find("list.yaml:1: top level: expected a mapping"),
            std::string::npos);
  EXPECT_NE(error_of([] { exit_table_from_yaml("", "empty.yaml"); }).find("empty.yaml"), std::string::npos);
  const std::string tasks_not_a_list = replace_line(replace_line(valid_yaml(), 8, "  vehicle: 14"), 9, "  pedestrian: 20");
  EXPECT_NE(error_of([&] { exit_table_from_yaml(tasks_not_a_list, "m.yaml"); }).find("m.yaml:8: tasks: expected a list"),
            std::string::npos);
}

TEST(ExitTable, EntryFromASelection) {
  SelectionResult r;
  r.task = "vehicle";
  r.policy = SelectionPolicy::Risk;
  r.exit_layer = 14;
  r.select_accuracy = 0.9;
  r.test_accuracy = 0.88;
  r.full_test_accuracy = 0.89;
  r.expected_latency_ms = 300;
  r.full_latency_ms = 600;
  SelectionOptions o;
  o.policy = SelectionPolicy::Risk;
  o.epsilon = 0.03;
  o.delta = 0.05;
  o.fraction = 0.7;
  const ExitTableEntry e = make_exit_table_entry(r, o);
  EXPECT_EQ(e, (ExitTableEntry{"vehicle", 14, "risk", 0.03, 0.05, 0, 0, 0.9, 0.88, 0.89, 300, 600}));
  r.policy = SelectionPolicy::Fraction;
  const ExitTableEntry f = make_exit_table_entry(r, o);
  EXPECT_EQ(f.policy, "fraction");
  EXPECT_EQ(f.fraction, 0.7);
  EXPECT_EQ(f.epsilon, 0.0);  // only the parameters the policy read
}

TEST(ExitTable, ModelMustMatchTheLoadedFiles) {
  const ExitTable t = sample_table();
  ModelIdentity loaded = t.model;
  loaded.model_path = "/elsewhere/llava.gguf";  // the same file at another path is fine
  EXPECT_NO_THROW(check_exit_table_matches(t, loaded));
  loaded.model_sha256 = kMmprojSha;
  std::string e = error_of([&] { check_exit_table_matches(t, loaded); });
  EXPECT_NE(e.find(kModelSha), std::string::npos) << e;
  EXPECT_NE(e.find(kMmprojSha), std::string::npos) << e;

  loaded = t.model;
  loaded.mmproj_sha256.clear();
  e = error_of([&] { check_exit_table_matches(t, loaded); });
  EXPECT_NE(e.find("mmproj"), std::string::npos) << e;

  loaded = t.model;
  loaded.n_layers = 24;
  e = error_of([&] { check_exit_table_matches(t, loaded); });
  EXPECT_NE(e.find("32 layers"), std::string::npos) << e;
  EXPECT_NE(e.find("has 24"), std::string::npos) << e;

  loaded = t.model;
  loaded.model_sha256.clear();
  EXPECT_NE(error_of([&] { check_exit_table_matches(t, loaded); }).find("(not computed)"), std::string::npos);
}

}  // namespace
}  // namespace navee
