// Scene-context rules from YAML: the shipped file, and errors that name the file, the line and the key.

#include "support/error_text.hpp"

#include <navee/core/error.hpp>
#include <navee/nav/scene_context.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace {

using navee::nav::EventKind;
using navee::nav::parse_scene_context_rules;

const char* kValid = R"(default_context:
  name: open_road
  min_dwell_s: 0.5
contexts:
  - name: traffic_light_zone
    events: [traffic_light]
    priority: 30
    horizon_m: 150
    horizon_s: 10
    enter_distance_m: 60
    enter_time_s: 5
    leave_distance_m: 10
    min_dwell_s: 2
  - name: crosswalk
    events: [crosswalk, stop_line]
    priority: 20
    horizon_s: 8
    enter_distance_m: 30
)";

// The message of the error parse_scene_context_rules throws for `yaml` ("" when it does not throw).
std::string rules_error(const std::string& yaml) {
  return navee::test::error_of([&] { parse_scene_context_rules(yaml, "rules.yaml"); });
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(SceneContextRules, ParsesAllKeys) {
  const auto rules = parse_scene_context_rules(kValid, "rules.yaml");
  EXPECT_EQ(rules.source, "rules.yaml");
  EXPECT_EQ(rules.default_context, "open_road");
  EXPECT_DOUBLE_EQ(rules.default_min_dwell_s, 0.5);
  ASSERT_EQ(rules.contexts.size(), 2U);
  const auto& tl = rules.contexts[0];
  EXPECT_EQ(tl.name, "traffic_light_zone");
  EXPECT_EQ(tl.events, std::vector<EventKind>{EventKind::traffic_light});
  EXPECT_EQ(tl.priority, 30);
  EXPECT_EQ(tl.horizon_m, 150.0);
  EXPECT_EQ(tl.horizon_s, 10.0);
  EXPECT_DOUBLE_EQ(tl.enter_distance_m, 60.0);
  EXPECT_EQ(tl.enter_time_s, 5.0);
  EXPECT_DOUBLE_EQ(tl.leave_distance_m, 10.0);
  EXPECT_DOUBLE_EQ(tl.min_dwell_s, 2.0);
  const auto& cw = rules.contexts[1];
  EXPECT_EQ(cw.events, (std::vector<EventKind>{EventKind::crosswalk, EventKind::stop_line}));
  EXPECT_FALSE(cw.horizon_m.has_value());
  EXPECT_DOUBLE_EQ(cw.leave_distance_m, 0.0);      // defaults
  EXPECT_DOUBLE_EQ(cw.release_margin_m, 5.0);
  EXPECT_DOUBLE_EQ(cw.min_dwell_s, 0.0);
}

TEST(SceneContextRules, ShippedFileEqualsBuiltInDefaults) {
  const auto file = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "config" /
                    "scene_contexts.yaml";
  ASSERT_TRUE(std::filesystem::exists(file)) << file;
  const auto shipped = navee::nav::load_scene_context_rules(file);
  const auto builtin = navee::nav::default_scene_context_rules();
  EXPECT_EQ(shipped.source, file.string());
  EXPECT_EQ(shipped.default_context, builtin.default_context);
  EXPECT_EQ(shipped.default_min_dwell_s, builtin.default_min_dwell_s);
  ASSERT_EQ(shipped.contexts.size(), builtin.contexts.size());
  for (size_t i = 0; i < shipped.contexts.size(); ++i) {
    const auto& a = shipped.contexts[i];
    const auto& b = builtin.contexts[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.events, b.events);
    EXPECT_EQ(a.priority, b.priority);
    EXPECT_EQ(a.horizon_m, b.horizon_m);
    EXPECT_EQ(a.horizon_s, b.horizon_s);
    EXPECT_EQ(a.enter_distance_m, b.enter_distance_m);
    EXPECT_EQ(a.enter_time_s, b.enter_time_s);
    EXPECT_EQ(a.leave_distance_m, b.leave_distance_m);
    EXPECT_EQ(a.release_margin_m, b.release_margin_m);
    EXPECT_EQ(a.min_dwell_s, b.min_dwell_s);
  }
  std::vector<std::string> names;
  for (const auto& c : builtin.contexts) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"traffic_light_zone", "crosswalk", "intersection"}));
  EXPECT_EQ(builtin.default_context, "open_road");
}

struct BadCase {
  const char* what;
  std::string yaml;
  std::vector<std::string> message_parts;  // each must appear in the error
};

TEST(SceneContextRules, ErrorsNameFileLineAndKey) {
  const std::string v = kValid;
  const std::vector<BadCase> cases{
      {"unknown key", replaced(v, "    priority: 30\n", "    priority: 30\n    prioirty: 3\n"),
       {"rules.yaml:8:", "contexts[0] (traffic_light_zone)", "unknown key 'prioirty'"}},
      {"missing key", replaced(v, "    priority: 20\n", ""),
       {"rules.yaml:", "contexts[1] (crosswalk)", "missing required key 'priority'"}},
      {"not a number", replaced(v, "enter_distance_m: 30", "enter_distance_m: near"),
       {"rules.yaml:18:", "contexts[1] (crosswalk).enter_distance_m", "expected a number >= 0, got 'near'"}},
      {"negative", replaced(v, "leave_distance_m: 10", "leave_distance_m: -1"),
       {"rules.yaml:12:", "leave_distance_m", "expected a number >= 0"}},
      {"unknown event", replaced(v, "[crosswalk, stop_line]", "[crosswalk, zebra]"),
       {"rules.yaml:15:", "contexts[1] (crosswalk).events[1]", "unknown event kind 'zebra'", "traffic_light"}},
      {"enter beyond horizon", replaced(v, "enter_distance_m: 60", "enter_distance_m: 200"),
       {"rules.yaml:10:", "enter_distance_m", "200 exceeds horizon_m 150"}},
      {"no horizon", replaced(replaced(v, "    horizon_m: 150\n", ""), "    horizon_s: 10\n", ""),
       {"contexts[0] (traffic_light_zone)", "needs a horizon"}},
      {"duplicate name", replaced(v, "name: crosswalk", "name: traffic_light_zone"),
       {"contexts[1].name", "defined twice"}},
      {"default name reused", replaced(v, "name: crosswalk", "name: open_road"), {"defined twice"}},
      {"bad name", replaced(v, "name: crosswalk", "name: Cross Walk"), {"snake_case", "'Cross Walk'"}},
      {"priority not an int", replaced(v, "priority: 20", "priority: 2.5"),
       {"contexts[1] (crosswalk).priority", "expected an integer, got '2.5'"}},
      {"empty events", replaced(v, "[traffic_light]", "[]"), {"events", "non-empty list"}},
      {"events twice", replaced(v, "[traffic_light]", "[traffic_light, traffic_light]"), {"listed twice"}},
      {"top-level typo", replaced(v, "contexts:\n", "context:\n"), {"rules.yaml:", "unknown key 'context'"}},
      {"contexts not a list", "contexts: 3\n", {"rules.yaml:1:", "contexts", "expected a list"}},
      {"invalid yaml", replaced(v, "[traffic_light]", "[traffic_light"), {"rules.yaml:", "invalid YAML"}},
      {"not a map", "- 1\n- 2\n", {"rules.yaml:1:", "expected a map"}},
  };
  for (const BadCase& c : cases) {
    const std::string message = rules_error(c.yaml);
    ASSERT_FALSE(message.empty()) << c.what << ": no error";
    for (const std::string& part : c.message_parts) {
      EXPECT_NE(message.find(part), std::string::npos) << c.what << ": '" << part << "' not in: " << message;
    }
  }
}

TEST(SceneContextRules, MissingFileNamesIt) {
  try {
    navee::nav::load_scene_context_rules("/nonexistent/rules.yaml");
    FAIL() << "expected an error";
  } catch (const navee::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rules.yaml"), std::string::npos);
  }
}

}  // namespace
