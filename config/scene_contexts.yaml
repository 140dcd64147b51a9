# Scene-context rules for navee's navigation lookahead (navee nav replay --rules, the runtime scheduler).
#
# A scene context names what the vehicle is about to deal with; the runtime picks the VLM tasks and their
# exit layers by it. Contexts are triggered by route events found on the Lanelet2 map along the route:
#   traffic_light       the stop line of a traffic_light regulatory element on a route lanelet
#   crosswalk           where the route centerline enters a crosswalk (lanelet area or crosswalk element)
#   intersection        start of a route lanelet with turn_direction or under a right_of_way element
#   stop_line           a stop sign's / road marking's stop line that the route crosses
#   speed_limit_change  start of a route lanelet whose speed limit differs from the previous one
#   end_of_route        the end of the route
#
# Distances are metres along the route; times are seconds at the current speed. Where a band is given in
# both, the larger reach wins (look at least this far AND at least this long ahead).
#
# Hysteresis, so that contexts do not flicker:
#   - a context becomes current when one of its events is within its enter reach
#     (max(enter_distance_m, enter_time_s * speed));
#   - it stays engaged until the vehicle is leave_distance_m past that event, or until the event is farther
#     ahead than the release reach (max(horizon reach, enter reach + release_margin_m)) — e.g. after a
#     jump back of the pose; a pose jittering around the enter distance therefore keeps the context;
#   - a current context is kept for at least its min_dwell_s, even if a higher-priority one engages.
# When several contexts are engaged the one with the highest priority is current (on ties: the one listed
# first). With none engaged the default context is current.
#
# Every key below is checked on load: unknown keys, missing required keys, negative numbers, an enter
# distance beyond the horizon and unknown event kinds are errors that name this file, the line and the key.

# The values below suit urban driving at up to ~50 km/h: at 30 km/h (8.3 m/s) 40 m is ~5 s of lead time
# for switching the VLM to the traffic-light task.

default_context:
  name: open_road      # [string, default open_road] context when no rule is engaged
  min_dwell_s: 1.0     # [s >= 0, default 0] minimum time open_road stays current once entered

contexts:
  - name: traffic_light_zone   # [string, required] snake_case, unique
    events: [traffic_light]    # [list, required] event kinds that engage this context
    priority: 30               # [int, required] higher wins; traffic-light state is the most urgent task
    horizon_m: 120.0           # [m >= 0] announced as "next" within this distance ...
    horizon_s: 10.0            # [s >= 0] ... or this time at the current speed (one of the two required)
    enter_distance_m: 40.0     # [m >= 0, required, <= horizon_m] becomes current this far before the stop line
    enter_time_s: 4.0          # [s >= 0, optional, <= horizon_s] ... or this long before it at the current speed
    leave_distance_m: 10.0     # [m >= 0, default 0] kept until this far past the stop line (inside the junction)
    release_margin_m: 5.0      # [m >= 0, default 5] extra band beyond the enter reach before an event ahead is let go
    min_dwell_s: 2.0           # [s >= 0, default 0] minimum time current once entered

  - name: crosswalk
    events: [crosswalk]
    priority: 20               # pedestrians on a crosswalk matter more than the junction's geometry
    horizon_m: 80.0
    horizon_s: 8.0
    enter_distance_m: 25.0
    enter_time_s: 3.0
    leave_distance_m: 8.0      # the event sits where the route enters the crosswalk; this covers its width
    release_margin_m: 5.0
    min_dwell_s: 1.5

  - name: intersection
    events: [intersection, stop_line]
    priority: 10
    horizon_m: 80.0
    horizon_s: 8.0
    enter_distance_m: 20.0
    enter_time_s: 2.5
    leave_distance_m: 25.0     # the event sits at the start of the junction lanelet; this covers its length
    release_margin_m: 5.0
    min_dwell_s: 1.5
