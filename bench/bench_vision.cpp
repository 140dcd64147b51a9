// Vision benchmark (issue: LLaVA vision, item 8): a random-weight mmproj of CLIP ViT-L/336's shape (width
// 1024, 23 stored blocks, 16 heads, n_ff 4096, projector to 4096, F16), ms per 336x336 tile and per
// LLaVA-1.6 frame (5 tiles: base + 2x2 grid), with 2 threads by default.
//
//   bench_vision [--models-dir DIR] [--threads N] [--repeats N]

#include <navee/core/error.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/random_clip.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

double median_ms(const navee::ClipVisionModel& clip, const std::vector<float>& pixels, int64_t n_tiles,
                 navee::ThreadPool& pool, int repeats) {
  std::vector<double> ms;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto out = clip.encode(std::span<const float>(pixels.data(), static_cast<size_t>(n_tiles * clip.tile_floats())),
                                 n_tiles, pool);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (out.empty()) std::abort();
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path dir = "bench-models";
  int threads = 2, repeats = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--models-dir") dir = argv[i + 1];
    else if (a == "--threads") threads = std::atoi(argv[i + 1]);
    else if (a == "--repeats") repeats = std::max(1, std::atoi(argv[i + 1]));
    else {
      std::fprintf(stderr, "usage: bench_vision [--models-dir DIR] [--threads N] [--repeats N]\n");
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
    const double tile = median_ms(*clip, pixels, 1, pool, repeats);
    const double frame = median_ms(*clip, pixels, 5, pool, repeats);
    std::printf("CLIP ViT-L/336 shape (width %lld, %d blocks, %d heads, n_ff %lld, projector to %lld), F16, %d threads, "
                "kernels %s, median of %d\n",
                static_cast<long long>(clip->hparams().n_embd), clip->hparams().n_layer, clip->hparams().n_head,
                static_cast<long long>(clip->hparams().n_ff), static_cast<long long>(clip->n_output_embd()), threads,
                std::string(navee::isa_name(navee::active_isa())).c_str(), repeats);
    std::printf("%-28s %10s %14s %8s\n", "", "navee ms", "llama.cpp ms", "ratio");
    std::printf("%-28s %10.0f %14.0f %7.2fx\n", "one 336x336 tile", tile, 3300.0, 3300.0 / tile);
    std::printf("%-28s %10.0f %14s %8s\n", "LLaVA-1.6 frame (5 tiles)", frame, "-", "-");
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "bench_vision: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
