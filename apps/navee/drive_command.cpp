// `navee drive`: a recorded drive (map, route, trajectory, camera frames) through the online runtime.
// Writes DIR/frames.jsonl (one result per frame, time order) and DIR/report.html, prints the context
// switches with the exit layers used as they happen, and a summary per context against full depth.

#include "commands.hpp"
#include "nav_commands.hpp"
#include "session_util.hpp"

#include <navee/core/atomic_file.hpp>
#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/ee/exit_table.hpp>
#include <navee/ee/model_identity.hpp>
#include <navee/nav/route_io.hpp>
#include <navee/nav/trajectory.hpp>
#include <navee/runtime/drive.hpp>
#include <navee/runtime/drive_io.hpp>
#include <navee/runtime/drive_report.hpp>

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>

namespace navee::cli {
namespace {

constexpr const char* kDefaultFallbacks = "config/fallbacks.yaml";

struct DriveArgs {
  MapOptions map;
  std::string route, trajectory, frames, exit_table, model, mmproj, out;
  std::string rules, fallbacks = kDefaultFallbacks, tasks = "config/tasks";
  std::string template_name = "vicuna", numerics = "exact";
  int threads = 0;
  bool realtime = false, no_baseline = false, no_preswitch = false, fallbacks_given = false;
  double deadline_ms = 0;
};

runtime::FallbackConfig fallback_config(const DriveArgs& a) {
  // The shipped file is the default; run outside the repository, the built-in defaults apply.
  if (!a.fallbacks_given && !std::filesystem::exists(a.fallbacks)) {
    std::fprintf(stderr, "navee drive: %s not found: built-in fallback defaults (--fallbacks FILE)\n", a.fallbacks.c_str());
    return {};
  }
  return runtime::load_fallback_config(a.fallbacks);
}

std::optional<ExitTable> conservative(const runtime::StaleAction& action, const ModelIdentity& id) {
  if (action.kind != runtime::StaleAction::Kind::Table) return std::nullopt;
  ExitTable t = load_exit_table(action.table);
  check_exit_table_matches(t, id);
  return t;
}

std::string plan_text(const runtime::FrameResult& r) {
  std::string s;
  for (const auto& t : r.tasks) {
    s += t.exit_layer > 0 ? fmt::format("{}{}@{}", s.empty() ? "" : " ", t.task, t.exit_layer)
                          : fmt::format("{}{}(skipped)", s.empty() ? "" : " ", t.task);
    if (!t.fallback.empty()) s += fmt::format("[{}]", t.fallback);
  }
  return s.empty() ? "(no tasks)" : s;
}

void run_drive(const DriveArgs& a) {
  const Numerics numerics = parse_numerics(a.numerics);
  const auto template_kind = prompt_template_from_name(a.template_name);
  if (!template_kind) fail("--template '{}': expected vicuna, mistral or raw", a.template_name);
  if (a.deadline_ms < 0) fail("--deadline-ms {} must be >= 0", a.deadline_ms);
  const nav::SceneContextRules rules =
      a.rules.empty() ? nav::default_scene_context_rules() : nav::load_scene_context_rules(a.rules);
  const runtime::FallbackConfig fallbacks = fallback_config(a);
  const std::filesystem::path task_paths[] = {a.tasks};
  std::vector<TaskDefinition> tasks = load_tasks(task_paths);
  const ExitTable table = load_exit_table(a.exit_table);
  const auto points = nav::load_trajectory_csv(a.trajectory);
  const auto frames = runtime::load_frames_csv(a.frames);
  // Every image must be there before hours of replay start (an unreadable one is dropped, not fatal).
  for (const auto& f : frames)
    if (!std::filesystem::is_regular_file(f.image))
      fail("{}: frame {} (t={} s): image {} not found", a.frames, f.index, f.t_s, f.image.string());
  const nav::RouteFile route = nav::load_route_json(a.route);
  const nav::LaneletMap map = load_map(a.map);

  auto model = LlamaModel::load(a.model);
  auto clip = ClipVisionModel::load(a.mmproj);
  const ModelIdentity identity = identify_model_files(a.model, *model, a.mmproj);
  check_exit_table_matches(table, identity);
  std::vector<std::string> known;
  for (const auto& t : tasks) known.push_back(t.id);
  runtime::ExitPlanner planner(table, fallbacks, model->n_layer(), known, conservative(fallbacks.stale_pose, identity),
                               conservative(fallbacks.stale_route, identity));

  runtime::MultiTaskOptions mo;
  mo.prompt_template = *template_kind;
  mo.n_threads = a.threads;
  mo.numerics = numerics;
  mo.confidence_tau = fallbacks.confidence_tau;
  mo.escalation_step = fallbacks.escalation_step;
  auto runner = std::make_unique<runtime::MultiTaskRunner>(model, clip, std::move(tasks), mo);
  runtime::NavigationTracker navigation(map, rules);
  runtime::RuntimeOptions ro;
  ro.preswitch = !a.no_preswitch;
  runtime::NavEeRuntime rt(std::move(runner), std::move(planner), navigation, ro);

  std::fprintf(stderr, "navee drive: %zu frames, %zu poses, route of %zu lanelets; model %s (%d blocks)%s\n",
               frames.size(), points.size(), route.lanelets.size(), a.model.c_str(), model->n_layer(),
               a.realtime ? "; realtime" : "");
  runtime::DriveInput input{route.lanelets, points, frames};
  runtime::DriveOptions o;
  o.realtime = a.realtime;
  o.deadline_ms = a.deadline_ms;
  o.full_depth_baseline = false;  // measured below, with its own progress line
  runtime::DriveOutput out;
  {
    Progress progress("drive", static_cast<int64_t>(frames.size()), "frames");
    o.progress = &progress;
    out = runtime::replay_drive(rt, input, o);
  }
  if (!a.no_baseline) {
    Progress progress("full-depth baseline", static_cast<int64_t>(frames.size()), "frames");
    runtime::measure_full_depth(rt, input, out.frames, &progress);
  }

  const std::filesystem::path dir = a.out;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) fail("{}: cannot create output directory: {}", dir.string(), ec.message());
  std::string lines;
  for (const auto& r : out.frames) lines += runtime::frame_result_json(r) + "\n";
  write_text_file_atomically(dir / "frames.jsonl", lines);

  // The switches as the runtime saw them: the first frame under each new context, with its exits.
  std::printf("context switches (frame time -> context: task@exit[fallback] ...):\n");
  std::string last;
  for (const auto& r : out.frames) {
    if (r.dropped || r.context == last) continue;
    last = r.context;
    std::printf("  t = %6.2f s  %-20s %s\n", r.t_s, r.context.c_str(), plan_text(r).c_str());
  }
  const runtime::DriveSummary summary = runtime::summarize_drive(out.frames, rt.n_layers());
  std::printf("\n%s", runtime::drive_summary_text(summary).c_str());
  if (a.realtime) std::printf("input queue: capacity %d, largest %zu\n", rt.planner().config().queue_capacity, out.max_queue);
  const auto paged = rt.prefetcher().paged_blocks();
  if (!paged.empty()) {
    std::string list;
    for (int b : paged) list += fmt::format("{}{}", list.empty() ? "" : ",", b);
    std::printf("pre-switching paged in blocks %s ahead of the contexts that needed them\n", list.c_str());
  }

  const nav::RouteLookahead lookahead(map, route.lanelets);
  const nav::ReplayResult replay = nav::replay_trajectory(lookahead, points, rules);
  runtime::DriveReportInput ri;
  ri.frames = out.frames;
  ri.map = &map;
  ri.lookahead = &lookahead;
  ri.replay = &replay;
  ri.rules = &rules;
  ri.n_layers = rt.n_layers();
  ri.title = fmt::format("navee drive - {}", std::filesystem::path(a.frames).filename().string());
  ri.sources = {{"map", a.map.map},       {"route", a.route},   {"trajectory", a.trajectory}, {"frames", a.frames},
                {"exit table", a.exit_table}, {"model", a.model}, {"mmproj", a.mmproj},
                {"fallbacks", fallbacks.source}, {"rules", rules.source}};
  write_text_file_atomically(dir / "report.html", runtime::drive_report_html(ri));
  std::printf("\nframes: %s   report: %s\n", (dir / "frames.jsonl").string().c_str(), (dir / "report.html").string().c_str());
}

}  // namespace

void register_drive(CLI::App& app) {
  auto a = std::make_shared<DriveArgs>();
  CLI::App* cmd = app.add_subcommand("drive", "replay a drive through the online Nav-EE runtime (context -> tasks -> exits)");
  add_map_options(*cmd, a->map);
  cmd->add_option("--route", a->route, "route JSON (navee nav route)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--trajectory", a->trajectory, "poses CSV t,x,y,yaw[,speed] (the format nav replay reads)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--frames", a->frames, "camera frames CSV t,image[,camera[,rois]] (paths relative to the CSV)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--exit-table", a->exit_table, "exit table from navee select (its contexts map)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--model,-m", a->model, "text model GGUF (the table's)")->required();
  cmd->add_option("--mmproj", a->mmproj, "mmproj GGUF (the table's)")->required();
  cmd->add_option("--out,-o", a->out, "output directory: frames.jsonl, report.html")->required();
  cmd->add_option("--rules", a->rules, "scene-context rules YAML (default: the shipped config/scene_contexts.yaml)")
      ->check(CLI::ExistingFile);
  auto* fb = cmd->add_option("--fallbacks", a->fallbacks, "safety fallbacks YAML")->capture_default_str();
  cmd->add_option("--tasks", a->tasks, "task definitions: YAML file or folder")->capture_default_str();
  cmd->add_option("--threads,-t", a->threads, "worker threads (0: all cores)");
  cmd->add_flag("--realtime", a->realtime, "pace inputs by their timestamps; frames queue, drop and run late as live");
  cmd->add_option("--deadline-ms", a->deadline_ms, "per-frame deadline (default: the fallbacks' deadline.deadline_ms)");
  cmd->add_option("--template", a->template_name, "vicuna | mistral | raw")->capture_default_str();
  cmd->add_option("--numerics", a->numerics, kNumericsHelp);
  cmd->add_flag("--no-baseline", a->no_baseline, "skip the full-depth pass over the same frames");
  cmd->add_flag("--no-preswitch", a->no_preswitch, "do not page in the next context's blocks ahead of time");
  cmd->callback([a, fb] {
    a->fallbacks_given = fb->count() > 0;
    run_drive(*a);
  });
}

}  // namespace navee::cli
