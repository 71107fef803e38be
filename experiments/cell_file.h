// One cell's file, cells/cNNNNNNNN.csv: its rows of trials.csv (one per compare entry), then one
// trailer line that says whose and how long they are:
//
//   # trackbench cell 5 of experiment 9f0c1e2d3b4a5968, 2 rows, crc32 1a2b3c4d
//
// The experiment is FNV-1a 64 of the folder's experiment.json, the checksum zlib's CRC-32 of the
// bytes of the rows (everything before the trailer). A resumed or merged experiment takes a cell
// only when all of it checks against what the experiment expects of that cell (check_cell_file);
// trials.csv holds the rows alone, so its format does not change.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace trackbench::experiments {

// What a cell file must hold to be the cell `index` of the experiment `experiment_id`.
struct CellExpectation {
  std::uint64_t experiment_id = 0;
  std::int64_t index = 0;
  std::size_t columns = 0;  // fields in every row (trials.csv's columns)
  // The leading fields of each row, in order: cell, grid_point, trial, seed, entry.
  std::vector<std::vector<std::string>> row_keys;
};

// The identity of an experiment folder: FNV-1a 64 of its experiment.json.
std::uint64_t experiment_id(const std::string& experiment_json);

// The file's text: the rows, then the trailer.
std::string cell_file_text(const std::string& rows, std::uint64_t experiment_id, std::int64_t index);

// The rows of a cell file when it is the cell expected; otherwise why not, in a few words
// ("no trailer line: truncated or not a cell file", "crc32 ... differs ...").
struct CellCheck {
  std::optional<std::string> rows;
  std::string why;
};
CellCheck check_cell_file(const std::filesystem::path& file, const CellExpectation& expected);

}  // namespace trackbench::experiments
