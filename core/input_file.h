// Reading a file the user named (a scenario, a motor model, a URDF) with a bound on its size, so
// that a huge or endless file (/dev/zero, /proc/self/mem, 5 MB of keys) is refused with one line
// instead of taking minutes, gigabytes or an internal error.
#pragma once

#include <cstdint>
#include <string>

namespace trackbench {

// The whole file. Throws ConfigError "PATH: no such file", "PATH: cannot be read (REASON)" or
// "PATH: larger than LIMIT (WHAT files are at most LIMIT; docs/outputs.md, Limits)" where `what`
// names the kind of file ("a scenario or motor model file").
std::string read_input_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what);

// "1 MiB", "4 MiB", "512 kiB", "300 bytes": a byte count as a person reads it.
std::string bytes_text(std::uintmax_t bytes);

}  // namespace trackbench
