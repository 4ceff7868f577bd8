#include "server/network/byte_buffer_conversion.h"

#include <grpcpp/impl/codegen/proto_utils.h>
#include <grpcpp/support/slice.h>

#include "absl/strings/str_cat.h"
#include "wire/status_conversion.h"
#include "wire/wire_decoding.h"

namespace rbplan::server {

absl::Status ParseByteBuffer(const grpc::ByteBuffer& raw, google::protobuf::Message* request,
                             absl::string_view field_prefix) {
  // One contiguous copy (a large request arrives in several slices): the
  // UTF-8 walk and the parser then read the same flat bytes.
  grpc::Slice slice;
  if (!raw.Valid() || !raw.DumpToSingleSlice(&slice).ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("the request is not a well-formed ", request->GetDescriptor()->full_name()));
  }
  return ParseRequest(absl::string_view(reinterpret_cast<const char*>(slice.begin()), slice.size()),
                      request, field_prefix);
}

absl::Status ToByteBuffer(const google::protobuf::Message& response, grpc::ByteBuffer* raw) {
  // gRPC's serializer asserts that a buffer it writes a large message into
  // is empty (the Run stream reuses one for every answer).
  raw->Clear();
  bool own_buffer = false;
  return FromGrpcStatus(
      grpc::SerializationTraits<google::protobuf::Message>::Serialize(response, raw, &own_buffer));
}

}  // namespace rbplan::server
