// `navee report`: the Nav-EE report (one self-contained HTML file with inline SVG plots) and a terminal
// summary, from a profile and a selection policy.

#include "cli_util.hpp"
#include "commands.hpp"
#include "policy_options.hpp"

#include <navee/core/error.hpp>
#include <navee/ee/profile.hpp>
#include <navee/ee/report.hpp>

#include <cstdio>

namespace navee::cli {

namespace {

struct ReportArgs {
  std::string profile, out, title = "Nav-EE profile report";
  PolicyArgs policy;
};

void run_report(const ReportArgs& a, const std::string& command_line) {
  const SelectionOptions options = policy_options(a.policy);
  const Profile p = load_profile(a.profile);
  ReportInput in;
  in.profile = &p;
  in.tasks = compare_policies(p, options);
  in.options = options;
  in.title = a.title;
  in.generated_by = command_line;
  std::printf("%s", render_report_summary(in).c_str());
  if (!a.out.empty()) {
    write_text_file(a.out, render_report_html(in));
    std::fprintf(stderr, "navee report: %s\n", a.out.c_str());
  }
}

}  // namespace

void register_report(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "HTML report with plots (layer-wise accuracy, exits, latency) + summary");
  auto a = std::make_shared<ReportArgs>();
  cmd->add_option("--profile,-p", a->profile, "profile JSON (navee profile)")->required();
  cmd->add_option("--out,-o", a->out, "HTML file to write");
  cmd->add_option("--title", a->title, "report title")->capture_default_str();
  add_policy_options(cmd, a->policy);
  cmd->callback([a, cmd] {
    std::string line = "navee report";
    for (const auto& o : cmd->get_options())
      if (o->count() > 0 && !o->get_name().empty()) line += " " + o->get_name() + " " + o->as<std::string>();
    run_report(*a, line);
  });
}

}  // namespace navee::cli
