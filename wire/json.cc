#include "wire/json.h"

#include <string>

#include "absl/status/status.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "util/status_macros.h"

namespace tapsim::wire {
namespace {

using PbSpec = ::tapsim::v1::SweepSpec;

// protobuf's parse errors, on one line and in our "field: problem" form:
// "(particles): invalid value..." -> "particles: invalid value...", and a
// syntax error's two lines of context -> "(near '...')".
absl::Status JsonError(absl::string_view message, absl::string_view what = "spec") {
  std::vector<absl::string_view> lines = absl::StrSplit(message, '\n');
  absl::string_view first = absl::StripAsciiWhitespace(lines[0]);
  absl::ConsumePrefix(&first, ": ");  // a message about the root has an empty path
  std::string text(first);
  const size_t close = text.find("): ");
  const size_t nested = text.find(") ");
  if (absl::StartsWith(text, "(") && close != std::string::npos) {
    text = absl::StrCat(text.substr(1, close - 1), text.substr(close + 1));
  } else if (absl::StartsWith(text, "(") && nested != std::string::npos) {
    // "(spec) particlez: Cannot find field." names the field spec.particlez.
    text = absl::StrCat(text.substr(1, nested - 1), ".", text.substr(nested + 2));
  }
  if (lines.size() > 1 && !absl::StripAsciiWhitespace(lines[1]).empty()) {
    absl::StrAppend(&text, " (near '", absl::StripAsciiWhitespace(lines[1]), "')");
  }
  return absl::InvalidArgumentError(absl::StrCat(what, " JSON: ", text));
}

// protobuf's parser takes a bare value for a repeated field as a list of one
// ("intensities": 0.5); a spec file that does so is more likely a mistake.
// REQUIRES: `json` parsed as a SweepSpec.
absl::Status CheckListsAreLists(absl::string_view json) {
  google::protobuf::Struct root;
  if (!google::protobuf::util::JsonStringToMessage(
           google::protobuf::StringPiece(json.data(), json.size()), &root)
           .ok()) {
    return absl::OkStatus();
  }
  const google::protobuf::Descriptor* descriptor = PbSpec::descriptor();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* field = descriptor->field(i);
    if (!field->is_repeated() || field->is_map()) continue;
    for (const std::string& key : {field->name(), field->json_name()}) {
      auto it = root.fields().find(key);
      if (it == root.fields().end()) continue;
      const auto kind = it->second.kind_case();
      if (kind != google::protobuf::Value::kListValue &&
          kind != google::protobuf::Value::kNullValue) {
        return absl::InvalidArgumentError(absl::StrCat(
            "spec JSON: ", field->name(), ": must be a JSON list [...], got a single value"));
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<tapsim::v1::SweepSpec> SpecFromJson(absl::string_view json) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  options.case_insensitive_enum_parsing = false;
  PbSpec proto;
  // protobuf 3.21 returns its own util::Status: convert by hand.
  const auto st = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), &proto, options);
  if (!st.ok()) return JsonError(st.message().as_string());
  TAPSIM_RETURN_IF_ERROR(CheckListsAreLists(json));
  return proto;
}

absl::Status MessageFromJson(absl::string_view json, absl::string_view what,
                             google::protobuf::Message* message) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  options.case_insensitive_enum_parsing = false;
  const auto st = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), message, options);
  if (!st.ok()) return JsonError(st.message().as_string(), what);
  return absl::OkStatus();
}

std::string MessageToJson(const google::protobuf::Message& message, bool indent) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = indent;
  options.always_print_primitive_fields = true;
  std::string json;
  // Cannot fail for messages without Any fields (ours have none).
  (void)google::protobuf::util::MessageToJsonString(message, &json, options);
  return json;
}

std::string SpecToJson(const tapsim::v1::SweepSpec& spec) { return MessageToJson(spec); }

}  // namespace tapsim::wire
