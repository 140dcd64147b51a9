// Vision benchmark (issue: LLaVA vision, item 8): a random-weight mmproj of CLIP ViT-L/336's shape (width
// 1024, 23 stored blocks, 16 heads, n_ff 4096, projector to 4096, F16), ms per 336x336 tile and per
// LLaVA-1.6 frame (5 tiles: base + 2x2 grid), with 2 threads by default. Besides wall time it prints the
// process's CPU time per call (user/wall near the thread count means the machine was quiet), the load
// average, and GFLOP/s of the tile's matrix products and attention (counted from the shapes).
//
//   bench_vision [--models-dir DIR] [--threads N] [--repeats N] [--frame 0|1]

#include <navee/core/error.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/random_clip.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

double cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 +
          static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e3);
}

struct Timing {
  double wall_ms = 0, cpu_ms = 0;  // medians by wall time: the run's wall and CPU time
};

Timing median_ms(const navee::ClipVisionModel& clip, const std::vector<float>& pixels, int64_t n_tiles,
                 navee::ThreadPool& pool, int repeats) {
  std::vector<Timing> runs;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    const auto out = clip.encode(std::span<const float>(pixels.data(), static_cast<size_t>(n_tiles * clip.tile_floats())),
                                 n_tiles, pool);
    runs.push_back({std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(),
                    cpu_ms() - c0});
    if (out.empty()) std::abort();
  }
  std::sort(runs.begin(), runs.end(), [](const Timing& a, const Timing& b) { return a.wall_ms < b.wall_ms; });
  return runs[runs.size() / 2];
}

// FLOPs of one tile: linear layers (patch embedding, 4 attention and 2 MLP products per block, projector)
// and attention's two products.
double tile_gflop(const navee::ClipVisionModel& clip) {
  const auto& hp = clip.hparams();
  const double e = static_cast<double>(hp.n_embd), ff = static_cast<double>(hp.n_ff);
  const double pos = static_cast<double>(hp.n_positions()), patches = static_cast<double>(hp.n_patches());
  const double blocks = hp.blocks_to_run();
  const double patch = 2 * patches * e * 3 * static_cast<double>(hp.patch_size * hp.patch_size);
  const double linear = blocks * 2 * pos * (4 * e * e + 2 * e * ff);
  const double attn = blocks * 4 * pos * pos * e;
  const double feat = e * static_cast<double>(hp.feature_layers.size());
  const double out = static_cast<double>(clip.n_output_embd());
  const double proj = 2 * patches * (feat * out + out * out);  // mm.0: feat -> out, mm.2: out -> out (LLaVA)
  return (patch + linear + attn + proj) / 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path dir = "bench-models";
  int threads = 2, repeats = 3, frame_runs = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--models-dir") dir = argv[i + 1];
    else if (a == "--threads") threads = std::atoi(argv[i + 1]);
    else if (a == "--repeats") repeats = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--frame") frame_runs = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: bench_vision [--models-dir DIR] [--threads N] [--repeats N] [--frame 0|1]\n");
      return 2;
    }
  }
  try {
    std::filesystem::create_directories(dir);
    const auto path = dir / "clip-vit-l-336-f16.gguf";
    if (!std::filesystem::exists(path)) {
      std::fprintf(stderr, "writing %s (random weights, CLIP ViT-L/336 shape, F16)...\n", path.c_str());
      navee::write_random_clip(path, navee::random_clip_preset("vit-l-336"));
    }
    const auto clip = navee::ClipVisionModel::load(path);
    navee::ThreadPool pool(threads);
    // Normalised pixels of a plausible range; the values do not change the cost.
    std::vector<float> pixels(static_cast<size_t>(5 * clip->tile_floats()));
    for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<float>(static_cast<int>(i * 2654435761u % 4001) - 2000) / 1000.0f;
    median_ms(*clip, pixels, 1, pool, 1);  // page the weights in
    double load[3] = {0, 0, 0};
    getloadavg(load, 3);
    const Timing tile = median_ms(*clip, pixels, 1, pool, repeats);
    const Timing frame = frame_runs > 0 ? median_ms(*clip, pixels, 5, pool, repeats) : Timing{};
    double load_after[3] = {0, 0, 0};
    getloadavg(load_after, 3);
    const double gflop = tile_gflop(*clip);
    std::printf("CLIP ViT-L/336 shape (width %lld, %d blocks, %d heads, n_ff %lld, projector to %lld), F16, %d threads, "
                "kernels %s, median of %d\n",
                static_cast<long long>(clip->hparams().n_embd), clip->hparams().n_layer, clip->hparams().n_head,
                static_cast<long long>(clip->hparams().n_ff), static_cast<long long>(clip->n_output_embd()), threads,
                std::string(navee::isa_name(navee::active_isa())).c_str(), repeats);
    std::printf("load average %.2f before, %.2f after; a tile is %.1f GFLOP\n", load[0], load_after[0], gflop);
    std::printf("%-28s %10s %10s %9s %9s %14s %8s\n", "", "navee ms", "cpu ms", "user/wall", "GFLOP/s", "llama.cpp ms",
                "ratio");
    std::printf("%-28s %10.0f %10.0f %9.2f %9.1f %14.0f %7.2fx\n", "one 336x336 tile", tile.wall_ms, tile.cpu_ms,
                tile.cpu_ms / tile.wall_ms, gflop / tile.wall_ms * 1e3, 3300.0, 3300.0 / tile.wall_ms);
    if (frame_runs > 0)
      std::printf("%-28s %10.0f %10.0f %9.2f %9.1f %14s %8s\n", "LLaVA-1.6 frame (5 tiles)", frame.wall_ms,
                  frame.cpu_ms, frame.cpu_ms / frame.wall_ms, 5 * gflop / frame.wall_ms * 1e3, "-", "-");
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "bench_vision: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
