#include "cdemo/dds/participant.hpp"

#include <arpa/inet.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <system_error>
#include <unordered_map>

namespace cdemo::dds {

namespace fdds = eprosima::fastdds::dds;

namespace detail {

std::string& deserialize_failure() {
  thread_local std::string failure;
  return failure;
}

void report_refused(const std::string& topic, const eprosima::fastrtps::rtps::GUID_t& writer,
                    const std::string& why) {
  // A peer that sends garbage may send a lot of it: one line per topic per second,
  // and how many were refused since the last line.
  struct Window {
    std::chrono::steady_clock::time_point last{};
    std::uint64_t left_out = 0;
  };
  static std::mutex mutex;
  static std::unordered_map<std::string, Window> windows;
  const auto now = std::chrono::steady_clock::now();
  std::uint64_t left_out = 0;
  {
    std::lock_guard lock(mutex);
    Window& window = windows[topic];
    if (window.last != std::chrono::steady_clock::time_point{} &&
        now - window.last < std::chrono::seconds(1)) {
      ++window.left_out;
      return;
    }
    window.last = now;
    left_out = std::exchange(window.left_out, 0);
  }
  std::ostringstream who;
  who << writer;
  spdlog::warn("refused a sample on {} from writer {}: {}{}", topic, who.str(), why,
               left_out == 0 ? std::string()
                             : " (and " + std::to_string(left_out) + " more in the last second)");
}

}  // namespace detail

void validate(const DdsOptions& options) {
  // Fast DDS derives UDP ports from the domain id; above 232 they overflow 65535.
  if (options.domain_id < 0 || options.domain_id > 232) {
    throw std::invalid_argument("domain_id must be in [0, 232], got " +
                                std::to_string(options.domain_id));
  }
  if (options.participant_profile.empty()) {
    throw std::invalid_argument("participant_profile must not be empty");
  }
}

std::string resolve_qos_file(const DdsOptions& options) {
  if (!options.qos_file.empty()) return options.qos_file;
  if (const char* env = std::getenv("CDEMO_QOS_FILE"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed =
        exe.parent_path().parent_path() / CDEMO_INSTALL_DATADIR / "cdemo/qos/cdemo_qos.xml";
    if (std::filesystem::exists(installed, ec)) return installed.lexically_normal().string();
  }
  return CDEMO_DEFAULT_QOS_FILE;
}

Result<std::string> resolve_interface(const std::string& interface) {
  in_addr address{};
  if (inet_pton(AF_INET, interface.c_str(), &address) == 1) return interface;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return Error{"cannot list the network interfaces"};
  std::string found;
  for (const ifaddrs* i = list; i != nullptr && found.empty(); i = i->ifa_next) {
    if (i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET || interface != i->ifa_name) {
      continue;
    }
    char text[INET_ADDRSTRLEN] = {};
    const auto* in = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
    if (inet_ntop(AF_INET, &in->sin_addr, text, sizeof text) != nullptr) found = text;
  }
  freeifaddrs(list);
  if (found.empty()) return Error{"no IPv4 interface or address '" + interface + "'"};
  return found;
}

std::optional<std::uint32_t> first_uint32(const unsigned char* data, std::size_t length) {
  // 2-byte representation id, 2 bytes of options, then the body: 0x0000 is
  // big-endian CDR, 0x0001 little-endian. A @final struct has no header of its own.
  if (data == nullptr || length < 8 || data[0] != 0) return std::nullopt;
  const unsigned char* v = data + 4;
  if (data[1] == 1) {
    return static_cast<std::uint32_t>(v[0]) | static_cast<std::uint32_t>(v[1]) << 8 |
           static_cast<std::uint32_t>(v[2]) << 16 | static_cast<std::uint32_t>(v[3]) << 24;
  }
  if (data[1] == 0) {
    return static_cast<std::uint32_t>(v[3]) | static_cast<std::uint32_t>(v[2]) << 8 |
           static_cast<std::uint32_t>(v[1]) << 16 | static_cast<std::uint32_t>(v[0]) << 24;
  }
  return std::nullopt;
}

namespace {

class FirstFieldFilter final : public fdds::IContentFilter {
 public:
  explicit FirstFieldFilter(std::uint32_t wanted) { set(wanted); }
  // Fast DDS makes a filter on its discovery thread and evaluates it on the writing
  // thread, handing it over under locks of its own that ThreadSanitizer cannot see
  // (Debian's libfastrtps is not instrumented), and it may change the parameter of a
  // live filter. So the value is an atomic, stored with release and read with acquire:
  // well defined whatever the library does, and visible as such to TSan.
  void set(std::uint32_t wanted) { wanted_.store(wanted, std::memory_order_release); }
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& /*sample_info*/,
                const GUID_t& /*reader_guid*/) const override {
    const auto first = first_uint32(payload.data, payload.length);
    return first && *first == wanted_.load(std::memory_order_acquire);
  }

 private:
  std::atomic<std::uint32_t> wanted_{0};
};

}  // namespace

class FirstFieldFilterFactory final : public fdds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char* /*filter_class_name*/, const char* /*type_name*/,
                                     const fdds::TopicDataType* /*data_type*/,
                                     const char* /*filter_expression*/,
                                     const ParameterSeq& filter_parameters,
                                     fdds::IContentFilter*& filter_instance) override {
    // Called again with the same instance when the parameters change.
    if (filter_parameters.length() != 1 || filter_parameters[0] == nullptr) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    const char* text = filter_parameters[0];
    char* end = nullptr;
    const unsigned long value = std::strtoul(text, &end, 10);
    if (end == text || *end != '\0' || value > UINT32_MAX) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    // A new parameter for a filter in use: change it in place, never free it under a
    // thread that may be evaluating it.
    if (filter_instance != nullptr) {
      static_cast<FirstFieldFilter*>(filter_instance)->set(static_cast<std::uint32_t>(value));
    } else {
      filter_instance = new FirstFieldFilter(static_cast<std::uint32_t>(value));
    }
    return ReturnCode_t::RETCODE_OK;
  }
  ReturnCode_t delete_content_filter(const char* /*filter_class_name*/,
                                     fdds::IContentFilter* filter_instance) override {
    delete static_cast<FirstFieldFilter*>(filter_instance);
    return ReturnCode_t::RETCODE_OK;
  }
};

namespace {

std::mutex g_profiles_mutex;
std::string g_loaded_profiles;

void load_profiles(const std::string& path) {
  std::lock_guard lock(g_profiles_mutex);
  if (g_loaded_profiles == path) return;
  if (!std::filesystem::exists(path)) {
    throw std::runtime_error("QoS profiles file not found: " + path);
  }
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot load QoS profiles from " + path);
  }
  g_loaded_profiles = path;
  spdlog::debug("QoS profiles from {}", path);
}

// Limits every UDPv4 transport of the profile to `address`; a profile on the
// built-in transports gets one UDPv4 transport like the shipped ones.
void restrict_to_interface(fdds::DomainParticipantQos& qos, const std::string& address) {
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  auto& transports = qos.transport().user_transports;
  bool restricted = false;
  for (auto& transport : transports) {
    const auto* udp = dynamic_cast<const UDPv4TransportDescriptor*>(transport.get());
    if (udp == nullptr) continue;
    auto copy = std::make_shared<UDPv4TransportDescriptor>(*udp);
    copy->interfaceWhiteList = {address};
    transport = copy;
    restricted = true;
  }
  if (restricted) return;
  auto udp = std::make_shared<UDPv4TransportDescriptor>();
  udp->receiveBufferSize = 4U << 20U;
  udp->interfaceWhiteList = {address};
  transports.push_back(udp);
  qos.transport().use_builtin_transports = false;
}

void add_security(fdds::DomainParticipantQos& qos, const std::string& dir) {
  std::string files[std::size(kSecurityFiles)];
  for (std::size_t i = 0; i < std::size(kSecurityFiles); ++i) {
    const auto path = std::filesystem::absolute(std::filesystem::path(dir) / kSecurityFiles[i]);
    if (!std::filesystem::exists(path)) {
      throw std::runtime_error("security file not found: " + path.string());
    }
    files[i] = "file://" + path.string();
  }
  auto& p = qos.properties().properties();
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back(auth + "identity_ca", files[0]);
  p.emplace_back(auth + "identity_certificate", files[1]);
  p.emplace_back(auth + "private_key", files[2]);
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back(access + "permissions_ca", files[0]);
  p.emplace_back(access + "governance", files[3]);
  p.emplace_back(access + "permissions", files[4]);
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace

fdds::DomainParticipantQos participant_qos(const DdsOptions& options) {
  fdds::DomainParticipantQos qos;
  if (fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
          options.participant_profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("unknown participant profile '" + options.participant_profile +
                             "' in " + resolve_qos_file(options));
  }
  if (!options.interface.empty()) {
    auto address = resolve_interface(options.interface);
    if (!address) throw std::runtime_error("--interface: " + address.error().message);
    restrict_to_interface(qos, address.value());
  }
  if (!options.security_dir.empty()) add_security(qos, options.security_dir);
  return qos;
}

Participant::Participant(const DdsOptions& options, const std::string& name)
    : domain_id_(options.domain_id) {
  validate(options);
  // Once a process (issue 26: a settings typo turned security off and nothing said so).
  if (options.security_dir.empty()) {
    static std::once_flag said;
    std::call_once(said, [&] {
      spdlog::warn("DDS Security is off: anyone on domain {} can read and write", domain_id_);
    });
  }
  load_profiles(resolve_qos_file(options));
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos = participant_qos(options);
  qos.name(name);
  participant_ = factory->create_participant(options.domain_id, qos);
  if (participant_ == nullptr) {
    throw std::runtime_error("cannot create DDS participant on domain " +
                             std::to_string(options.domain_id));
  }
  fdds::PublisherQos pub_qos = fdds::PUBLISHER_QOS_DEFAULT;
  fdds::SubscriberQos sub_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  if (!options.partition.empty()) {
    pub_qos.partition().push_back(options.partition.c_str());
    sub_qos.partition().push_back(options.partition.c_str());
  }
  filter_factory_ = std::make_unique<FirstFieldFilterFactory>();
  if (participant_->register_content_filter_factory(
          kFirstFieldFilterClass, filter_factory_.get()) != ReturnCode_t::RETCODE_OK) {
    factory->delete_participant(participant_);
    throw std::runtime_error("cannot register the content filter " +
                             std::string(kFirstFieldFilterClass));
  }
  publisher_ = participant_->create_publisher(pub_qos);
  subscriber_ = participant_->create_subscriber(sub_qos);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("cannot create DDS publisher/subscriber");
  }
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  (void)participant_->unregister_content_filter_factory(kFirstFieldFilterClass);
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::ContentFilteredTopic* Participant::make_filtered_topic(fdds::Topic* related,
                                                             const std::string& name,
                                                             std::uint32_t first_field) {
  const std::string filtered_name = name + "|first=" + std::to_string(first_field);
  std::lock_guard lock(mutex_);
  if (auto it = filtered_topics_.find(filtered_name); it != filtered_topics_.end()) {
    return it->second;
  }
  auto* filtered = participant_->create_contentfilteredtopic(
      filtered_name, related, "first = %0", {std::to_string(first_field)}, kFirstFieldFilterClass);
  if (filtered == nullptr)
    throw std::runtime_error("cannot create filtered topic " + filtered_name);
  filtered_topics_[filtered_name] = filtered;
  return filtered;
}

fdds::Topic* Participant::make_topic(const std::string& name, fdds::TypeSupport& type) {
  const std::string type_name = type.get_type_name();
  if (auto it = topics_.find(name); it != topics_.end()) {
    if (it->second->get_type_name() != type_name) {
      throw std::logic_error("topic " + name + " has type " + it->second->get_type_name() +
                             ", not " + type_name);
    }
    return it->second;
  }
  // Fast DDS keeps the first registration of a type name and answers OK to a later
  // one it deems equal (same name, size and key), so a type registered by other code
  // would silently stand in for the safe one: check what is registered.
  (void)type.register_type(participant_);
  const fdds::TypeSupport registered = participant_->find_type(type_name);
  if (registered.empty() || dynamic_cast<const SafeType*>(registered.get()) == nullptr) {
    throw std::logic_error("type " + type_name +
                           " is registered with a type that does not refuse malformed samples");
  }
  auto* topic = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("cannot create topic " + name);
  topics_[name] = topic;
  return topic;
}

}  // namespace cdemo::dds
