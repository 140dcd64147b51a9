#include <navee/core/progress.hpp>

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <unistd.h>

namespace navee {

namespace {

bool default_visibility() {
  if (const char* env = std::getenv("NAVEE_PROGRESS")) return std::string_view(env) != "0";
  return ::isatty(STDERR_FILENO) == 1;
}

constexpr auto kRedrawInterval = std::chrono::milliseconds(100);

}  // namespace

Progress::Progress(std::string label, int64_t total, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), visible_(default_visibility()),
      start_(std::chrono::steady_clock::now()), last_draw_(start_ - kRedrawInterval) {}

Progress::~Progress() { finish(); }

void Progress::advance(int64_t n) { set(done_ + n); }

void Progress::set(int64_t done) {
  done_ = done;
  if (!visible_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < kRedrawInterval && done_ != total_) return;
  last_draw_ = now;
  draw(false);
}

void Progress::finish() {
  if (visible_ && drawn_) {
    draw(true);
    std::fputc('\n', stderr);
    std::fflush(stderr);
    drawn_ = false;
  }
}

std::string Progress::format_duration(double s) {
  if (s < 60) return fmt::format("{:.1f}s", s);
  const auto t = static_cast<int64_t>(s + 0.5);
  if (t < 3600) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
}

void Progress::draw(bool final) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done_) / elapsed : 0.0;
  std::string line;
  if (total_ > 0) {
    const double frac = static_cast<double>(done_) / static_cast<double>(total_);
    line = fmt::format("{}: {}/{} {} ({:.0f}%), {:.1f} {}/s", label_, done_, total_, unit_, 100.0 * frac, rate, unit_);
    if (!final && rate > 0 && done_ < total_)
      line += ", ETA " + format_duration(static_cast<double>(total_ - done_) / rate);
    else
      line += ", " + format_duration(elapsed);
  } else {
    line = fmt::format("{}: {} {}, {:.1f} {}/s, {}", label_, done_, unit_, rate, unit_, format_duration(elapsed));
  }
  std::fprintf(stderr, "\r\033[2K%s", line.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace navee
