#include "cdemo/util/exit_deadline.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <stdexcept>

namespace cdemo::util {

ExitDeadline::ExitDeadline(std::chrono::milliseconds budget, int exit_code, std::string program)
    : exit_code_(exit_code), program_(std::move(program)) {
  if (budget.count() <= 0) throw std::invalid_argument("ExitDeadline: budget must be positive");
  thread_ = std::thread([this, budget] { watch(budget); });
}

ExitDeadline::~ExitDeadline() {
  {
    std::lock_guard lock(mutex_);
    done_ = true;
  }
  done_cv_.notify_all();
  thread_.join();
}

void ExitDeadline::phase(const char* what) { phase_.store(what); }

void ExitDeadline::watch(std::chrono::milliseconds budget) {
  std::unique_lock lock(mutex_);
  if (done_cv_.wait_for(lock, budget, [this] { return done_; })) return;
  spdlog::error("{}: shutdown still {} after {} ms; exiting without finishing it", program_,
                phase_.load(), budget.count());
  spdlog::default_logger()->flush();
  _exit(exit_code_);
}

}  // namespace cdemo::util
