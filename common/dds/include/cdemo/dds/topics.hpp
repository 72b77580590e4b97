#pragma once

// Topic names and QoS profile names (deploy/qos/cdemo_qos.xml). docs/topics.md
// lists each topic with its type, key and QoS.
namespace cdemo::dds {

inline constexpr const char* kDecisionRequestTopic = "cdemo/decision_request";
inline constexpr const char* kTeacherFeedbackTopic = "cdemo/teacher_feedback";
inline constexpr const char* kCorrectionsTopic = "cdemo/corrections";
inline constexpr const char* kCorrectionSubmitTopic = "cdemo/correction_submit";
// Retract and revert (type CorrectionSubmit): only teacher identities may publish it
// under DDS Security; the store refuses both on kCorrectionSubmitTopic (docs/security.md).
inline constexpr const char* kTeacherCommandTopic = "cdemo/teacher_command";
inline constexpr const char* kCorrectionReplyTopic = "cdemo/correction_reply";
inline constexpr const char* kCatchUpTopic = "cdemo/catch_up";
inline constexpr const char* kCatchUpCorrectionsTopic = "cdemo/catch_up_corrections";
inline constexpr const char* kStoreStatusTopic = "cdemo/store_status";
inline constexpr const char* kRobotStatusTopic = "cdemo/robot_status";
inline constexpr const char* kWorldTruthTopic = "cdemo/world_truth";
inline constexpr const char* kTrialResultTopic = "cdemo/trial_result";
// A raw DDS echo (`teacher_station --answer-pings`): a DecisionRequest on kPingTopic
// comes straight back as a TeacherFeedback on kPongTopic, written on the DDS thread
// with the command profiles. The floor of the teacher round trip, measured between
// the same two processes (bench/teacher_roundtrip_bench.cpp).
inline constexpr const char* kPingTopic = "cdemo/ping";
inline constexpr const char* kPongTopic = "cdemo/pong";

// Reliable, volatile, keep-last 1 per request key: requests, answers, submissions, replies.
inline constexpr const char* kCommandWriterProfile = "cdemo_command_writer";
inline constexpr const char* kCommandReaderProfile = "cdemo_command_reader";
// Reliable, transient-local, newest sample of every instance.
inline constexpr const char* kCorrectionsWriterProfile = "cdemo_corrections_writer";
inline constexpr const char* kCorrectionsReaderProfile = "cdemo_corrections_reader";
// Reliable, transient-local, keep-last 1, automatic liveliness with a 3 s lease.
inline constexpr const char* kStatusWriterProfile = "cdemo_status_writer";
inline constexpr const char* kStatusReaderProfile = "cdemo_status_reader";
// The store's status: liveliness asserted by its own writes (deploy/qos/cdemo_qos.xml says why).
inline constexpr const char* kStoreStatusWriterProfile = "cdemo_store_status_writer";

inline constexpr const char* kLoopbackParticipantProfile = "cdemo_loopback";
inline constexpr const char* kLanParticipantProfile = "cdemo_lan";

}  // namespace cdemo::dds
