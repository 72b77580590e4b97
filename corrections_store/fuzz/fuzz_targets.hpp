#pragma once

#include <cstddef>
#include <cstdint>

// Fuzz entry points of the corrections store (docs/store.md, "Fuzzing"). Each runs
// one input through the code the store runs on it and aborts if an invariant breaks.
namespace cdemo::store_fuzz {

// The bytes as a CDR-encoded CorrectionSubmit sample, through the store's
// deserialisation, conversion and validation; a valid request is then committed to
// a fresh in-memory store holding one correction, and the outcome checked.
int submit_sample(const std::uint8_t* data, std::size_t size);
// What submit_sample did with an input, for the replay test to check against what
// the input is meant to be (it still aborts when an invariant breaks).
enum class SubmitResult {
  kNotDecoded,    // not a CorrectionSubmit sample
  kNotConverted,  // store_service::from_msg refused it
  kInvalid,       // store::validate_request refused it
  kRejected,      // the store refused it (e.g. an unknown target)
  kDuplicate,
  kCommitted,
};
[[nodiscard]] SubmitResult replay_submit(const std::uint8_t* data, std::size_t size);
[[nodiscard]] const char* to_string(SubmitResult result);
// The bytes as a corrections file for `import`: whatever parses must validate.
int import_text(const std::uint8_t* data, std::size_t size);
// The corrections import_text found in the text; -1 when it does not parse.
[[nodiscard]] int replay_import(const std::uint8_t* data, std::size_t size);

}  // namespace cdemo::store_fuzz
