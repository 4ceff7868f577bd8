#include "server/network/reflection_service.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

#include <memory>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "server/network/byte_buffer_conversion.h"
#include "server/network/call_principal.h"
#include "wire/status_conversion.h"

namespace rbplan::server {

absl::StatusOr<ReflectionAccess> ParseReflectionAccess(absl::string_view text) {
  if (text == "off") return ReflectionAccess::kOff;
  if (text == "open") return ReflectionAccess::kOpen;
  if (text == "authenticated") return ReflectionAccess::kAuthenticated;
  return absl::InvalidArgumentError(
      absl::StrCat("--reflection: must be off, open or authenticated, not \"", text, "\""));
}

namespace {

namespace reflection = grpc::reflection::v1alpha;
using google::protobuf::Descriptor;
using google::protobuf::DescriptorPool;
using google::protobuf::FileDescriptor;

void SetError(grpc::StatusCode code, absl::string_view message,
              reflection::ServerReflectionResponse* response) {
  response->mutable_error_response()->set_error_code(static_cast<int32_t>(code));
  response->mutable_error_response()->set_error_message(std::string(message));
}

// `file` and, depth first, the files it imports, each serialized once per
// stream (`sent`): a client resolving one symbol gets all it needs in one
// response, and never the same file twice.
void AddFileWithImports(const FileDescriptor& file, std::set<std::string>* sent,
                        reflection::FileDescriptorResponse* out) {
  if (!sent->insert(file.name()).second) return;
  google::protobuf::FileDescriptorProto proto;
  file.CopyTo(&proto);
  out->add_file_descriptor_proto(proto.SerializeAsString());
  for (int i = 0; i < file.dependency_count(); ++i) {
    AddFileWithImports(*file.dependency(i), sent, out);
  }
}

void AnswerWithFile(const FileDescriptor* file, absl::string_view what,
                    std::set<std::string>* sent, reflection::ServerReflectionResponse* response) {
  if (file == nullptr) {
    SetError(grpc::StatusCode::NOT_FOUND, absl::StrCat(what, " is not known to this server"),
             response);
    return;
  }
  AddFileWithImports(*file, sent, response->mutable_file_descriptor_response());
}

// One request's answer (the reflection protocol's cases, in its order).
reflection::ServerReflectionResponse Answer(const reflection::ServerReflectionRequest& request,
                                            const std::vector<std::string>& services,
                                            std::set<std::string>* sent) {
  const DescriptorPool& pool = *DescriptorPool::generated_pool();
  reflection::ServerReflectionResponse response;
  response.set_valid_host(request.host());
  *response.mutable_original_request() = request;
  switch (request.message_request_case()) {
    case reflection::ServerReflectionRequest::kFileByFilename:
      AnswerWithFile(pool.FindFileByName(request.file_by_filename()),
                     absl::StrCat("file \"", request.file_by_filename(), "\""), sent, &response);
      break;
    case reflection::ServerReflectionRequest::kFileContainingSymbol:
      AnswerWithFile(pool.FindFileContainingSymbol(request.file_containing_symbol()),
                     absl::StrCat("symbol \"", request.file_containing_symbol(), "\""), sent,
                     &response);
      break;
    case reflection::ServerReflectionRequest::kFileContainingExtension: {
      const reflection::ExtensionRequest& extension = request.file_containing_extension();
      const Descriptor* type = pool.FindMessageTypeByName(extension.containing_type());
      const google::protobuf::FieldDescriptor* field =
          type == nullptr ? nullptr
                          : pool.FindExtensionByNumber(type, extension.extension_number());
      AnswerWithFile(field == nullptr ? nullptr : field->file(),
                     absl::StrCat("extension ", extension.extension_number(), " of \"",
                                  extension.containing_type(), "\""),
                     sent, &response);
      break;
    }
    case reflection::ServerReflectionRequest::kAllExtensionNumbersOfType: {
      const Descriptor* type = pool.FindMessageTypeByName(request.all_extension_numbers_of_type());
      if (type == nullptr) {
        SetError(grpc::StatusCode::NOT_FOUND,
                 absl::StrCat("message type \"", request.all_extension_numbers_of_type(),
                              "\" is not known to this server"),
                 &response);
        break;
      }
      std::vector<const google::protobuf::FieldDescriptor*> extensions;
      pool.FindAllExtensions(type, &extensions);
      reflection::ExtensionNumberResponse* numbers =
          response.mutable_all_extension_numbers_response();
      numbers->set_base_type_name(type->full_name());
      for (const google::protobuf::FieldDescriptor* field : extensions) {
        numbers->add_extension_number(field->number());
      }
      break;
    }
    case reflection::ServerReflectionRequest::kListServices:
      for (const std::string& name : services) {
        response.mutable_list_services_response()->add_service()->set_name(name);
      }
      break;
    case reflection::ServerReflectionRequest::MESSAGE_REQUEST_NOT_SET:
      SetError(grpc::StatusCode::INVALID_ARGUMENT,
               "the request asks for nothing: set one of file_by_filename, "
               "file_containing_symbol, file_containing_extension, "
               "all_extension_numbers_of_type, list_services",
               &response);
      break;
  }
  return response;
}

// Reads a request, writes its answer, until the client half-closes (OK) or
// sends what does not parse (INVALID_ARGUMENT, the stream ends).
class ReflectionReactor final : public grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer> {
 public:
  ReflectionReactor(const std::vector<std::string>* services, absl::Status admitted)
      : services_(services) {
    if (!admitted.ok()) {
      Finish(ToGrpcStatus(admitted));
      return;
    }
    StartRead(&request_bytes_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status::OK);
      return;
    }
    reflection::ServerReflectionRequest request;
    if (absl::Status parsed = ParseByteBuffer(request_bytes_, &request, "");
        !parsed.ok()) {
      Finish(ToGrpcStatus(parsed));
      return;
    }
    if (absl::Status encoded = ToByteBuffer(Answer(request, *services_, &sent_), &response_bytes_);
        !encoded.ok()) {
      Finish(ToGrpcStatus(encoded));
      return;
    }
    StartWrite(&response_bytes_);
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the client went away"));
      return;
    }
    StartRead(&request_bytes_);
  }

  void OnDone() override { delete this; }

 private:
  const std::vector<std::string>* const services_;
  grpc::ByteBuffer request_bytes_;
  grpc::ByteBuffer response_bytes_;
  // Files this stream has been sent (AddFileWithImports).
  std::set<std::string> sent_;
};

}  // namespace

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>*
ReflectionService::ServerReflectionInfo(grpc::CallbackServerContext* context) {
  absl::Status admitted = absl::OkStatus();
  if (access_ == ReflectionAccess::kAuthenticated) {
    admitted = CallPrincipal(authenticator_, *context).status();
  }
  return new ReflectionReactor(&services_, std::move(admitted));
}

}  // namespace rbplan::server
