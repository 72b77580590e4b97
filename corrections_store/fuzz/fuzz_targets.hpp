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
// The bytes as a corrections file for `import`: whatever parses must validate.
int import_text(const std::uint8_t* data, std::size_t size);

}  // namespace cdemo::store_fuzz
