#pragma once
// Each subcommand lives in its own file and adds itself to the top-level app through one of these.
// A command's callback throws navee::Error on failure; main() prints it and exits non-zero.

#include <CLI/CLI.hpp>

namespace navee::cli {

// Inspection (engine core)
void register_info(CLI::App& app);
void register_tokenize(CLI::App& app);
void register_logits(CLI::App& app);
void register_generate(CLI::App& app);
void register_quantize(CLI::App& app);
void register_convert(CLI::App& app);  // Hugging Face DeepSeek-VL2 -> GGUF (docs/deepseek-vl2.md)
void register_bench_exits(CLI::App& app);
void register_bench(CLI::App& app);  // llama-bench's pp/tg timing on any GGUF (docs/bench.md)

// LLaVA vision
void register_embed_image(CLI::App& app);
void register_mm_logits(CLI::App& app);
void register_run(CLI::App& app);

// Navigation context (Lanelet2)
void register_nav(CLI::App& app);

// Nav-EE offline: tasks, datasets, profiling, exit selection, reports
void register_tasks(CLI::App& app);
void register_dataset(CLI::App& app);
void register_profile(CLI::App& app);
void register_select(CLI::App& app);
void register_report(CLI::App& app);

// Nav-EE online: the runtime over a recorded drive
void register_drive(CLI::App& app);
void register_autoware(CLI::App& app);  // a node beside Autoware over Cyclone DDS (docs/autoware.md)

}  // namespace navee::cli
