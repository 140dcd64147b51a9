// The profile's per-task, per-layer counts as CSV, for spreadsheets and plotting scripts.

#include <navee/ee/profile.hpp>

#include <fmt/format.h>

#include <array>

namespace navee {

namespace {

// RFC 4180 quoting for the one free-text column (task ids come from YAML and may hold anything).
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

std::string profile_counts_csv(const Profile& p) {
  constexpr std::array kSplits{SplitSelection::Train, SplitSelection::Calibration, SplitSelection::Test,
                               SplitSelection::All};
  std::string out = "task,split,exit_layer,n,correct,accuracy,mean_true_label_prob\n";
  for (const ProfileTask& task : p.tasks)
    for (const SplitSelection split : kSplits) {
      const LayerCounts c = count_layers(p, task.id, split);
      for (int l = 1; l <= p.n_layers; ++l)
        out += fmt::format("{},{},{},{},{},{},{}\n", csv_field(task.id), split_selection_name(split), l, c.n,
                           c.correct[static_cast<size_t>(l - 1)], c.accuracy(l), c.mean_confidence(l));
    }
  return out;
}

}  // namespace navee
