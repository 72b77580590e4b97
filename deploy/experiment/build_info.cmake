# Writes build_info.hpp (version, commit, whether the tree had uncommitted changes) at
# every build, touching it only when it changes, so experiment.json names the code.
execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse HEAD OUTPUT_VARIABLE commit
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE commit_status)
if(NOT commit_status EQUAL 0)
  set(commit "unknown")
endif()
execute_process(COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
                OUTPUT_VARIABLE changes ERROR_QUIET)
if(changes STREQUAL "")
  set(dirty false)
else()
  set(dirty true)
endif()
file(WRITE "${OUT}.tmp"
"#pragma once
// Generated at build time by deploy/experiment/build_info.cmake; never committed.
namespace cdemo::experiment {
inline constexpr const char* kVersion = \"${VERSION}\";
inline constexpr const char* kCommit = \"${commit}\";
inline constexpr bool kTreeDirty = ${dirty};
}  // namespace cdemo::experiment
")
configure_file("${OUT}.tmp" "${OUT}" COPYONLY)
