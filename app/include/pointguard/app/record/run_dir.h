#pragma once
// What a directory a command was given holds, for the commands that read a run's log.csv
// (`plot`, `replay`): a directory without one is named for what it is (a `track` output,
// a dataset) instead of "log.csv: cannot open for reading".
#include <filesystem>
#include <string_view>

namespace pointguard::app {

// Throws std::runtime_error when `dir` has no log.csv, saying what `dir` is instead and what
// `command` takes.
void RequireRunLog(const std::filesystem::path& dir, std::string_view command);

}  // namespace pointguard::app
