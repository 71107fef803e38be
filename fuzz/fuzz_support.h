// What every fuzz target shares (docs/testing.md, "Fuzzing").
//
// The policy: a loader given bad input throws trackbench::ConfigError with a one-line message;
// that is the documented outcome and the target returns normally. Anything else is a finding and
// ends the process: another exception type (it escapes LLVMFuzzerTestOneInput, std::terminate
// aborts), a ConfigError whose message is empty or runs over several lines, a crash, a hang
// (libFuzzer's -timeout) or a sanitizer report.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/error.h"

namespace trackbench::fuzz {

// A file in a folder of this process's own, rewritten for every input: the loaders read files,
// and their messages name them. The folder is removed at exit.
const std::string& scratch_file(const std::string& name);
void write_file(const std::string& path, const std::uint8_t* data, std::size_t size);

// The contract of ConfigError's message: one line, not empty. Aborts (a finding) otherwise.
void check_message(const ConfigError& e);

}  // namespace trackbench::fuzz
