#pragma once

#include <fastrtps/types/TypesBase.h>

#include <atomic>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "cdemo/core/result.hpp"

namespace cdemo::dds {

// Where a process joins DDS. Defaults work on one host.
struct DdsOptions {
  int domain_id = 0;
  // Fast DDS XML profiles; empty: resolve_qos_file's search.
  std::string qos_file;
  std::string participant_profile = "cdemo_loopback";
  // Optional DDS partition, to keep parallel tests or teams apart on one domain.
  std::string partition;
  // Optional network interface, an IPv4 address or a name (eth0): the profile's UDP
  // transports are limited to it (an interface whitelist). Empty: the profile's.
  std::string interface;
  // Optional DDS Security: a folder holding this participant's identity, with the
  // names of kSecurityFiles (deploy/security/make-certs.sh makes them). Empty: none.
  std::string security_dir;
};

// The files of a security folder, in the order of the DDS Security properties: the
// identity CA (also the permissions CA), the identity certificate, its private key,
// the signed governance and the signed permissions.
inline constexpr const char* kSecurityFiles[] = {"ca.pem", "identity.pem", "identity.key",
                                                 "governance.p7s", "permissions.p7s"};

// Throws std::invalid_argument naming the bad field.
void validate(const DdsOptions& options);

// The content filter class of readers that want only the samples whose first
// member, an unsigned long (client_id, robot_id), has one value. Every Participant
// registers it, so the writer applies it: a reply travels only to the client it
// answers, not to every client on the topic. Expression "first = %0", one parameter.
inline constexpr const char* kFirstFieldFilterClass = "CDEMO_FIRST_UINT32";

// The first member of a serialized @final sample, or nullopt if it is too short or
// not plain CDR.
[[nodiscard]] std::optional<std::uint32_t> first_uint32(const unsigned char* data,
                                                        std::size_t length);

class FirstFieldFilterFactory;

// Marks a type registration that never lets a malformed sample escape (SafePubSubType):
// Participant registers nothing else, and refuses a type name already registered as
// anything else.
class SafeType {
 public:
  virtual ~SafeType() = default;
};

namespace detail {
// Why the last deserialize() on this thread failed; empty when it did not. Reader
// clears it before each take and reads it after, on the same DDS thread.
std::string& deserialize_failure();
// Logs a refused sample (at most one line per topic per second, with a count of the
// ones left out), naming the topic and the writer.
void report_refused(const std::string& topic, const eprosima::fastrtps::rtps::GUID_t& writer,
                    const std::string& why);
}  // namespace detail

// A generated PubSubType whose deserialize() never throws and never fails in a way
// the DDS layer could act on: Fast CDR throws BadParamException for a boolean byte
// other than 0/1 (and the generated code only catches NotEnoughMemoryException), and
// an exception escaping into the DDS thread ends the process. A sample that does not
// decode is handed up as a default sample with the reason noted in
// detail::deserialize_failure(), so that the Reader, which knows the topic and the
// writer, refuses it with a log line (a failed deserialize() would be dropped by Fast
// DDS with no word of who sent it).
template <typename Base>
class SafePubSubType : public Base, public SafeType {
 public:
  using type = typename Base::type;

  // False, with the reason in `why`, if the payload does not decode; never throws.
  bool decode(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data,
              std::string& why) {
    try {
      if (Base::deserialize(payload, data)) return true;
      why = "truncated sample";
    } catch (const std::exception& e) {
      why = e.what();
    } catch (...) {
      why = "unknown exception";
    }
    if (why.empty()) why = "malformed sample";
    return false;
  }

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    std::string why;
    if (decode(payload, data, why)) return true;
    *static_cast<type*>(data) = type{};
    detail::deserialize_failure() = why;
    return true;
  }
};

// The safe registration of `TopicType`: itself if it is one already.
template <typename TopicType>
using SafeTypeOf = std::conditional_t<std::is_base_of_v<SafeType, TopicType>, TopicType,
                                      SafePubSubType<TopicType>>;

// The profiles file that `options` resolves to: options.qos_file, else
// $CDEMO_QOS_FILE, else <dir of this executable>/../share/cdemo/qos/cdemo_qos.xml when
// it exists (an installed tree), else the copy in the source tree (a build tree).
[[nodiscard]] std::string resolve_qos_file(const DdsOptions& options);

// The IPv4 address of `interface`: itself when it is one, else the first IPv4 address
// of the interface of that name. Error when there is none.
[[nodiscard]] Result<std::string> resolve_interface(const std::string& interface);

// The participant QoS of options.participant_profile (profiles must be loaded), with
// options.interface and options.security_dir applied. Throws std::runtime_error.
[[nodiscard]] eprosima::fastdds::dds::DomainParticipantQos participant_qos(
    const DdsOptions& options);

// Owns a DomainParticipant with one publisher and one subscriber, created in order
// and deleted in reverse in the destructor. Writers and readers made from it must
// be destroyed before it.
class Participant {
 public:
  // Throws std::runtime_error when the profiles cannot be loaded or any entity fails.
  Participant(const DdsOptions& options, const std::string& name);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // The topic named `name` of type `TopicType` (a fastddsgen PubSubType), created once,
  // always with the type's SafePubSubType. Throws std::logic_error if the topic exists
  // with another type, or the type name is registered with a type that is not safe.
  template <typename TopicType>
  eprosima::fastdds::dds::Topic* topic(const std::string& name) {
    eprosima::fastdds::dds::TypeSupport type(new SafeTypeOf<TopicType>());
    std::lock_guard lock(mutex_);
    return make_topic(name, type);
  }

  // The topic `name` seen through the first-member filter: only samples whose first
  // member is `first_field`.
  template <typename TopicType>
  eprosima::fastdds::dds::ContentFilteredTopic* filtered_topic(const std::string& name,
                                                               std::uint32_t first_field) {
    auto* related = topic<TopicType>(name);
    return make_filtered_topic(related, name, first_field);
  }

  [[nodiscard]] eprosima::fastdds::dds::DomainParticipant* raw() const { return participant_; }
  [[nodiscard]] eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  [[nodiscard]] eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  [[nodiscard]] int domain_id() const { return domain_id_; }

 private:
  // Called with mutex_ held.
  eprosima::fastdds::dds::Topic* make_topic(const std::string& name,
                                            eprosima::fastdds::dds::TypeSupport& type);
  eprosima::fastdds::dds::ContentFilteredTopic* make_filtered_topic(
      eprosima::fastdds::dds::Topic* related, const std::string& name, std::uint32_t first_field);

  std::mutex mutex_;
  int domain_id_ = 0;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, eprosima::fastdds::dds::ContentFilteredTopic*> filtered_topics_;
  std::unique_ptr<FirstFieldFilterFactory> filter_factory_;
};

// A typed DataWriter from a QoS profile.
template <typename TopicType>
class Writer : private eprosima::fastdds::dds::DataWriterListener {
 public:
  using Sample = typename TopicType::type;

  Writer(Participant& participant, const std::string& topic_name, const std::string& profile)
      : participant_(participant) {
    auto* topic = participant.topic<TopicType>(topic_name);
    writer_ = participant.publisher()->create_datawriter_with_profile(
        topic, profile, this, eprosima::fastdds::dds::StatusMask::publication_matched());
    if (writer_ == nullptr) {
      throw std::runtime_error("cannot create writer on " + topic_name + " with profile " +
                               profile);
    }
  }
  ~Writer() override {
    if (writer_ != nullptr) {
      writer_->set_listener(nullptr);
      participant_.publisher()->delete_datawriter(writer_);
    }
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  [[nodiscard]] bool write(const Sample& sample) {
    return writer_->write(const_cast<Sample*>(&sample));
  }
  [[nodiscard]] int matched() const { return matched_.load(); }
  [[nodiscard]] eprosima::fastdds::dds::DataWriter* raw() const { return writer_; }

 private:
  void on_publication_matched(
      eprosima::fastdds::dds::DataWriter* /*writer*/,
      const eprosima::fastdds::dds::PublicationMatchedStatus& info) override {
    matched_.store(info.current_count);
  }

  Participant& participant_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::atomic<int> matched_{0};
};

// A typed DataReader that hands every valid sample to a callback on the DDS thread.
// Nothing from the network can end the process through it: the type is always a
// SafePubSubType, a sample that does not decode is refused, and an exception thrown
// by a callback is caught; each is logged (rate-limited) with the topic and the writer.
template <typename TopicType>
class Reader : private eprosima::fastdds::dds::DataReaderListener {
 public:
  using Sample = typename TopicType::type;
  using OnSample = std::function<void(const Sample&, const eprosima::fastdds::dds::SampleInfo&)>;
  using OnLiveliness = std::function<void(const eprosima::fastdds::dds::LivelinessChangedStatus&)>;

  // `only_first_field`: receive only the samples whose first member has this value
  // (kFirstFieldFilterClass), filtered by the writer.
  Reader(Participant& participant, const std::string& topic_name, const std::string& profile,
         OnSample on_sample, OnLiveliness on_liveliness = {},
         std::optional<std::uint32_t> only_first_field = std::nullopt)
      : participant_(participant),
        topic_name_(topic_name),
        on_sample_(std::move(on_sample)),
        on_liveliness_(std::move(on_liveliness)) {
    eprosima::fastdds::dds::TopicDescription* topic =
        only_first_field ? static_cast<eprosima::fastdds::dds::TopicDescription*>(
                               participant.filtered_topic<TopicType>(topic_name, *only_first_field))
                         : participant.topic<TopicType>(topic_name);
    using eprosima::fastdds::dds::StatusMask;
    reader_ = participant.subscriber()->create_datareader_with_profile(
        topic, profile, this,
        StatusMask::data_available()
            << StatusMask::subscription_matched() << StatusMask::liveliness_changed());
    if (reader_ == nullptr) {
      throw std::runtime_error("cannot create reader on " + topic_name + " with profile " +
                               profile);
    }
  }
  ~Reader() override {
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      participant_.subscriber()->delete_datareader(reader_);
    }
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  [[nodiscard]] int matched() const { return matched_.load(); }
  [[nodiscard]] eprosima::fastdds::dds::DataReader* raw() const { return reader_; }

 private:
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    Sample sample;
    eprosima::fastdds::dds::SampleInfo info;
    std::string& failure = detail::deserialize_failure();
    for (;;) {
      failure.clear();
      if (reader->take_next_sample(&sample, &info) != ReturnCode_t::RETCODE_OK) break;
      const auto writer = info.sample_identity.writer_guid();
      if (!failure.empty()) {
        detail::report_refused(topic_name_, writer, "malformed sample: " + failure);
        continue;
      }
      if (!info.valid_data || !on_sample_) continue;
      try {
        on_sample_(sample, info);
      } catch (const std::exception& e) {
        detail::report_refused(topic_name_, writer, std::string("callback threw: ") + e.what());
      } catch (...) {
        detail::report_refused(topic_name_, writer, "callback threw a non-standard exception");
      }
    }
  }
  void on_subscription_matched(
      eprosima::fastdds::dds::DataReader* /*reader*/,
      const eprosima::fastdds::dds::SubscriptionMatchedStatus& info) override {
    matched_.store(info.current_count);
  }
  void on_liveliness_changed(
      eprosima::fastdds::dds::DataReader* /*reader*/,
      const eprosima::fastdds::dds::LivelinessChangedStatus& status) override {
    if (!on_liveliness_) return;
    try {
      on_liveliness_(status);
    } catch (const std::exception& e) {
      detail::report_refused(topic_name_, {},
                             std::string("liveliness callback threw: ") + e.what());
    } catch (...) {
      detail::report_refused(topic_name_, {}, "liveliness callback threw");
    }
  }

  Participant& participant_;
  std::string topic_name_;
  OnSample on_sample_;
  OnLiveliness on_liveliness_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::atomic<int> matched_{0};
};

}  // namespace cdemo::dds
