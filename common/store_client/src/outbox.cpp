#include "cdemo/store_client/outbox.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/formats/json_formats.hpp"

namespace cdemo::store_client {

namespace {

using nlohmann::json;
using Key = std::pair<std::uint64_t, std::uint64_t>;  // (incarnation, request_id)

json entry_to_json(const OutboxEntry& e) {
  json j{{"incarnation", e.incarnation},
         {"request_id", e.request_id},
         {"queued_ns", e.queued_ns},
         {"point", std::string(core::to_string(e.point))},
         {"state", formats::state_to_json(e.state)},
         {"action", static_cast<int>(e.choice.action)},
         {"slot", e.choice.slot},
         {"author_robot", e.author_robot},
         {"teacher", e.teacher}};
  if (e.kind == core::CorrectionKind::kApproval) j["kind"] = "approval";
  return j;
}

Result<OutboxEntry> entry_from_json(const json& j, const core::DecisionConfig& config) {
  try {
    OutboxEntry e;
    e.incarnation = j.at("incarnation").get<std::uint64_t>();
    e.request_id = j.at("request_id").get<std::uint64_t>();
    e.queued_ns = j.at("queued_ns").get<std::int64_t>();
    auto point = core::parse_decision_point(j.at("point").get<std::string>());
    if (!point) return point.error();
    e.point = point.value();
    auto state = formats::state_from_json(j.at("state"), config);
    if (!state) return state.error();
    e.state = std::move(state).value();
    const int action = j.at("action").get<int>();
    if (action != 0 && action != 1) return Error{"bad action " + std::to_string(action)};
    e.choice.action = static_cast<core::Action>(action);
    e.choice.slot = j.at("slot").get<int>();
    e.author_robot = j.at("author_robot").get<std::uint32_t>();
    e.teacher = j.at("teacher").get<std::string>();
    if (const auto kind = j.find("kind"); kind != j.end()) {
      auto parsed = core::parse_correction_kind(kind->get<std::string>());
      if (!parsed) return parsed.error();
      e.kind = parsed.value();
    }
    if (e.incarnation == 0 || e.request_id == 0)
      return Error{"incarnation and request_id must be set"};
    return e;
  } catch (const std::exception& ex) {
    return Error{ex.what()};
  }
}

// Replays the journal: entries queued and not done, in order.
Result<std::vector<OutboxEntry>> replay(const std::string& path,
                                        const core::DecisionConfig& config) {
  std::ifstream in(path);
  if (!in) return std::vector<OutboxEntry>{};  // no journal yet: nothing pending
  std::map<Key, std::size_t> order;
  std::vector<std::optional<OutboxEntry>> entries;
  std::string line;
  std::size_t number = 0;
  bool torn = false;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    const json j = json::parse(line, nullptr, false);
    const bool last = in.peek() == std::char_traits<char>::eof();
    if (j.is_discarded() || !j.is_object()) {
      // Only the last line can be torn by a crash; anything else is damage.
      if (last) {
        torn = true;
        break;
      }
      return Error{path + ":" + std::to_string(number) + ": not a JSON object"};
    }
    if (j.contains("queued")) {
      auto e = entry_from_json(j["queued"], config);
      if (!e) return Error{path + ":" + std::to_string(number) + ": " + e.error().message};
      const Key key{e.value().incarnation, e.value().request_id};
      if (order.count(key) == 0) {
        order[key] = entries.size();
        entries.emplace_back(std::move(e).value());
      }
    } else if (j.contains("done")) {
      const Key key{j["done"].value("incarnation", std::uint64_t{0}),
                    j["done"].value("request_id", std::uint64_t{0})};
      if (auto it = order.find(key); it != order.end()) entries[it->second].reset();
    }
  }
  if (torn) spdlog::warn("outbox {}: torn last line ignored", path);
  std::vector<OutboxEntry> pending;
  for (auto& e : entries) {
    if (e) pending.push_back(std::move(*e));
  }
  return pending;
}

std::string queued_line(const OutboxEntry& e) { return json{{"queued", entry_to_json(e)}}.dump(); }

}  // namespace

Result<std::size_t> Outbox::count_pending(const std::string& path,
                                          const core::DecisionConfig& config) {
  auto pending = replay(path, config);
  if (!pending) return pending.error();
  return pending.value().size();
}

Result<Outbox> Outbox::open(const std::string& path, const core::DecisionConfig& config) {
  auto pending = replay(path, config);
  if (!pending) return pending.error();
  // Compact: the journal then holds only what is pending, so it does not grow
  // across runs. Atomic, so a crash here leaves the old journal.
  std::string text;
  for (const auto& e : pending.value()) text += queued_line(e) + "\n";
  if (auto written = formats::write_text_file_durably(path, text); !written) {
    return Error{"outbox " + written.error().message};
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) return Error{"outbox " + path + ": cannot open: " + std::strerror(errno)};
  return Outbox(path, fd, std::move(pending).value());
}

Outbox::Outbox(std::string path, int fd, std::vector<OutboxEntry> pending)
    : path_(std::move(path)), fd_(fd), pending_(std::move(pending)) {}

Outbox::Outbox(Outbox&& other) noexcept
    : path_(std::move(other.path_)),
      fd_(std::exchange(other.fd_, -1)),
      pending_(std::move(other.pending_)) {}

Outbox::~Outbox() {
  if (fd_ >= 0) ::close(fd_);
}

Result<void> Outbox::append_locked(const std::string& line) {
  const std::string text = line + "\n";
  std::size_t written = 0;
  while (written < text.size()) {
    const auto n = ::write(fd_, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return Error{"outbox " + path_ + ": write failed: " + std::strerror(errno)};
    written += static_cast<std::size_t>(n);
  }
  if (::fdatasync(fd_) != 0) {
    return Error{"outbox " + path_ + ": fdatasync failed: " + std::strerror(errno)};
  }
  return ok_result();
}

Result<void> Outbox::add(const OutboxEntry& entry) {
  std::lock_guard lock(mutex_);
  if (auto appended = append_locked(queued_line(entry)); !appended) return appended;
  pending_.push_back(entry);
  return ok_result();
}

Result<void> Outbox::done(std::uint64_t incarnation, std::uint64_t request_id,
                          const std::string& status) {
  std::lock_guard lock(mutex_);
  const auto it = std::find_if(pending_.begin(), pending_.end(), [&](const OutboxEntry& e) {
    return e.incarnation == incarnation && e.request_id == request_id;
  });
  if (it == pending_.end()) return ok_result();
  const json line{
      {"done", {{"incarnation", incarnation}, {"request_id", request_id}, {"status", status}}}};
  if (auto appended = append_locked(line.dump()); !appended) return appended;
  pending_.erase(it);
  return ok_result();
}

std::vector<OutboxEntry> Outbox::pending() const {
  std::lock_guard lock(mutex_);
  return pending_;
}

std::size_t Outbox::pending_count() const {
  std::lock_guard lock(mutex_);
  return pending_.size();
}

}  // namespace cdemo::store_client
