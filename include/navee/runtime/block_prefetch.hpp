#pragma once
// Pre-switching: page in decoder blocks before the scene that needs them arrives. Weights are mmap'd and
// read lazily (a block is read from disk the first time a forward pass runs it), so the first frame after
// a switch to a deeper exit would stall on page faults for every block it has not run before. The
// lookahead announces the next context seconds ahead; the runtime asks for its deepest exit here, and a
// background thread reads the missing blocks (MADV_WILLNEED, then one touch per page) while the current
// frames run at their shallower exit.

#include <navee/model/llama_model.hpp>

#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace navee::runtime {

class BlockPrefetcher {
 public:
  explicit BlockPrefetcher(std::shared_ptr<const LlamaModel> model);
  ~BlockPrefetcher();  // waits for a page-in in progress to finish
  BlockPrefetcher(const BlockPrefetcher&) = delete;
  BlockPrefetcher& operator=(const BlockPrefetcher&) = delete;

  // Blocks 0..depth-1 have run (the session paged them in itself).
  void note_used(int depth);
  // Pages in, in the background, every block below `depth` that has neither run nor been paged in.
  // Returns the number of blocks scheduled (0: nothing was missing).
  int request(int depth);
  // Waits until everything requested so far is in memory.
  void wait();
  // Blocks 0..n-1 are known to be in memory (used or paged in); the next request starts there.
  int ready_depth() const;
  // Blocks paged in by request() (not by running them), in the order they were read: what tests check.
  std::vector<int> paged_blocks() const;

  // Share of block i's weight pages resident (mincore), -1 when the kernel cannot say.
  static double block_residency(const LlamaModel& model, int block);

 private:
  void worker();

  std::shared_ptr<const LlamaModel> model_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::vector<char> known_;  // per block: used or paged in (scheduled blocks count once done)
  std::vector<int> queue_, paged_;
  bool busy_ = false, stop_ = false;
  std::thread thread_;
};

}  // namespace navee::runtime
