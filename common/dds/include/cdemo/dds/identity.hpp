#pragma once

#include <cstdint>

// Identities of the processes that send requests (docs/topics.md, "Identities").
// Request ids are a counter within an incarnation; the incarnation is what makes
// (incarnation, request_id) unique across restarts and clock steps, so neither
// draw depends on the clock or the pid.
namespace cdemo::dds {

// A random 64-bit incarnation from std::random_device, never 0 (0 means "none":
// a sample from a client that predates incarnations).
[[nodiscard]] std::uint64_t random_incarnation();

// A random 32-bit reply address for the first-member filter, never 0. Two processes
// may draw the same one (1 in 2^32 per pair): each then also receives the other's
// replies, which it ignores because their incarnation is not its own.
[[nodiscard]] std::uint32_t random_client_id();

}  // namespace cdemo::dds
