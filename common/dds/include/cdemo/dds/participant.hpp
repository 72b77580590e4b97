#pragma once

#include <fastrtps/types/TypesBase.h>

#include <atomic>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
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

#include "cdemo/core/result.hpp"
#include "cdemo/dds/safe_type.hpp"

namespace cdemo::dds {

// Where a process joins DDS. Defaults work on one host.
struct DdsOptions {
  int domain_id = 0;
  // Fast DDS XML profiles; empty: $CDEMO_QOS_FILE, else the copy in this source tree.
  std::string qos_file;
  std::string participant_profile = "cdemo_loopback";
  // Optional DDS partition, to keep parallel tests or teams apart on one domain.
  std::string partition;
};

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

// The profiles file that `options` resolves to.
[[nodiscard]] std::string resolve_qos_file(const DdsOptions& options);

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

  // The topic named `name` of type `TopicType` (a fastddsgen PubSubType), created once.
  template <typename TopicType>
  eprosima::fastdds::dds::Topic* topic(const std::string& name) {
    std::lock_guard lock(mutex_);
    if (auto it = topics_.find(name); it != topics_.end()) return it->second;
    // Every reader of every program: a malformed sample is dropped, never thrown.
    eprosima::fastdds::dds::TypeSupport type(new SafePubSubType<TopicType>());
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
  // For keys used once (a request, its reply): writes, then unregisters the instance.
  // Otherwise writer and readers each keep one instance per key for ever, and past
  // the profile's max_instances writes fail and readers drop samples. The sample
  // stays in the writer's history until every reader has acknowledged it (the
  // command writer profile keeps 2 per instance: the sample and the unregistration).
  // False if either failed; every caller may safely send the sample again.
  [[nodiscard]] bool write_once(const Sample& sample) {
    auto* data = const_cast<Sample*>(&sample);
    if (writer_->write(data) != true) return false;
    return writer_->unregister_instance(data, eprosima::fastrtps::rtps::c_InstanceHandle_Unknown) ==
           ReturnCode_t::RETCODE_OK;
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
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && on_sample_) on_sample_(sample, info);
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
    if (on_liveliness_) on_liveliness_(status);
  }

  Participant& participant_;
  OnSample on_sample_;
  OnLiveliness on_liveliness_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::atomic<int> matched_{0};
};

}  // namespace cdemo::dds
