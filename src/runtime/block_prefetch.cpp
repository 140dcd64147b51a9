#include <navee/core/mapped_file.hpp>
#include <navee/runtime/block_prefetch.hpp>

#include <algorithm>

namespace navee::runtime {

BlockPrefetcher::BlockPrefetcher(std::shared_ptr<const LlamaModel> model)
    : model_(std::move(model)), known_(static_cast<size_t>(model_->n_layer()), 0), thread_([this] { worker(); }) {}

BlockPrefetcher::~BlockPrefetcher() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void BlockPrefetcher::note_used(int depth) {
  std::lock_guard lock(mutex_);
  for (int b = 0; b < std::min(depth, model_->n_layer()); ++b) known_[static_cast<size_t>(b)] = 1;
}

int BlockPrefetcher::request(int depth) {
  int scheduled = 0;
  {
    std::lock_guard lock(mutex_);
    for (int b = 0; b < std::min(depth, model_->n_layer()); ++b) {
      if (known_[static_cast<size_t>(b)] || std::find(queue_.begin(), queue_.end(), b) != queue_.end()) continue;
      queue_.push_back(b);
      ++scheduled;
    }
  }
  if (scheduled > 0) wake_.notify_all();
  return scheduled;
}

void BlockPrefetcher::wait() {
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return queue_.empty() && !busy_; });
}

int BlockPrefetcher::ready_depth() const {
  std::lock_guard lock(mutex_);
  int d = 0;
  while (d < model_->n_layer() && known_[static_cast<size_t>(d)]) ++d;
  return d;
}

std::vector<int> BlockPrefetcher::paged_blocks() const {
  std::lock_guard lock(mutex_);
  return paged_;
}

double BlockPrefetcher::block_residency(const LlamaModel& model, int block) {
  double sum = 0;
  int n = 0;
  for (const auto bytes : model.block_bytes(block)) {
    const double r = resident_fraction(bytes);
    if (r < 0) return -1;
    sum += r;
    ++n;
  }
  return n > 0 ? sum / n : 1.0;
}

void BlockPrefetcher::worker() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    if (stop_) return;
    const int b = queue_.front();
    queue_.erase(queue_.begin());
    busy_ = true;
    lock.unlock();
    // Advice for the whole block first (large reads), then a touch per page: done means in memory.
    const auto parts = model_->block_bytes(b);
    for (const auto bytes : parts) prefetch_pages(bytes);
    for (const auto bytes : parts) touch_pages(bytes);
    lock.lock();
    known_[static_cast<size_t>(b)] = 1;
    paged_.push_back(b);
    busy_ = false;
    if (queue_.empty()) done_.notify_all();
  }
}

}  // namespace navee::runtime
