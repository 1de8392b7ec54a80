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

// What protobuf's JSON parser is lenient about and tapsim is not: it takes
// a bare value for a repeated field as a list of one ("intensities": 0.5),
// the strings "yes", "1", "t" for a bool, and numbers in strings ("dim":
// "2"). A spec file or a body that does so is more likely a mistake, so each
// value must have its field's JSON kind: true/false for a bool, a list for a
// repeated field, an object for a map or a message, a number for a number.
// Numbers in strings are kept where the proto3 JSON mapping writes them so:
// 64-bit integers ("seed": "21") and the non-finite doubles ("NaN",
// "Infinity", "-Infinity"); the validation of spec_convert then refuses what
// is out of range. null is every field's default.
using google::protobuf::FieldDescriptor;
using google::protobuf::Value;

std::string KindName(const Value& v) {
  switch (v.kind_case()) {
    case Value::kNullValue: return "null";
    case Value::kNumberValue: return "a number";
    case Value::kStringValue: return "a string";
    case Value::kBoolValue: return "a bool";
    case Value::kStructValue: return "an object";
    case Value::kListValue: return "a list";
    default: return "nothing";
  }
}

bool IsDecimalInteger(absl::string_view s) {
  absl::ConsumePrefix(&s, "-");
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

absl::Status KindError(absl::string_view what, const std::string& path, absl::string_view want,
                       const Value& got) {
  return absl::InvalidArgumentError(
      absl::StrCat(what, " JSON: ", path, ": must be ", want, ", got ", KindName(got)));
}

absl::Status CheckMessageKinds(absl::string_view what, const google::protobuf::Struct& object,
                               const google::protobuf::Descriptor* descriptor,
                               const std::string& prefix);

// One value (an element, for a repeated field) of `field`.
absl::Status CheckValueKind(absl::string_view what, const Value& v, const FieldDescriptor* field,
                            const std::string& path) {
  if (v.kind_case() == Value::kNullValue) return absl::OkStatus();
  switch (field->cpp_type()) {
    case FieldDescriptor::CPPTYPE_BOOL:
      if (v.kind_case() != Value::kBoolValue) return KindError(what, path, "true or false", v);
      return absl::OkStatus();
    case FieldDescriptor::CPPTYPE_INT32:
    case FieldDescriptor::CPPTYPE_UINT32:
      if (v.kind_case() != Value::kNumberValue) return KindError(what, path, "a JSON number", v);
      return absl::OkStatus();
    case FieldDescriptor::CPPTYPE_INT64:
    case FieldDescriptor::CPPTYPE_UINT64:
      if (v.kind_case() == Value::kNumberValue ||
          (v.kind_case() == Value::kStringValue && IsDecimalInteger(v.string_value()))) {
        return absl::OkStatus();
      }
      return KindError(what, path, "a JSON number (or an integer in a string)", v);
    case FieldDescriptor::CPPTYPE_FLOAT:
    case FieldDescriptor::CPPTYPE_DOUBLE:
      if (v.kind_case() == Value::kNumberValue ||
          (v.kind_case() == Value::kStringValue &&
           (v.string_value() == "NaN" || v.string_value() == "Infinity" ||
            v.string_value() == "-Infinity"))) {
        return absl::OkStatus();
      }
      return KindError(what, path, "a JSON number", v);
    case FieldDescriptor::CPPTYPE_STRING:
      if (v.kind_case() != Value::kStringValue) return KindError(what, path, "a JSON string", v);
      return absl::OkStatus();
    case FieldDescriptor::CPPTYPE_ENUM:
      if (v.kind_case() != Value::kStringValue && v.kind_case() != Value::kNumberValue) {
        return KindError(what, path, "an enum name in a string", v);
      }
      return absl::OkStatus();
    case FieldDescriptor::CPPTYPE_MESSAGE: {
      // The well-known types (Timestamp, Duration, ...) have JSON forms of
      // their own, which protobuf's parser checks.
      if (absl::StartsWith(field->message_type()->full_name(), "google.protobuf.")) {
        return absl::OkStatus();
      }
      if (v.kind_case() != Value::kStructValue) return KindError(what, path, "a JSON object", v);
      return CheckMessageKinds(what, v.struct_value(), field->message_type(), path + ".");
    }
  }
  return absl::OkStatus();
}

absl::Status CheckFieldKind(absl::string_view what, const Value& v, const FieldDescriptor* field,
                            const std::string& path) {
  if (v.kind_case() == Value::kNullValue) return absl::OkStatus();
  if (field->is_map()) {
    if (v.kind_case() != Value::kStructValue) return KindError(what, path, "a JSON object", v);
    const FieldDescriptor* value_field = field->message_type()->FindFieldByName("value");
    for (const auto& [key, item] : v.struct_value().fields()) {
      TAPSIM_RETURN_IF_ERROR(
          CheckValueKind(what, item, value_field, absl::StrCat(path, ".", key)));
    }
    return absl::OkStatus();
  }
  if (field->is_repeated()) {
    if (v.kind_case() != Value::kListValue) {
      return absl::InvalidArgumentError(
          absl::StrCat(what, " JSON: ", path, ": must be a JSON list [...], got a single value"));
    }
    const auto& items = v.list_value().values();
    for (int i = 0; i < items.size(); ++i) {
      TAPSIM_RETURN_IF_ERROR(CheckValueKind(what, items[i], field, absl::StrCat(path, "[", i, "]")));
    }
    return absl::OkStatus();
  }
  return CheckValueKind(what, v, field, path);
}

absl::Status CheckMessageKinds(absl::string_view what, const google::protobuf::Struct& object,
                               const google::protobuf::Descriptor* descriptor,
                               const std::string& prefix) {
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const FieldDescriptor* field = descriptor->field(i);
    for (const std::string& key : {field->name(), field->json_name()}) {
      auto it = object.fields().find(key);
      if (it == object.fields().end()) continue;
      TAPSIM_RETURN_IF_ERROR(CheckFieldKind(what, it->second, field, prefix + field->name()));
      if (key == field->json_name()) break;  // the same key twice when the names agree
    }
  }
  return absl::OkStatus();
}

// REQUIRES: `json` parsed as a `descriptor` message (so it is an object).
absl::Status CheckJsonKinds(absl::string_view json, absl::string_view what,
                            const google::protobuf::Descriptor* descriptor) {
  // The well-known types (Struct, Value, ...) have JSON forms of their own.
  if (absl::StartsWith(descriptor->full_name(), "google.protobuf.")) return absl::OkStatus();
  google::protobuf::Struct root;
  if (!google::protobuf::util::JsonStringToMessage(
           google::protobuf::StringPiece(json.data(), json.size()), &root)
           .ok()) {
    return absl::OkStatus();
  }
  return CheckMessageKinds(what, root, descriptor, "");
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
  TAPSIM_RETURN_IF_ERROR(CheckJsonKinds(json, "spec", PbSpec::descriptor()));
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
  return CheckJsonKinds(json, what, message->GetDescriptor());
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
