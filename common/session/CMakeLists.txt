# The teaching session file (docs/formats.md, "Session file"): what a teacher station
# writes while it teaches, and what --from-session and cdemo_replay --session read.
add_library(cdemo_session STATIC src/session.cpp)
target_include_directories(cdemo_session PUBLIC include)
target_link_libraries(cdemo_session PUBLIC cdemo_core cdemo_formats nlohmann_json::nlohmann_json
  PRIVATE cdemo_warnings)
