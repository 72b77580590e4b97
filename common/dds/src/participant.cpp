#include "cdemo/dds/participant.hpp"

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <filesystem>

namespace cdemo::dds {

namespace fdds = eprosima::fastdds::dds;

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
  return CDEMO_DEFAULT_QOS_FILE;
}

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
}

}  // namespace

Participant::Participant(const DdsOptions& options, const std::string& name)
    : domain_id_(options.domain_id) {
  validate(options);
  load_profiles(resolve_qos_file(options));
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(options.participant_profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("unknown participant profile '" + options.participant_profile +
                             "' in " + resolve_qos_file(options));
  }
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
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic* Participant::make_topic(const std::string& name, fdds::TypeSupport& type) {
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    // Already registered under this name is fine; anything else surfaces at create_topic.
  }
  auto* topic = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("cannot create topic " + name);
  topics_[name] = topic;
  return topic;
}

}  // namespace cdemo::dds
