#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

// A generated PubSubType whose deserialize() turns every exception into "not a valid
// sample": Fast CDR throws BadParamException for a boolean byte other than 0/1 (and
// NotEnoughMemoryException for a truncated sample of some types), and the generated
// code lets it escape into the DDS thread, which would end the program. Every topic a
// Participant makes uses it (participant.hpp), so no program can be ended this way.
namespace cdemo::dds {

template <typename Base>
class SafePubSubType : public Base {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return Base::deserialize(payload, data);
    } catch (...) {
      return false;
    }
  }
};

}  // namespace cdemo::dds
