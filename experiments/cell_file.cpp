#include "experiments/cell_file.h"

#include <zlib.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "experiments/experiment.h"

namespace trackbench::experiments {

namespace {

std::uint32_t crc32_of(const std::string& bytes) {
  // zlib's crc32 takes a uInt length: feed it in pieces so any size is checksummed whole.
  uLong crc = crc32(0L, Z_NULL, 0);
  for (std::size_t at = 0; at < bytes.size(); at += 1u << 30) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - at, 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + at), static_cast<uInt>(n));
  }
  return static_cast<std::uint32_t>(crc);
}

std::string trailer(std::int64_t index, std::uint64_t experiment, std::size_t rows, std::uint32_t crc) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "# trackbench cell %lld of experiment %016" PRIx64 ", %zu rows, crc32 %08" PRIx32 "\n",
                static_cast<long long>(index), experiment, rows, crc);
  return buf;
}

// The records of RFC 4180 text, each as its fields (a quoted field may hold commas and newlines).
std::vector<std::vector<std::string>> csv_records(const std::string& text) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"')
        fields.back() += text[++i];
      else if (c == '"')
        quoted = false;
      else
        fields.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c == '\n') {
      records.push_back(std::move(fields));
      fields.assign(1, "");
    } else {
      fields.back() += c;
    }
  }
  if (quoted || fields.size() > 1 || !fields.front().empty()) records.push_back(std::move(fields));
  return records;
}

std::string join(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
  return out;
}

}  // namespace

std::uint64_t experiment_id(const std::string& experiment_json) { return fnv1a64(experiment_json); }

std::string cell_file_text(const std::string& rows, std::uint64_t experiment, std::int64_t index) {
  return rows + trailer(index, experiment, csv_records(rows).size(), crc32_of(rows));
}

CellCheck check_cell_file(const std::filesystem::path& file, const CellExpectation& expected) {
  CellCheck out;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    out.why = "cannot be read";
    return out;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  // The trailer is the last line: a file cut short has lost it.
  const std::size_t start = text.size() < 2 ? std::string::npos : text.rfind('\n', text.size() - 2);
  const std::size_t at = start == std::string::npos ? 0 : start + 1;
  const std::string last = text.substr(at);
  if (text.empty() || text.back() != '\n' || last.rfind("# trackbench cell ", 0) != 0) {
    out.why = "no trailer line (cut short, or not written as a cell of this version)";
    return out;
  }
  long long index = 0;
  std::uint64_t experiment = 0;
  std::size_t rows = 0;
  std::uint32_t crc = 0;
  if (std::sscanf(last.c_str(), "# trackbench cell %lld of experiment %" SCNx64 ", %zu rows, crc32 %" SCNx32, &index,
                  &experiment, &rows, &crc) != 4 ||
      trailer(index, experiment, rows, crc) != last) {
    out.why = "malformed trailer line '" + last.substr(0, last.size() - 1) + "'";
    return out;
  }
  char hex[64];
  if (experiment != expected.experiment_id) {
    std::snprintf(hex, sizeof hex, "%016" PRIx64 ", this folder's is %016" PRIx64, experiment, expected.experiment_id);
    out.why = std::string("written by another experiment (experiment ") + hex + ")";
    return out;
  }
  if (index != expected.index) {
    out.why = "holds cell " + std::to_string(index) + ", not cell " + std::to_string(expected.index);
    return out;
  }
  const std::string body = text.substr(0, at);
  if (const std::uint32_t actual = crc32_of(body); actual != crc) {
    std::snprintf(hex, sizeof hex, "%08" PRIx32 ", the trailer says %08" PRIx32, actual, crc);
    out.why = std::string("its rows were changed (crc32 ") + hex + ")";
    return out;
  }
  const auto records = csv_records(body);
  if (records.size() != rows || rows != expected.row_keys.size()) {
    out.why = std::to_string(records.size()) + " rows (the trailer says " + std::to_string(rows) +
              "), the experiment has " + std::to_string(expected.row_keys.size()) + " entries";
    return out;
  }
  for (std::size_t r = 0; r < records.size(); ++r) {
    const auto& fields = records[r];
    if (fields.size() != expected.columns) {
      out.why = "row " + std::to_string(r + 1) + " has " + std::to_string(fields.size()) + " fields, trials.csv has " +
                std::to_string(expected.columns) + " columns";
      return out;
    }
    const auto& keys = expected.row_keys[r];
    if (!std::equal(keys.begin(), keys.end(), fields.begin())) {
      out.why = "row " + std::to_string(r + 1) + " begins " +
                join(std::vector<std::string>(fields.begin(), fields.begin() + static_cast<long>(keys.size()))) +
                ", expected " + join(keys);
      return out;
    }
  }
  out.rows = body;
  return out;
}

}  // namespace trackbench::experiments
