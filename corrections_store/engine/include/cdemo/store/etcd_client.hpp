#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cdemo/core/result.hpp"

// A small etcd v3 client over the gRPC API generated at build time from Debian's
// etcd protos (cmake/CdemoEtcd.cmake): ranges, transactions with compares, and the
// maintenance calls the store and its tests need. No gRPC or protobuf header here.
namespace cdemo::store::etcd {

struct ClientOptions {
  std::vector<std::string> endpoints{"127.0.0.1:2379"};  // host:port each
  // Client TLS: the CA that signed the servers' certificates, and this client's own
  // certificate and key when the cluster asks for client certificates.
  std::string ca_file;
  std::string cert_file;
  std::string key_file;
  // etcd user authentication (etcdctl user add / auth enable); empty: none.
  std::string user;
  std::string password;
  // The deadline of one call; a call still unanswered then has an unknown outcome.
  std::chrono::milliseconds call_timeout{5000};
  void validate() const;  // throws std::invalid_argument naming the field
};

struct KeyValue {
  std::string key;
  std::string value;
  std::int64_t create_revision = 0;
  std::int64_t mod_revision = 0;
  std::int64_t version = 0;
};

// A compare of a transaction: mod_revision(key) == value, or version(key) == value
// (version 0: the key does not exist).
struct Compare {
  enum class Target { kModRevision, kVersion };
  std::string key;
  Target target = Target::kModRevision;
  std::int64_t value = 0;
};

struct Op {
  enum class Kind { kPut, kGet, kDeleteRange };
  Kind kind = Kind::kPut;
  std::string key;
  std::string value;      // kPut
  std::string range_end;  // kDeleteRange, kGet (empty: the one key)
};

// How a call ended. kUnknown: the request may or may not have been applied (a
// timeout, a leader change, a connection lost after sending): read back to know.
enum class CallStatus { kOk, kUnknown, kFailed, kNoSpace };

struct TxnResult {
  CallStatus status = CallStatus::kFailed;
  std::string message;
  bool succeeded = false;  // the compares held (kOk only)
  std::int64_t header_revision = 0;
  // The answers of the kGet ops of the branch that ran, one list per op.
  std::vector<std::vector<KeyValue>> gets;
};

struct RangeResult {
  CallStatus status = CallStatus::kFailed;
  std::string message;
  std::vector<KeyValue> kvs;
  bool more = false;
  std::int64_t header_revision = 0;
};

struct MemberStatus {
  std::string endpoint;
  bool answered = false;
  std::string error;
  std::uint64_t member_id = 0;
  std::uint64_t leader_id = 0;
  std::int64_t db_size = 0;
  std::uint64_t raft_term = 0;
  std::vector<std::string> alarms;  // "NOSPACE", "CORRUPT"
};

// What a watch saw: a put of the watched key (its mod_revision), a cancel because
// the revision it asked for is compacted (the compact revision; the watch goes on from
// there, and the caller reads what it missed from keys of its own), or a broken
// stream (the message; the watch reconnects to the next endpoint).
struct WatchEvent {
  enum class Kind { kPut, kCompacted, kBroken };
  Kind kind = Kind::kPut;
  std::int64_t revision = 0;
  std::string value;    // kPut: the key's new value
  std::string message;  // kBroken
};

// A watch on one key, on a thread of its own, from a start revision on; it reconnects
// (another endpoint, from the revision after the last event) until it is destroyed.
// Only on members that have a leader ("hasleader"): a member cut off from the quorum
// ends the stream, and the watch moves to another. `on_event` runs on the watch's
// thread. The client must outlive the watch.
class Watch {
 public:
  struct State;
  explicit Watch(std::unique_ptr<State> state);
  ~Watch();
  Watch(const Watch&) = delete;
  Watch& operator=(const Watch&) = delete;

 private:
  std::unique_ptr<State> state_;
};

class Client {
 public:
  [[nodiscard]] static Result<std::unique_ptr<Client>> connect(const ClientOptions& options);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Linearizable reads (through the leader). `limit` 0: no limit.
  [[nodiscard]] RangeResult range(const std::string& key, const std::string& range_end = {},
                                  std::int64_t limit = 0, bool keys_only = false);
  [[nodiscard]] TxnResult txn(const std::vector<Compare>& compares, const std::vector<Op>& success,
                              const std::vector<Op>& failure = {});
  [[nodiscard]] std::unique_ptr<Watch> watch(const std::string& key, std::int64_t from_revision,
                                             std::function<void(const WatchEvent&)> on_event);
  // Maintenance, for operators and tests.
  [[nodiscard]] std::vector<MemberStatus> status();
  [[nodiscard]] Result<void> compact(std::int64_t revision);
  [[nodiscard]] Result<void> defragment_all();
  [[nodiscard]] Result<void> disarm_alarms();
  [[nodiscard]] const ClientOptions& options() const { return options_; }
  // Whether the last range or Txn was answered by the cluster (ok, or refused by it):
  // a linearizable call answers only through a leader with a quorum. False after an
  // unknown outcome (a deadline, no leader, no connection) until one is answered.
  [[nodiscard]] bool last_call_answered() const;

  struct Impl;  // public only so that the call helpers in the source can name it

 private:
  explicit Client(ClientOptions options);
  // Why TLS to `endpoint` fails, after a call that got no answer (`unanswered`) with
  // TLS configured; empty otherwise.
  std::string tls_failure(std::size_t endpoint, bool unanswered);
  ClientOptions options_;
  std::unique_ptr<Impl> impl_;
};

// The first key after every key that starts with `prefix` (etcd's range_end).
[[nodiscard]] std::string prefix_end(const std::string& prefix);

}  // namespace cdemo::store::etcd
