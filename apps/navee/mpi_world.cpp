#include "mpi_world.hpp"

#include <navee/core/error.hpp>

#include <cstdint>
#include <cstdlib>
#include <string_view>

#ifdef NAVEE_HAVE_MPI
#include <mpi.h>
#endif

namespace navee::cli {

namespace {

int launched_world_size() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* v = std::getenv(var)) return std::atoi(v);
  }
  return 0;
}

}  // namespace

#ifdef NAVEE_HAVE_MPI

std::unique_ptr<MpiWorld> MpiWorld::join_if_launched() {
  if (launched_world_size() <= 1) return nullptr;
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) fail("MPI_Init failed");
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return std::unique_ptr<MpiWorld>(new MpiWorld(rank, size));
}

MpiWorld::~MpiWorld() { MPI_Finalize(); }

std::vector<std::string> MpiWorld::gather_to_root(const std::string& mine) const {
  // Sizes first, then the bytes (MPI counts are int: a rank's part must stay below 2 GiB).
  if (mine.size() > static_cast<size_t>(INT32_MAX)) fail("MPI: rank {}'s result is larger than 2 GiB", rank_);
  int n = static_cast<int>(mine.size());
  std::vector<int> sizes(rank_ == 0 ? static_cast<size_t>(size_) : 0);
  MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> offsets(sizes.size());
  int64_t total = 0;
  for (size_t i = 0; i < sizes.size(); ++i) {
    offsets[i] = static_cast<int>(total);
    total += sizes[i];
  }
  if (total > INT32_MAX) fail("MPI: the gathered results are larger than 2 GiB");
  std::string all(static_cast<size_t>(total), '\0');
  MPI_Gatherv(mine.data(), n, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  std::vector<std::string> out;
  for (size_t i = 0; i < sizes.size(); ++i) out.push_back(all.substr(static_cast<size_t>(offsets[i]), static_cast<size_t>(sizes[i])));
  return out;
}

#else

std::unique_ptr<MpiWorld> MpiWorld::join_if_launched() {
  if (launched_world_size() > 1)
    fail("started by mpirun with {} ranks, but this navee was built without MPI (install libopenmpi-dev and rebuild)",
         launched_world_size());
  return nullptr;
}

MpiWorld::~MpiWorld() = default;

std::vector<std::string> MpiWorld::gather_to_root(const std::string& mine) const { return {mine}; }

#endif

}  // namespace navee::cli
