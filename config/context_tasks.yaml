# Which driving tasks run in which scene context (config/scene_contexts.yaml names the contexts; the
# navigation lookahead decides which one is current). `navee select` copies this map into the exit table,
# keeping only tasks the profile has. Task ids are those of config/tasks/*.yaml.
contexts:
  traffic_light_zone: [traffic_light_state, pedestrian, vehicle]
  crosswalk: [pedestrian, cyclist]
  intersection: [vehicle, cyclist, pedestrian]
  open_road: [vehicle, animal]
