#include "server/store/record_columns.h"

#include "server/store/arch_sizes_column.h"

namespace tapsim::store::internal {

void ColumnBinder::operator()(absl::string_view /*column*/, absl::Time field) {
  q_.Bind(next_++, ToMicros(field));
}

void ColumnBinder::operator()(absl::string_view /*column*/,
                              const std::map<int, int64_t>& arch_sizes) {
  q_.Bind(next_++, FormatArchSizes(arch_sizes));
}

void ColumnReader::operator()(absl::string_view /*column*/, int& field) {
  field = static_cast<int>(q_.Int(next_++));
}

void ColumnReader::operator()(absl::string_view /*column*/, int64_t& field) {
  field = q_.Int(next_++);
}

void ColumnReader::operator()(absl::string_view /*column*/, double& field) {
  field = q_.Double(next_++);
}

void ColumnReader::operator()(absl::string_view /*column*/, bool& field) {
  field = q_.Int(next_++) != 0;
}

void ColumnReader::operator()(absl::string_view /*column*/, std::string& field) {
  field = q_.Text(next_++);
}

void ColumnReader::operator()(absl::string_view /*column*/, absl::Time& field) {
  field = FromMicros(q_.Int(next_++));
}

void ColumnReader::operator()(absl::string_view column, std::map<int, int64_t>& arch_sizes) {
  std::string skipped;
  arch_sizes = ParseArchSizes(q_.Text(next_++), &skipped);
  if (!skipped.empty()) {
    absl::StrAppend(&skipped_, skipped_.empty() ? "" : "; ", column, ": ", skipped);
  }
}

}  // namespace tapsim::store::internal
