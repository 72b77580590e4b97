#include "cdemo/util/program.hpp"

#include <spdlog/spdlog.h>

#include <exception>

#include "cdemo/util/signals.hpp"

namespace cdemo::util {

int run_program(const std::function<void()>& validate, const std::function<int()>& run) {
  try {
    validate();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  StopSignal stop;
  try {
    return run();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

}  // namespace cdemo::util
