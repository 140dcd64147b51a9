// SceneContextTracker: hysteresis against flicker, minimum dwell, priorities, the context ahead.

#include <navee/core/error.hpp>
#include <navee/nav/scene_context.hpp>

#include <gtest/gtest.h>

#include <vector>

namespace {

using navee::nav::ContextRule;
using navee::nav::EventKind;
using navee::nav::RouteEvent;
using navee::nav::SceneContextRules;
using navee::nav::SceneContextTracker;

ContextRule light_rule() {
  ContextRule r;
  r.name = "traffic_light_zone";
  r.events = {EventKind::traffic_light};
  r.priority = 30;
  r.horizon_m = 150.0;
  r.enter_distance_m = 50.0;
  r.leave_distance_m = 10.0;
  r.release_margin_m = 5.0;
  return r;
}

ContextRule crosswalk_rule() {
  ContextRule r;
  r.name = "crosswalk";
  r.events = {EventKind::crosswalk};
  r.priority = 20;
  r.horizon_m = 80.0;
  r.enter_distance_m = 20.0;
  r.leave_distance_m = 5.0;
  return r;
}

SceneContextRules rules_of(std::vector<ContextRule> contexts) {
  SceneContextRules rules;
  rules.contexts = std::move(contexts);
  return rules;
}

RouteEvent event_at(EventKind kind, double arc, int64_t id) {
  RouteEvent e;
  e.kind = kind;
  e.arc_position_m = arc;
  e.element_id = id;
  e.lanelet_id = 1;
  return e;
}

// Distances to the light oscillating +-1.5 m around the enter distance (50 m), as a noisy pose would.
std::vector<double> oscillating_arcs() {
  std::vector<double> arcs;
  for (int i = 0; i < 40; ++i) arcs.push_back(100.0 - 50.0 + ((i % 2 == 0) ? -1.5 : 1.5));
  return arcs;
}

TEST(SceneContextHysteresis, OscillationAroundEnterDistanceDoesNotFlicker) {
  SceneContextTracker tracker(rules_of({light_rule()}));
  const std::vector<RouteEvent> events{event_at(EventKind::traffic_light, 100.0, 7)};
  double t = 0.0;
  for (double arc : oscillating_arcs()) tracker.update(t += 0.1, arc, 0.0, events);
  // The first pose is 51.5 m before the light (open_road), the second 48.5 m (entry); then no change.
  ASSERT_EQ(tracker.timeline().size(), 2U);
  EXPECT_EQ(tracker.timeline()[0].to, "open_road");
  EXPECT_EQ(tracker.timeline()[1].to, "traffic_light_zone");
  EXPECT_EQ(tracker.state().current, "traffic_light_zone");
  ASSERT_TRUE(tracker.state().cause.has_value());
  EXPECT_EQ(tracker.state().cause->element_id, 7);
}

TEST(SceneContextHysteresis, WithoutAReleaseBandTheSameSequenceFlickers) {
  // Control for the test above: with no band beyond the enter distance the jitter shows through, which
  // proves the sequence does probe the hysteresis.
  ContextRule r = light_rule();
  r.horizon_m = 50.0;
  r.release_margin_m = 0.0;
  SceneContextTracker tracker(rules_of({r}));
  const std::vector<RouteEvent> events{event_at(EventKind::traffic_light, 100.0, 7)};
  double t = 0.0;
  for (double arc : oscillating_arcs()) tracker.update(t += 0.1, arc, 0.0, events);
  EXPECT_GT(tracker.timeline().size(), 10U);
}

TEST(SceneContextHysteresis, StaysUntilLeaveDistancePassed) {
  SceneContextTracker tracker(rules_of({light_rule()}));
  const std::vector<RouteEvent> events{event_at(EventKind::traffic_light, 100.0, 7)};
  double t = 0.0;
  std::vector<std::pair<double, std::string>> seen;
  for (double arc = 0.0; arc <= 130.0; arc += 1.0) {
    const auto& s = tracker.update(t += 0.1, arc, 10.0, events);
    if (s.changed) seen.emplace_back(arc, s.current);
  }
  ASSERT_EQ(seen.size(), 3U);
  EXPECT_EQ(seen[0], std::make_pair(0.0, std::string("open_road")));
  EXPECT_EQ(seen[1], std::make_pair(50.0, std::string("traffic_light_zone")));   // 50 m before
  EXPECT_EQ(seen[2], std::make_pair(111.0, std::string("open_road")));           // first pose > 10 m past
}

TEST(SceneContextHysteresis, MinimumDwellIsRespected) {
  ContextRule r = crosswalk_rule();
  r.enter_distance_m = 2.0;
  r.leave_distance_m = 0.0;
  r.min_dwell_s = 3.0;
  SceneContextRules rules = rules_of({r});
  rules.default_min_dwell_s = 0.0;
  SceneContextTracker tracker(rules);
  const std::vector<RouteEvent> events{event_at(EventKind::crosswalk, 10.0, 3)};
  // 1 m per 0.1 s: the crosswalk is engaged for only 0.3 s (8..10 m) but must stay current for 3 s.
  double t = 0.0;
  for (int i = 0; i <= 60; ++i) tracker.update(t = 0.1 * i, 1.0 * i, 10.0, events);
  const auto& tl = tracker.timeline();
  ASSERT_EQ(tl.size(), 3U);
  EXPECT_EQ(tl[1].to, "crosswalk");
  EXPECT_NEAR(tl[1].arc_position_m, 8.0, 1e-9);
  EXPECT_EQ(tl[2].to, "open_road");
  EXPECT_GE(tl[2].t_s - tl[1].t_s, 3.0 - 1e-9);
  EXPECT_LT(tl[2].t_s - tl[1].t_s, 3.0 + 0.1 + 1e-9);  // and released at the first pose after the dwell
}

TEST(SceneContextHysteresis, DefaultContextDwellDelaysEntry) {
  SceneContextRules rules = rules_of({light_rule()});
  rules.default_min_dwell_s = 5.0;
  SceneContextTracker tracker(rules);
  const std::vector<RouteEvent> events{event_at(EventKind::traffic_light, 60.0, 7)};
  tracker.update(0.0, 0.0, 10.0, events);   // open_road from t=0
  tracker.update(1.0, 20.0, 10.0, events);  // light engaged (40 m) but open_road must dwell 5 s
  EXPECT_EQ(tracker.state().current, "open_road");
  tracker.update(5.0, 30.0, 10.0, events);
  EXPECT_EQ(tracker.state().current, "traffic_light_zone");
}

TEST(SceneContextHysteresis, HigherPriorityWinsAndNextIsAnnounced) {
  SceneContextTracker tracker(rules_of({crosswalk_rule(), light_rule()}));
  const std::vector<RouteEvent> events{event_at(EventKind::crosswalk, 40.0, 3),
                                       event_at(EventKind::traffic_light, 70.0, 7)};
  const auto& s0 = tracker.update(0.0, 0.0, 10.0, events);
  EXPECT_EQ(s0.current, "open_road");
  ASSERT_TRUE(s0.next.has_value());
  EXPECT_EQ(s0.next->context, "traffic_light_zone");  // enters at 20 m, the crosswalk only at 20 m too:
  EXPECT_NEAR(s0.next->distance_m, 20.0, 1e-9);       // a tie goes to the higher priority
  EXPECT_NEAR(s0.next->event_distance_m, 70.0, 1e-9);
  ASSERT_TRUE(s0.next->time_to_arrival_s.has_value());
  EXPECT_NEAR(*s0.next->time_to_arrival_s, 2.0, 1e-9);

  const auto& s1 = tracker.update(1.0, 25.0, 10.0, events);  // both engaged: light 45 m, crosswalk 15 m
  EXPECT_EQ(s1.current, "traffic_light_zone");
  EXPECT_FALSE(s1.next.has_value());
}

TEST(SceneContextHysteresis, StandstillHasNoTimeToArrival) {
  SceneContextTracker tracker(rules_of({light_rule()}));
  const std::vector<RouteEvent> events{event_at(EventKind::traffic_light, 120.0, 7)};
  const auto& s = tracker.update(0.0, 0.0, 0.0, events);
  ASSERT_TRUE(s.next.has_value());
  EXPECT_NEAR(s.next->distance_m, 70.0, 1e-9);
  EXPECT_FALSE(s.next->time_to_arrival_s.has_value());
}

TEST(SceneContextHysteresis, EnterTimeScalesWithSpeed) {
  ContextRule r = light_rule();
  r.enter_time_s = 6.0;
  SceneContextTracker tracker(rules_of({r}));
  const std::vector<RouteEvent> events{event_at(EventKind::traffic_light, 100.0, 7)};
  // At 15 m/s the enter reach is 90 m, beyond the 50 m enter distance.
  EXPECT_EQ(tracker.update(0.0, 15.0, 15.0, events).current, "traffic_light_zone");
}

TEST(SceneContextHysteresis, TimeGoingBackwardIsAnError) {
  SceneContextTracker tracker(rules_of({light_rule()}));
  const std::vector<RouteEvent> events;
  tracker.update(2.0, 0.0, 1.0, events);
  EXPECT_THROW(tracker.update(1.0, 1.0, 1.0, events), navee::Error);
}

}  // namespace
