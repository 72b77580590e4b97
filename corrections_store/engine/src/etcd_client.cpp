#include "cdemo/store/etcd_client.hpp"

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <cctype>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "etcd/etcdserver/etcdserverpb/rpc.grpc.pb.h"

namespace cdemo::store::etcd {

namespace pb = ::etcdserverpb;

void ClientOptions::validate() const {
  if (endpoints.empty()) throw std::invalid_argument("etcd endpoints: none given");
  for (const auto& e : endpoints) {
    if (e.empty() || e.find(':') == std::string::npos) {
      throw std::invalid_argument("etcd endpoints: '" + e + "' is not host:port");
    }
  }
  if (cert_file.empty() != key_file.empty()) {
    throw std::invalid_argument("etcd TLS: the client certificate and key go together");
  }
  if (!cert_file.empty() && ca_file.empty()) {
    throw std::invalid_argument("etcd TLS: a client certificate needs the CA file too");
  }
  if (user.empty() != password.empty()) {
    throw std::invalid_argument("etcd user: the user and the password go together");
  }
  if (call_timeout.count() <= 0) throw std::invalid_argument("etcd call timeout must be > 0");
}

std::string prefix_end(const std::string& prefix) {
  std::string end = prefix;
  while (!end.empty()) {
    auto& last = end.back();
    if (static_cast<unsigned char>(last) < 0xFF) {
      last = static_cast<char>(static_cast<unsigned char>(last) + 1);
      return end;
    }
    end.pop_back();
  }
  return std::string(1, '\0');  // every key
}

namespace {

Result<std::string> read_file(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{std::string("etcd TLS ") + what + " " + path + ": cannot read"};
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// Whether a failed call may have been applied. A deadline, a lost connection or an
// etcd "request timed out" / "leader changed" leave it unknown; etcd's own refusals
// (a bad request, too many ops, no space) were refused before any change.
CallStatus classify(const grpc::Status& status) {
  const auto& m = status.error_message();
  if (m.find("database space exceeded") != std::string::npos) return CallStatus::kNoSpace;
  switch (status.error_code()) {
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::PERMISSION_DENIED:
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::OUT_OF_RANGE:
    case grpc::StatusCode::UNIMPLEMENTED:
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return CallStatus::kFailed;
    default:
      return CallStatus::kUnknown;
  }
}

bool is_auth_expired(const grpc::Status& status) {
  return status.error_message().find("invalid auth token") != std::string::npos;
}

void to_pb(const Op& op, pb::RequestOp& out) {
  switch (op.kind) {
    case Op::Kind::kPut: {
      auto* put = out.mutable_request_put();
      put->set_key(op.key);
      put->set_value(op.value);
      break;
    }
    case Op::Kind::kGet: {
      auto* get = out.mutable_request_range();
      get->set_key(op.key);
      if (!op.range_end.empty()) get->set_range_end(op.range_end);
      break;
    }
    case Op::Kind::kDeleteRange: {
      auto* del = out.mutable_request_delete_range();
      del->set_key(op.key);
      if (!op.range_end.empty()) del->set_range_end(op.range_end);
      break;
    }
  }
}

KeyValue from_pb(const ::mvccpb::KeyValue& kv) {
  return KeyValue{kv.key(), kv.value(), kv.create_revision(), kv.mod_revision(), kv.version()};
}

}  // namespace

struct Client::Impl {
  struct Endpoint {
    std::string address;
    std::shared_ptr<grpc::Channel> channel;
    std::unique_ptr<pb::KV::Stub> kv;
    std::unique_ptr<pb::Maintenance::Stub> maintenance;
    std::unique_ptr<pb::Auth::Stub> auth;
    std::unique_ptr<pb::Watch::Stub> watch;
    std::string token;
  };
  std::vector<Endpoint> endpoints;
  std::mutex mutex;
  std::size_t current = 0;           // the endpoint calls go to, until it fails
  std::atomic<bool> answered{true};  // the last range or Txn (last_call_answered)

  std::size_t pick() {
    std::lock_guard lock(mutex);
    return current;
  }
  // After an unknown or unanswered call: the next call tries another member.
  void rotate_from(std::size_t failed) {
    std::lock_guard lock(mutex);
    if (current == failed) current = (current + 1) % endpoints.size();
  }
};

Client::Client(ClientOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>()) {}

Client::~Client() = default;

namespace {

Result<std::shared_ptr<grpc::ChannelCredentials>> credentials(const ClientOptions& o) {
  if (o.ca_file.empty()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  auto ca = read_file(o.ca_file, "CA file");
  if (!ca) return ca.error();
  ssl.pem_root_certs = ca.value();
  if (!o.cert_file.empty()) {
    auto cert = read_file(o.cert_file, "certificate");
    if (!cert) return cert.error();
    auto key = read_file(o.key_file, "key");
    if (!key) return key.error();
    ssl.pem_cert_chain = cert.value();
    ssl.pem_private_key = key.value();
  }
  return grpc::SslCredentials(ssl);
}

template <typename Stub, typename Request, typename Response>
grpc::Status call_with_deadline(const ClientOptions& o, const std::string& token, Stub& stub,
                                grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&,
                                                             Response*),
                                const Request& request, Response& response) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + o.call_timeout);
  // Wait for a connection within the deadline rather than failing at once while the
  // channel backs off (a restarted member is otherwise not retried for seconds).
  context.set_wait_for_ready(true);
  if (!token.empty()) context.AddMetadata("token", token);
  return (stub.*method)(&context, request, &response);
}

}  // namespace

Result<std::unique_ptr<Client>> Client::connect(const ClientOptions& options) {
  try {
    options.validate();
  } catch (const std::exception& e) {
    return Error{e.what()};
  }
  auto creds = credentials(options);
  if (!creds) return creds.error();
  std::unique_ptr<Client> client(new Client(options));
  for (const auto& address : options.endpoints) {
    Impl::Endpoint e;
    e.address = address;
    grpc::ChannelArguments args;
    // Reconnect quickly to a restarted member (the default backoff grows to 120 s).
    args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 1000);
    args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 100);
    args.SetMaxReceiveMessageSize(64 << 20);
    e.channel = grpc::CreateCustomChannel(address, creds.value(), args);
    e.kv = pb::KV::NewStub(e.channel);
    e.maintenance = pb::Maintenance::NewStub(e.channel);
    e.auth = pb::Auth::NewStub(e.channel);
    e.watch = pb::Watch::NewStub(e.channel);
    client->impl_->endpoints.push_back(std::move(e));
  }
  return client;
}

namespace {

// The token of `user` from `endpoint`; empty without a user.
grpc::Status authenticate(const ClientOptions& o, pb::Auth::Stub& auth, std::string& token) {
  if (o.user.empty()) return grpc::Status::OK;
  pb::AuthenticateRequest request;
  request.set_name(o.user);
  request.set_password(o.password);
  pb::AuthenticateResponse response;
  auto status = call_with_deadline(o, "", auth, &pb::Auth::Stub::Authenticate, request, response);
  if (status.ok()) token = response.token();
  return status;
}

// Calls `method` on the current endpoint (authenticating first when a user is
// set, and once more when the token has expired); rotates on an unknown outcome.
template <typename Stub, typename Request, typename Response, typename StubOf>
grpc::Status call(const ClientOptions& o, Client::Impl& impl, StubOf stub_of,
                  grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&, Response*),
                  const Request& request, Response& response, std::size_t& used) {
  used = impl.pick();
  auto& e = impl.endpoints[used];
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (!o.user.empty() && e.token.empty()) {
      if (auto a = authenticate(o, *e.auth, e.token); !a.ok()) {
        if (classify(a) == CallStatus::kUnknown) impl.rotate_from(used);
        return a;
      }
    }
    auto status = call_with_deadline(o, e.token, *stub_of(e), method, request, response);
    if (!status.ok() && is_auth_expired(status) && attempt == 0) {
      e.token.clear();
      continue;
    }
    if (!status.ok() && classify(status) == CallStatus::kUnknown) impl.rotate_from(used);
    return status;
  }
  return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "etcd: authentication failed");
}

std::string describe(const grpc::Status& status, const std::string& endpoint) {
  return "etcd " + endpoint + ": " + status.error_message() + " (gRPC code " +
         std::to_string(static_cast<int>(status.error_code())) + ")";
}

}  // namespace

namespace {

bool mentions_tls(std::string text) {
  for (auto& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* word : {"ssl", "tls", "handshake", "certificate"}) {
    if (text.find(word) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

// A call that waits for a connection (wait_for_ready) ends with its deadline alone
// when the TLS handshake fails; one that does not wait is told the channel's error.
// Asked only with TLS configured and after a call that got no answer.
std::string Client::tls_failure(std::size_t endpoint, bool unanswered) {
  if (options_.ca_file.empty() || !unanswered) return {};
  auto& e = impl_->endpoints[endpoint];
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(1000));
  pb::RangeRequest request;
  request.set_key("tls-probe");
  pb::RangeResponse response;
  const auto status = e.kv->Range(&context, request, &response);
  const std::string reason = status.error_message();
  if (status.ok() || status.error_code() != grpc::StatusCode::UNAVAILABLE) return {};
  // With TLS 1.3 a refused client certificate ends the connection after the client's
  // side of the handshake, so the reason need not name TLS.
  const std::string what = mentions_tls(reason) ? "failed" : "has no connection";
  return "; TLS to " + e.address + " " + what + ": " + reason +
         " (is the member up; does --etcd-ca name the CA that signed the members' "
         "certificates, and do --etcd-cert/--etcd-key give a client certificate the cluster "
         "trusts?)";
}

RangeResult Client::range(const std::string& key, const std::string& range_end, std::int64_t limit,
                          bool keys_only) {
  pb::RangeRequest request;
  request.set_key(key);
  if (!range_end.empty()) request.set_range_end(range_end);
  request.set_limit(limit);
  request.set_keys_only(keys_only);
  pb::RangeResponse response;
  std::size_t used = 0;
  auto status = call(
      options_, *impl_, [](Impl::Endpoint& e) { return e.kv.get(); }, &pb::KV::Stub::Range, request,
      response, used);
  RangeResult out;
  impl_->answered = status.ok() || classify(status) != CallStatus::kUnknown;
  if (!status.ok()) {
    out.status = classify(status);
    out.message = describe(status, impl_->endpoints[used].address) +
                  tls_failure(used, classify(status) == CallStatus::kUnknown);
    return out;
  }
  out.status = CallStatus::kOk;
  out.more = response.more();
  out.header_revision = response.header().revision();
  out.kvs.reserve(static_cast<std::size_t>(response.kvs_size()));
  for (const auto& kv : response.kvs()) out.kvs.push_back(from_pb(kv));
  return out;
}

TxnResult Client::txn(const std::vector<Compare>& compares, const std::vector<Op>& success,
                      const std::vector<Op>& failure) {
  pb::TxnRequest request;
  for (const auto& c : compares) {
    auto* cmp = request.add_compare();
    cmp->set_key(c.key);
    cmp->set_result(pb::Compare::EQUAL);
    if (c.target == Compare::Target::kModRevision) {
      cmp->set_target(pb::Compare::MOD);
      cmp->set_mod_revision(c.value);
    } else {
      cmp->set_target(pb::Compare::VERSION);
      cmp->set_version(c.value);
    }
  }
  for (const auto& op : success) to_pb(op, *request.add_success());
  for (const auto& op : failure) to_pb(op, *request.add_failure());
  pb::TxnResponse response;
  std::size_t used = 0;
  auto status = call(
      options_, *impl_, [](Impl::Endpoint& e) { return e.kv.get(); }, &pb::KV::Stub::Txn, request,
      response, used);
  TxnResult out;
  impl_->answered = status.ok() || classify(status) != CallStatus::kUnknown;
  if (!status.ok()) {
    out.status = classify(status);
    out.message = describe(status, impl_->endpoints[used].address) +
                  tls_failure(used, classify(status) == CallStatus::kUnknown);
    return out;
  }
  out.status = CallStatus::kOk;
  out.succeeded = response.succeeded();
  out.header_revision = response.header().revision();
  for (const auto& r : response.responses()) {
    if (!r.has_response_range()) continue;
    std::vector<KeyValue> kvs;
    for (const auto& kv : r.response_range().kvs()) kvs.push_back(from_pb(kv));
    out.gets.push_back(std::move(kvs));
  }
  return out;
}

// ------------------------------------------------------------ watch

struct Watch::State {
  const ClientOptions* options = nullptr;
  Client::Impl* impl = nullptr;
  std::string key;
  std::int64_t next_revision = 0;
  std::function<void(const WatchEvent&)> on_event;
  std::mutex mutex;
  std::condition_variable stopped;
  bool stopping = false;
  grpc::ClientContext* context = nullptr;  // the stream's, to cancel it from ~Watch
  std::thread thread;

  void run();
  // One stream on `endpoint` until it ends; the reason it ended (empty: stopping).
  std::string stream_once(Client::Impl::Endpoint& endpoint, const std::string& token);
};

Watch::Watch(std::unique_ptr<State> state) : state_(std::move(state)) {
  state_->thread = std::thread([s = state_.get()] { s->run(); });
}

Watch::~Watch() {
  {
    std::lock_guard lock(state_->mutex);
    state_->stopping = true;
    if (state_->context != nullptr) state_->context->TryCancel();
  }
  state_->stopped.notify_all();
  if (state_->thread.joinable()) state_->thread.join();
}

std::string Watch::State::stream_once(Client::Impl::Endpoint& endpoint, const std::string& token) {
  grpc::ClientContext context;
  // A member without a leader ends the stream instead of staying silent.
  context.AddMetadata("hasleader", "true");
  if (!token.empty()) context.AddMetadata("token", token);
  {
    std::lock_guard lock(mutex);
    if (stopping) return {};
    this->context = &context;
  }
  auto stream = endpoint.watch->Watch(&context);
  pb::WatchRequest request;
  auto* create = request.mutable_create_request();
  create->set_key(key);
  create->set_start_revision(next_revision);
  std::string why = "the stream ended";
  pb::WatchResponse response;
  if (stream->Write(request)) {
    while (stream->Read(&response)) {
      if (response.compact_revision() != 0) {
        // Cancelled: what we asked for is compacted. Go on from what is left.
        next_revision = response.compact_revision();
        on_event(WatchEvent{WatchEvent::Kind::kCompacted, response.compact_revision(), {}, {}});
        why.clear();
        break;
      }
      if (response.canceled()) {
        why = "cancelled: " + response.cancel_reason();
        break;
      }
      for (const auto& event : response.events()) {
        next_revision = event.kv().mod_revision() + 1;
        on_event(
            WatchEvent{WatchEvent::Kind::kPut, event.kv().mod_revision(), event.kv().value(), {}});
      }
    }
  }
  context.TryCancel();
  const auto status = stream->Finish();
  std::lock_guard lock(mutex);
  this->context = nullptr;
  if (stopping) return {};
  if (!status.ok() && status.error_code() != grpc::StatusCode::CANCELLED) {
    why = describe(status, endpoint.address);
  }
  return why;
}

void Watch::State::run() {
  std::size_t current = impl->pick();
  while (true) {
    auto& endpoint = impl->endpoints[current];
    std::string token;
    std::string why;
    if (auto a = authenticate(*options, *endpoint.auth, token); !a.ok()) {
      why = describe(a, endpoint.address);
    } else {
      why = stream_once(endpoint, token);
    }
    std::unique_lock lock(mutex);
    if (stopping) return;
    if (why.empty()) continue;  // compacted: at once, from the compact revision
    lock.unlock();
    on_event(WatchEvent{WatchEvent::Kind::kBroken, 0, {}, why});
    current = (current + 1) % impl->endpoints.size();
    lock.lock();
    // A short pause before the next endpoint, so a cluster that is down is not spun on.
    if (stopped.wait_for(lock, std::chrono::milliseconds(200), [&] { return stopping; })) return;
  }
}

std::unique_ptr<Watch> Client::watch(const std::string& key, std::int64_t from_revision,
                                     std::function<void(const WatchEvent&)> on_event) {
  auto state = std::make_unique<Watch::State>();
  state->options = &options_;
  state->impl = impl_.get();
  state->key = key;
  state->next_revision = from_revision;
  state->on_event = std::move(on_event);
  return std::make_unique<Watch>(std::move(state));
}

bool Client::last_call_answered() const { return impl_->answered.load(); }

std::vector<MemberStatus> Client::status() {
  std::vector<MemberStatus> out;
  for (auto& e : impl_->endpoints) {
    MemberStatus m;
    m.endpoint = e.address;
    pb::StatusRequest request;
    pb::StatusResponse response;
    auto status = call_with_deadline(options_, e.token, *e.maintenance,
                                     &pb::Maintenance::Stub::Status, request, response);
    if (!status.ok()) {
      m.error = status.error_message();
    } else {
      m.answered = true;
      m.member_id = response.header().member_id();
      m.leader_id = response.leader();
      m.db_size = response.dbsize();
      m.raft_term = response.raftterm();
      for (const auto& err : response.errors()) m.alarms.push_back(err);
    }
    out.push_back(std::move(m));
  }
  return out;
}

Result<void> Client::compact(std::int64_t revision) {
  pb::CompactionRequest request;
  request.set_revision(revision);
  request.set_physical(true);
  pb::CompactionResponse response;
  std::size_t used = 0;
  auto status = call(
      options_, *impl_, [](Impl::Endpoint& e) { return e.kv.get(); }, &pb::KV::Stub::Compact,
      request, response, used);
  if (!status.ok()) return Error{describe(status, impl_->endpoints[used].address)};
  return ok_result();
}

Result<void> Client::defragment_all() {
  for (auto& e : impl_->endpoints) {
    pb::DefragmentRequest request;
    pb::DefragmentResponse response;
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    if (!e.token.empty()) context.AddMetadata("token", e.token);
    auto status = e.maintenance->Defragment(&context, request, &response);
    if (!status.ok()) return Error{describe(status, e.address)};
  }
  return ok_result();
}

Result<void> Client::disarm_alarms() {
  pb::AlarmRequest request;
  request.set_action(pb::AlarmRequest::GET);
  request.set_alarm(pb::NONE);
  pb::AlarmResponse alarms;
  std::size_t used = 0;
  auto status = call(
      options_, *impl_, [](Impl::Endpoint& e) { return e.maintenance.get(); },
      &pb::Maintenance::Stub::Alarm, request, alarms, used);
  if (!status.ok()) return Error{describe(status, impl_->endpoints[used].address)};
  for (const auto& alarm : alarms.alarms()) {
    pb::AlarmRequest disarm;
    disarm.set_action(pb::AlarmRequest::DEACTIVATE);
    disarm.set_memberid(alarm.memberid());
    disarm.set_alarm(alarm.alarm());
    pb::AlarmResponse response;
    status = call(
        options_, *impl_, [](Impl::Endpoint& e) { return e.maintenance.get(); },
        &pb::Maintenance::Stub::Alarm, disarm, response, used);
    if (!status.ok()) return Error{describe(status, impl_->endpoints[used].address)};
  }
  return ok_result();
}

}  // namespace cdemo::store::etcd
