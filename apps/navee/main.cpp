// navee: early-exit vision-language models guided by navigation context.

#include "commands.hpp"

#include <navee/core/error.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  CLI::App app{"navee: early-exit VLM inference guided by navigation context"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "navee 0.1.0");

  navee::cli::register_info(app);
  navee::cli::register_tokenize(app);
  navee::cli::register_logits(app);
  navee::cli::register_generate(app);
  navee::cli::register_quantize(app);
  navee::cli::register_convert(app);
  navee::cli::register_embed_image(app);
  navee::cli::register_mm_logits(app);
  navee::cli::register_run(app);
  navee::cli::register_bench_exits(app);
  navee::cli::register_bench(app);
  navee::cli::register_nav(app);
  navee::cli::register_tasks(app);
  navee::cli::register_dataset(app);
  navee::cli::register_profile(app);
  navee::cli::register_select(app);
  navee::cli::register_report(app);
  navee::cli::register_drive(app);
  navee::cli::register_autoware(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "navee: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "navee: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
