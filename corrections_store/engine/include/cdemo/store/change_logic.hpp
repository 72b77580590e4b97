#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/types.hpp"
#include "cdemo/store/store.hpp"

// What the store decides, in one place for both engines (docs/store.md, "One store
// logic, two engines"): which requests are repeats within a batch, whether a request
// is refused and why, the versions an add, supersede, retract or revert writes, and
// how a version moves the counters. The engines keep what they read and write (SQLite
// rows, etcd keys), the conflict index they stage and the record of past requests;
// they hand this logic a view of the batch as it stands.
namespace cdemo::store::logic {

// The idempotence key of a request: (incarnation, request_id), or for an older client
// without an incarnation (0, client_id, request_id).
using RequestKey = std::tuple<std::uint64_t, std::uint32_t, std::uint64_t>;
[[nodiscard]] RequestKey request_key(const ChangeRequest& r);

// An engine's view of its store as the batch being planned has changed it.
class BatchView {
 public:
  virtual ~BatchView() = default;
  [[nodiscard]] virtual const core::DecisionConfig& config() const = 0;
  // The batch's revision so far, and the id the next add takes (taken by take_id).
  [[nodiscard]] virtual std::uint64_t revision() const = 0;
  [[nodiscard]] virtual std::uint64_t next_id() const = 0;
  virtual std::uint64_t take_id() = 0;
  // The newest version of `id`, nullopt when there is none.
  [[nodiscard]] virtual std::optional<core::Correction> newest(std::uint64_t id) const = 0;
  // Whether `id` is live now and its choice, without reading its whole version (a
  // revert looks at every id; SQLite keeps this much in memory). nullopt: no such id.
  [[nodiscard]] virtual std::optional<std::pair<bool, core::Choice>> live_choice(
      std::uint64_t id) const = 0;
  // The live versions at a past `revision`, by id.
  [[nodiscard]] virtual std::unordered_map<std::uint64_t, core::Correction> live_set_at(
      std::uint64_t revision) const = 0;
};

// The versions a request writes (revisions not set yet), validation included; empty
// with `reason` set when it is refused.
[[nodiscard]] std::vector<core::Correction> versions_for(const ChangeRequest& r, BatchView& view,
                                                         std::int64_t created_ns,
                                                         std::string& reason);

// The requests of one batch seen so far (key -> index); a repeat of one of them is
// answered as it was (kDuplicate when it was committed). False: not a repeat here,
// and it is noted.
class BatchRequests {
 public:
  bool answer_repeat(const ChangeRequest& r, std::size_t i, std::vector<ChangeOutcome>& outcomes);

 private:
  std::map<RequestKey, std::size_t> seen_;
};

// The counters after version `v` replaces `before` (nullopt: a new correction);
// conflict_pairs is the engine's to keep.
void count_version(StoreCounters& counters, const core::Correction* before,
                   const core::Correction& v);

// The outcome of a committed request whose last version got `revision`: the
// correction, and the conflicts of the (one) version an add or supersede writes.
void committed(ChangeOutcome& out, const ChangeRequest& r, std::uint64_t revision,
               std::vector<core::Correction> versions, std::vector<std::uint64_t> conflicts);

}  // namespace cdemo::store::logic
