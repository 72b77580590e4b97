#pragma once
// The raw Fast DDS floors of store_bench: the same types and QoS profiles as the
// store's request/reply and corrections topics, on topics of their own, with nothing
// behind them but an echo (request/reply) or a timestamp (fan-out).

namespace cdemo::bench {

inline constexpr const char* kEchoRequestTopic = "cdemo/bench/echo_request";
inline constexpr const char* kEchoReplyTopic = "cdemo/bench/echo_reply";
inline constexpr const char* kFanOutTopic = "cdemo/bench/fan_out";

}  // namespace cdemo::bench
