#include "mpi_queue.hpp"

#include <mpi.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>

namespace flowarrest::app {
namespace {

constexpr int tag_request = 1;  // "give me the next index"
constexpr int tag_reply = 2;
constexpr int tag_leave = 3;  // "I ask no more"
constexpr std::uint64_t none = ~std::uint64_t{0};

}  // namespace

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"}) {
    if (std::getenv(v)) return true;
  }
  return false;
}

MpiSession::MpiSession(int& argc, char**& argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error("the MPI library does not support MPI_THREAD_SERIALIZED");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  MPI_Finalize();
}

MpiQueue::MpiQueue(const MpiSession& session, std::size_t size,
                   std::function<bool()> stop_requested)
    : session_(session), local_(size), stop_(std::move(stop_requested)) {
  MPI_Barrier(MPI_COMM_WORLD);
  if (session_.rank() == 0 && session_.size() > 1)
    dispatcher_ = std::thread([this] { dispatch(); });
}

MpiQueue::~MpiQueue() {
  if (dispatcher_.joinable()) dispatcher_.join();
}

std::optional<std::size_t> MpiQueue::next() {
  if (stop_ && stop_()) return std::nullopt;
  if (session_.rank() == 0) return local_.next();
  std::lock_guard<std::mutex> guard(mutex_);
  if (exhausted_) return std::nullopt;
  std::uint64_t reply = none;
  const std::uint8_t ask = 1;
  MPI_Send(&ask, 1, MPI_UINT8_T, 0, tag_request, MPI_COMM_WORLD);
  MPI_Recv(&reply, 1, MPI_UINT64_T, 0, tag_reply, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  if (reply == none) {
    exhausted_ = true;
    return std::nullopt;
  }
  return static_cast<std::size_t>(reply);
}

void MpiQueue::finish() {
  if (finished_) return;
  finished_ = true;
  if (session_.rank() != 0) {
    std::lock_guard<std::mutex> guard(mutex_);
    const std::uint8_t bye = 1;
    MPI_Send(&bye, 1, MPI_UINT8_T, 0, tag_leave, MPI_COMM_WORLD);
  }
  if (dispatcher_.joinable()) dispatcher_.join();
  MPI_Barrier(MPI_COMM_WORLD);
}

// Serves requests until every other rank has left. It polls with a short sleep instead of a
// blocking receive: Open MPI's blocking calls spin, and this thread shares rank 0's cores with
// its workers.
void MpiQueue::dispatch() {
  int left = 0;
  while (left < session_.size() - 1) {
    std::uint8_t message = 0;
    MPI_Request request;
    MPI_Irecv(&message, 1, MPI_UINT8_T, MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &request);
    int done = 0;
    MPI_Status status;
    while (true) {
      MPI_Test(&request, &done, &status);
      if (done) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (status.MPI_TAG == tag_leave) {
      ++left;
      continue;
    }
    std::uint64_t reply = none;
    if (!(stop_ && stop_())) {
      if (const auto index = local_.next()) reply = *index;
    }
    MPI_Send(&reply, 1, MPI_UINT64_T, status.MPI_SOURCE, tag_reply, MPI_COMM_WORLD);
  }
}

}  // namespace flowarrest::app
