#pragma once

#include <cstdint>
#include <string>

#include "cdemo/core/result.hpp"
#include "cdemo/store/store.hpp"

// The etcd engine's records (docs/store.md, "The etcd engine"): a little-endian
// binary layout with a leading format byte, so that a record from another program
// or a newer format is refused with the key named rather than misread.
namespace cdemo::store::etcd_codec {

inline constexpr std::uint8_t kFormat = 1;

// The store's head: what a commit moves, in one key that every commit compares on.
struct Head {
  std::uint64_t revision = 0;
  std::uint64_t next_id = 1;
  StoreCounters counters;
  std::uint32_t store_id = 0;
  std::uint64_t store_uuid = 0;
  std::int64_t created_ns = 0;
  // A writer staging a commit larger than one etcd Txn claims the head first (the
  // visible state unchanged); 0: no claim. Every write compares the head's
  // mod_revision, so a claim fences the others until the final head Txn.
  std::uint64_t claim = 0;
  // The nonce of the commit that wrote this head, so a writer whose Txn had an
  // unknown outcome can tell its own head from another writer's.
  std::uint64_t writer_nonce = 0;
  // A commit too large for one Txn made visible with its request records staged under
  // <prefix>s/<pending_nonce>/ and not yet copied to their q/ keys: every writer copies
  // them (roll forward) and clears this before it commits anything. 0: none, and then
  // not written (a head is then byte for byte as before the field).
  std::uint64_t pending_nonce = 0;
};

[[nodiscard]] std::string encode_head(const Head& head);
[[nodiscard]] Result<Head> decode_head(const std::string& bytes);

[[nodiscard]] std::string encode_version(const core::Correction& c, ChangeOp op);
[[nodiscard]] Result<StoredVersion> decode_version(const std::string& bytes,
                                                   const core::DecisionConfig& config);

[[nodiscard]] std::string encode_request(const StoredRequest& r);
[[nodiscard]] Result<StoredRequest> decode_request(const std::string& bytes);

// Fixed-width decimal, so that etcd's byte order is numeric order.
[[nodiscard]] std::string padded(std::uint64_t value, int width = 20);

}  // namespace cdemo::store::etcd_codec
