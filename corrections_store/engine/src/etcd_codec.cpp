#include "etcd_codec.hpp"

#include <cstring>
#include <type_traits>

namespace cdemo::store::etcd_codec {

namespace {

class Writer {
 public:
  template <typename T>
  void put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    char buf[sizeof(T)];
    std::memcpy(buf, &v, sizeof(T));
    out_.append(buf, sizeof(T));
  }
  void put_bytes(const void* data, std::size_t size) {
    put(static_cast<std::uint32_t>(size));
    out_.append(static_cast<const char*>(data), size);
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(const std::string& in) : in_(in) {}
  template <typename T>
  bool get(T& v) {
    if (pos_ + sizeof(T) > in_.size()) return false;
    std::memcpy(&v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool get_bytes(std::string& out) {
    std::uint32_t size = 0;
    if (!get(size) || pos_ + size > in_.size()) return false;
    out.assign(in_.data() + pos_, size);
    pos_ += size;
    return true;
  }
  [[nodiscard]] bool done() const { return pos_ == in_.size(); }

 private:
  const std::string& in_;
  std::size_t pos_ = 0;
};

}  // namespace

std::string padded(std::uint64_t value, int width) {
  std::string digits = std::to_string(value);
  if (static_cast<int>(digits.size()) < width) {
    digits.insert(0, static_cast<std::size_t>(width) - digits.size(), '0');
  }
  return digits;
}

std::string encode_head(const Head& h) {
  Writer w;
  w.put(kFormat);
  w.put(h.revision);
  w.put(h.next_id);
  w.put(h.counters.corrections);
  w.put(h.counters.live_action);
  w.put(h.counters.live_dribble);
  w.put(h.counters.requests);
  w.put(h.counters.conflict_pairs);
  w.put(h.store_id);
  w.put(h.store_uuid);
  w.put(h.created_ns);
  w.put(h.claim);
  w.put(h.writer_nonce);
  // Only while records are pending, so that a head is as before the field otherwise
  // (a gateway of the previous build still reads it).
  if (h.pending_nonce != 0) w.put(h.pending_nonce);
  return w.take();
}

Result<Head> decode_head(const std::string& bytes) {
  Reader r(bytes);
  Head h;
  std::uint8_t format = 0;
  if (!r.get(format) || format != kFormat) return Error{"head: unknown record format"};
  const bool ok = r.get(h.revision) && r.get(h.next_id) && r.get(h.counters.corrections) &&
                  r.get(h.counters.live_action) && r.get(h.counters.live_dribble) &&
                  r.get(h.counters.requests) && r.get(h.counters.conflict_pairs) &&
                  r.get(h.store_id) && r.get(h.store_uuid) && r.get(h.created_ns) &&
                  r.get(h.claim) && r.get(h.writer_nonce) &&
                  (r.done() || (r.get(h.pending_nonce) && r.done()));
  if (!ok) return Error{"head: truncated or overlong record"};
  return h;
}

std::string encode_version(const core::Correction& c, ChangeOp op) {
  Writer w;
  w.put(kFormat);
  w.put(c.revision);
  w.put(c.id);
  w.put(c.version);
  w.put(static_cast<std::uint8_t>(op));
  w.put(static_cast<std::uint8_t>(c.point));
  w.put_bytes(c.state.slot_dist.data(), c.state.slot_dist.size() * sizeof(float));
  w.put_bytes(c.state.goal_flags.data(), c.state.goal_flags.size());
  w.put(c.state.goal_angle);
  w.put(c.state.goal_dist);
  w.put(c.state.robot_id);
  w.put(c.state.time_ns);
  w.put(static_cast<std::uint8_t>(c.choice.action));
  w.put(static_cast<std::int16_t>(c.choice.slot));
  w.put(c.author_robot);
  w.put_bytes(c.teacher.data(), c.teacher.size());
  w.put(c.created_ns);
  w.put(static_cast<std::uint8_t>(c.live ? 1 : 0));
  return w.take();
}

Result<StoredVersion> decode_version(const std::string& bytes, const core::DecisionConfig& config) {
  Reader r(bytes);
  StoredVersion out;
  core::Correction& c = out.correction;
  std::uint8_t format = 0;
  std::uint8_t op = 0;
  std::uint8_t point = 0;
  std::uint8_t action = 0;
  std::int16_t slot = 0;
  std::uint8_t live = 0;
  std::string dist;
  std::string flags;
  if (!r.get(format) || format != kFormat) return Error{"unknown record format"};
  const bool ok = r.get(c.revision) && r.get(c.id) && r.get(c.version) && r.get(op) &&
                  r.get(point) && r.get_bytes(dist) && r.get_bytes(flags) &&
                  r.get(c.state.goal_angle) && r.get(c.state.goal_dist) &&
                  r.get(c.state.robot_id) && r.get(c.state.time_ns) && r.get(action) &&
                  r.get(slot) && r.get(c.author_robot) && r.get_bytes(c.teacher) &&
                  r.get(c.created_ns) && r.get(live) && r.done();
  if (!ok) return Error{"truncated or overlong record"};
  const std::string where =
      "revision " + std::to_string(c.revision) + " (correction " + std::to_string(c.id) + "): ";
  if (op > static_cast<std::uint8_t>(ChangeOp::kRevert)) return Error{where + "bad op"};
  out.op = static_cast<ChangeOp>(op);
  if (point > 1) return Error{where + "bad decision point"};
  c.point = static_cast<core::DecisionPoint>(point);
  if (dist.size() % sizeof(float) != 0) return Error{where + "bad slot_dist"};
  c.state.slot_dist.resize(dist.size() / sizeof(float));
  std::memcpy(c.state.slot_dist.data(), dist.data(), dist.size());
  c.state.goal_flags.assign(flags.begin(), flags.end());
  if (auto valid = core::validate_state(c.state, config); !valid) {
    return Error{where + "state: " + valid.error().message};
  }
  if (action > 1) return Error{where + "bad action"};
  c.choice.action = static_cast<core::Action>(action);
  c.choice.slot = slot;
  if (c.point == core::DecisionPoint::kDribbleDirection &&
      (c.choice.slot < 0 || c.choice.slot >= config.slot_count)) {
    return Error{where + "slot " + std::to_string(c.choice.slot) + " out of range"};
  }
  if (c.version < 1) return Error{where + "bad version"};
  c.live = live != 0;
  return out;
}

std::string encode_request(const StoredRequest& q) {
  Writer w;
  w.put(kFormat);
  w.put(q.incarnation);
  w.put(q.client_id);
  w.put(q.request_id);
  w.put(q.revision);
  w.put(q.correction_id);
  w.put(static_cast<std::uint32_t>(q.conflicts.size()));
  for (auto id : q.conflicts) w.put(id);
  return w.take();
}

Result<StoredRequest> decode_request(const std::string& bytes) {
  Reader r(bytes);
  StoredRequest q;
  std::uint8_t format = 0;
  std::uint32_t n = 0;
  if (!r.get(format) || format != kFormat) return Error{"request: unknown record format"};
  if (!(r.get(q.incarnation) && r.get(q.client_id) && r.get(q.request_id) && r.get(q.revision) &&
        r.get(q.correction_id) && r.get(n))) {
    return Error{"request: truncated record"};
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    std::uint64_t id = 0;
    if (!r.get(id)) return Error{"request: truncated conflicts"};
    q.conflicts.push_back(id);
  }
  if (!r.done()) return Error{"request: overlong record"};
  return q;
}

}  // namespace cdemo::store::etcd_codec
