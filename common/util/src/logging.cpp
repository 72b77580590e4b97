#include "cdemo/util/logging.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace cdemo::util {

Result<void> init_logging(const std::string& program, const std::string& level) {
  return init_logging(program, level, "");
}

Result<void> init_logging(const std::string& program, const std::string& level,
                          const std::string& log_file) {
  const auto parsed = spdlog::level::from_str(level);
  // from_str maps anything unknown to "off"; only accept "off" when asked for.
  if (parsed == spdlog::level::off && level != "off") {
    return Error{"--log-level: unknown level '" + level +
                 "' (expected trace, debug, info, warn, error, critical or off)"};
  }
  std::shared_ptr<spdlog::logger> logger;
  if (log_file.empty()) {
    logger = spdlog::stderr_color_mt(program);
  } else {
    try {
      logger = spdlog::basic_logger_mt(program, log_file);
    } catch (const spdlog::spdlog_ex& e) {
      return Error{"--log-file " + log_file + ": " + e.what()};
    }
  }
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] [%n] %v");
  logger->set_level(parsed);
  spdlog::set_default_logger(logger);
  spdlog::flush_on(spdlog::level::warn);
  // A file is read while the program runs (tail -f): every line goes out at once.
  if (!log_file.empty()) logger->flush_on(spdlog::level::trace);
  return ok_result();
}

}  // namespace cdemo::util
