#pragma once

#include <map>
#include <set>
#include <string>

#include "cdemo/core/result.hpp"

// A program's --settings file (CLI11's TOML/INI reader) checked before any of it is
// trusted (issue 26: CLI11 ignores keys it does not know, so `security_dir = ...`, with
// an underscore, started the store without DDS Security and nothing said so). The file
// must be a regular text file of at most 1 MiB; every line is blank, a comment (# or ;),
// a [section] naming a subcommand, or `key = value` with a key the program (or that
// subcommand) has. Errors name the file, the line and the key:
//   "store.ini:3: unknown key 'security_dir' (did you mean 'security-dir'?)".
namespace cdemo::util {

struct SettingsKeys {
  std::set<std::string> top;                              // the program's own options
  std::map<std::string, std::set<std::string>> sections;  // a subcommand's options
};

[[nodiscard]] Result<void> check_settings_file(const std::string& path, const SettingsKeys& keys);

}  // namespace cdemo::util
