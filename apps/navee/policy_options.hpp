#pragma once
// The selection-policy flags shared by `navee select` and `navee report`.

#include <navee/ee/selection.hpp>

#include <CLI/CLI.hpp>

#include <string>

namespace navee::cli {

struct PolicyArgs {
  std::string policy = "paper";
  SelectionOptions options;
};

void add_policy_options(CLI::App* cmd, PolicyArgs& a);
// Validates the flags (policy name, 0 <= epsilon < 1, 0 < delta < 1, 0 < fraction <= 1, 0 < tau <= 1).
SelectionOptions policy_options(const PolicyArgs& a);

}  // namespace navee::cli
