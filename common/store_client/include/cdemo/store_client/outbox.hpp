#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/result.hpp"
#include "cdemo/core/types.hpp"

// The robot's durable outbox (docs/store.md, "Outbox"): every correction a robot
// submits is appended to a JSON-lines journal and fsync'd before the call returns,
// with the (incarnation, request_id) it is submitted under. A restarted robot
// resubmits what is still pending under those ORIGINAL ids, so the store's dedupe
// answers DUPLICATE for what it already has: each correction is stored exactly once.
// Plain files, no SQLite, so the robot side stays light.
namespace cdemo::store_client {

struct OutboxEntry {
  std::uint64_t incarnation = 0;
  std::uint64_t request_id = 0;
  std::int64_t queued_ns = 0;  // wall clock when it was queued (for the log only)
  core::DecisionPoint point = core::DecisionPoint::kAction;
  core::ObservedState state;
  core::Choice choice;
  std::uint32_t author_robot = 0;
  std::string teacher;
  // Journalled as "kind": "approval" for an approval; absent (a correction) otherwise,
  // so that the journal of an older robot reads as before.
  core::CorrectionKind kind = core::CorrectionKind::kCorrection;
};

// Thread-safe. Journal lines: {"queued": entry} when an entry is added, {"done":
// {incarnation, request_id, status}} when the store has answered it. Opening a
// journal replays it; a torn last line (a crash mid-append) is ignored with a warning.
class Outbox {
 public:
  // Loads `path` (a missing file is an empty outbox; states are checked against
  // `config`) and rewrites it with only the pending entries, durably. A damaged or
  // unwritable file is an Error.
  [[nodiscard]] static Result<Outbox> open(const std::string& path,
                                           const core::DecisionConfig& config);
  // How many entries `path` holds unanswered, without rewriting it (a missing file: 0).
  [[nodiscard]] static Result<std::size_t> count_pending(const std::string& path,
                                                         const core::DecisionConfig& config);
  Outbox(Outbox&& other) noexcept;
  Outbox& operator=(Outbox&&) = delete;
  Outbox(const Outbox&) = delete;
  Outbox& operator=(const Outbox&) = delete;
  ~Outbox();

  // Appends and fsyncs; returns once the entry is on disk.
  [[nodiscard]] Result<void> add(const OutboxEntry& entry);
  // The store answered it for good (committed, duplicate or rejected): appended, fsync'd.
  [[nodiscard]] Result<void> done(std::uint64_t incarnation, std::uint64_t request_id,
                                  const std::string& status);
  // Entries not answered yet, in the order they were added.
  [[nodiscard]] std::vector<OutboxEntry> pending() const;
  [[nodiscard]] std::size_t pending_count() const;
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  Outbox(std::string path, int fd, std::vector<OutboxEntry> pending);
  [[nodiscard]] Result<void> append_locked(const std::string& line);

  std::string path_;
  int fd_ = -1;
  mutable std::mutex mutex_;
  std::vector<OutboxEntry> pending_;
};

}  // namespace cdemo::store_client
