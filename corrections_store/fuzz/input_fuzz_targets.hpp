#pragma once

#include <cstddef>
#include <cstdint>

// Fuzz entry points for hostile input beyond the store's own (docs/store.md, "Fuzzing"):
// every file reader and every DDS sample decoder of the programs. Each runs one input
// and aborts (naming the invariant) when one breaks; a crash or a sanitizer report is a
// finding too.
namespace cdemo::input_fuzz {

// The bytes as a corrections file (strict, as import and replay read it, and
// skipping bad entries, as a robot reads its cache and --corrections), as a JSON Lines
// states file through the replay tool, and as any JSON through the bounded parser.
int json_readers(const std::uint8_t* data, std::size_t size);
// The bytes as a decision configuration and as a scenario (YAML).
int yaml_readers(const std::uint8_t* data, std::size_t size);
// The first byte picks one of the IDL's types, the rest is a CDR sample of it: decoded
// with the type support every program's readers use, then through the converter of
// whichever program reads that topic.
int dds_samples(const std::uint8_t* data, std::size_t size);
// The bytes as the file of `corrections_store import`: read from a file, each live
// correction made an add request and committed to a fresh in-memory store.
int cli_import(const std::uint8_t* data, std::size_t size);

// Number of IDL types dds_samples picks from (the first byte modulo this).
inline constexpr std::uint8_t kSampleTypes = 12;

}  // namespace cdemo::input_fuzz
