#pragma once
// Progress for long work: count, rate and ETA on one rewritten line when stderr is a terminal; silent
// in pipes and logs (where a final summary line is the caller's business).

#include <chrono>
#include <cstdint>
#include <string>

namespace navee {

class Progress {
 public:
  // `total` 0 means unknown (no ETA). `unit` names what is counted ("tensors", "samples").
  Progress(std::string label, int64_t total, std::string unit);
  ~Progress();  // ends the line if one was drawn
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(int64_t n = 1);
  void set(int64_t done);
  void finish();
  bool visible() const { return visible_; }
  // Forces drawing on or off (tests; NAVEE_PROGRESS=0/1 in the environment does the same).
  void set_visible(bool v) { visible_ = v; }

  // "1m05s", "3.2s", "2h01m".
  static std::string format_duration(double seconds);

 private:
  void draw(bool final);
  std::string label_, unit_;
  int64_t total_, done_ = 0;
  bool visible_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace navee
