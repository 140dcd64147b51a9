#pragma once
// The `navee nav` subcommand group. register_nav (nav_command.cpp) creates the group with `info` and
// `route`, then calls the registrations of the other nav subcommands declared here.

#include <navee/nav/map.hpp>

#include <CLI/CLI.hpp>

#include <string>

namespace navee::cli {

void register_nav_events(CLI::App& nav);  // nav_events_command.cpp
void register_nav_replay(CLI::App& nav);  // nav_replay_command.cpp

// The map options every nav subcommand shares: --map (required), --projector-info, --origin.
struct MapOptions {
  std::string map;
  std::string projector_info;  // Autoware map_projector_info.yaml (optional)
  std::string origin;          // "LAT,LON" UtmProjector origin for plain Lanelet2 maps (optional)
};
void add_map_options(CLI::App& command, MapOptions& options);
// Loads the map as the options say; throws navee::Error naming the file on failure.
nav::LaneletMap load_map(const MapOptions& options);

}  // namespace navee::cli
