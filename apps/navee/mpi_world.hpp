#pragma once
// `navee profile` under mpirun: every rank profiles its share of the records and rank 0 gathers the
// results. Built when CMake finds MPI (Debian: libopenmpi-dev); without it, or when not launched by mpirun,
// there is one process and nothing here does anything.

#include <memory>
#include <string>
#include <vector>

namespace navee::cli {

class MpiWorld {
 public:
  // Joins the MPI world when this process was started by mpirun with more than one rank (OpenMPI's
  // OMPI_COMM_WORLD_SIZE, or PMI_SIZE for other launchers); nullptr otherwise. Throws when launched by
  // mpirun but this navee was built without MPI.
  static std::unique_ptr<MpiWorld> join_if_launched();
  ~MpiWorld();  // MPI_Finalize
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  // Every rank's string, in rank order, at rank 0 (empty elsewhere).
  std::vector<std::string> gather_to_root(const std::string& mine) const;

 private:
  MpiWorld(int rank, int size) : rank_(rank), size_(size) {}
  int rank_ = 0, size_ = 1;
};

}  // namespace navee::cli
