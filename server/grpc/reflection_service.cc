#include "server/grpc/reflection_service.h"

#include <set>
#include <string>
#include <vector>

#include "google/protobuf/descriptor.h"
#include "google/protobuf/descriptor.pb.h"

namespace tapsim::server {
namespace {

namespace rv1 = ::grpc::reflection::v1;
using google::protobuf::DescriptorPool;
using google::protobuf::FileDescriptor;

constexpr int kNotFound = 5;  // grpc::StatusCode::NOT_FOUND

void NotFound(const std::string& what, rv1::ServerReflectionResponse& resp) {
  resp.mutable_error_response()->set_error_code(kNotFound);
  resp.mutable_error_response()->set_error_message(what);
}

// `file` and, depth first, the dependencies not yet in `sent`.
void AddFile(const FileDescriptor* file, std::set<std::string>& sent,
             rv1::FileDescriptorResponse& out) {
  if (!sent.insert(file->name()).second) return;
  google::protobuf::FileDescriptorProto proto;
  file->CopyTo(&proto);
  out.add_file_descriptor_proto(proto.SerializeAsString());
  for (int i = 0; i < file->dependency_count(); ++i) AddFile(file->dependency(i), sent, out);
}

void SendFile(const FileDescriptor* file, const std::string& what, std::set<std::string>& sent,
              rv1::ServerReflectionResponse& resp) {
  if (file == nullptr) return NotFound(what, resp);
  AddFile(file, sent, *resp.mutable_file_descriptor_response());
}

}  // namespace

grpc::Status ReflectionV1Service::ServerReflectionInfo(
    grpc::ServerContext*,
    grpc::ServerReaderWriter<rv1::ServerReflectionResponse, rv1::ServerReflectionRequest>* stream) {
  const DescriptorPool* pool = DescriptorPool::generated_pool();
  std::set<std::string> sent;  // files this stream has been given
  rv1::ServerReflectionRequest req;
  while (stream->Read(&req)) {
    rv1::ServerReflectionResponse resp;
    resp.set_valid_host(req.host());
    *resp.mutable_original_request() = req;
    switch (req.message_request_case()) {
      case rv1::ServerReflectionRequest::kFileByFilename:
        SendFile(pool->FindFileByName(req.file_by_filename()),
                 "no file " + req.file_by_filename(), sent, resp);
        break;
      case rv1::ServerReflectionRequest::kFileContainingSymbol:
        SendFile(pool->FindFileContainingSymbol(req.file_containing_symbol()),
                 "no symbol " + req.file_containing_symbol(), sent, resp);
        break;
      case rv1::ServerReflectionRequest::kFileContainingExtension: {
        const auto& ext = req.file_containing_extension();
        const auto* type = pool->FindMessageTypeByName(ext.containing_type());
        const auto* field =
            type == nullptr ? nullptr : pool->FindExtensionByNumber(type, ext.extension_number());
        SendFile(field == nullptr ? nullptr : field->file(),
                 "no extension " + std::to_string(ext.extension_number()) + " of " +
                     ext.containing_type(),
                 sent, resp);
        break;
      }
      case rv1::ServerReflectionRequest::kAllExtensionNumbersOfType: {
        const auto* type = pool->FindMessageTypeByName(req.all_extension_numbers_of_type());
        if (type == nullptr) {
          NotFound("no type " + req.all_extension_numbers_of_type(), resp);
          break;
        }
        std::vector<const google::protobuf::FieldDescriptor*> fields;
        pool->FindAllExtensions(type, &fields);
        auto* numbers = resp.mutable_all_extension_numbers_response();
        numbers->set_base_type_name(type->full_name());
        for (const auto* f : fields) numbers->add_extension_number(f->number());
        break;
      }
      case rv1::ServerReflectionRequest::kListServices:
        for (const std::string& name : services_) {
          resp.mutable_list_services_response()->add_service()->set_name(name);
        }
        break;
      default:
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                            "message_request: give one of the reflection requests");
    }
    if (!stream->Write(resp)) break;
  }
  return grpc::Status::OK;
}

}  // namespace tapsim::server
